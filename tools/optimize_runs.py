"""The runs of docs/optimize.md, in order, each printed before it runs (about 5 min on one core).

    PYTHONPATH=. python tools/optimize_runs.py        # results in results/opt/, configs in configs/optimized/

The robust design's J bound is 1.2 x the footed optimum's J, read from that run's JSON.
"""

from __future__ import annotations

import json
import shlex
import subprocess
import sys

FOOTED_FREE = "optimize.free=[path.q_end, path.dq_end, path.q_mid, path.alpha, cop.start, cop.end]"
PERTURBED = ["--set", "path.q_end=[10.73, 190.08, 45.43, 138.33, 30.81]",  # the paper's q^d(1), q^d(1/2) + 5 deg
             "--set", "path.q_mid=[24.97, 166.22, 47.51, 159.93, 22.72]"]


def optimize(name, *args):
    cmd = ["copwalk", "optimize", *args, "--write-config", f"configs/optimized/{name}.yaml",
           "-o", f"results/opt/{name}.h5", "--json"]
    print("$", shlex.join(cmd), flush=True)
    out = subprocess.run([sys.executable, "-m", "copwalk", *cmd[1:]], capture_output=True, text=True)
    if out.returncode not in (0, 1):
        raise SystemExit(out.stderr)
    res = json.loads(out.stdout)
    b, a = res["before"], res["after"] or {}
    print(f"  J {b['J']:.6g} -> {a.get('J', float('nan')):.6g}, speed {b['mean_speed']:.6g} -> "
          f"{a.get('mean_speed', float('nan')):.6g} m/s, basin [{a.get('basin_min')}, {a.get('basin_max')}], "
          f"starts: {[(s['feasible'], s['iterations'], round(s['seconds'], 1)) for s in res['starts']]}, "
          f"check {res['verification']}, fine re-check max {max((res['fine_violations'] or {0: 0}).values()):.2g}",
          flush=True)
    return res


def main() -> None:
    speed = json.loads(subprocess.run([sys.executable, "-m", "copwalk", "poincare", "configs/rabbit-point-foot.yaml",
                                       "--no-save", "--json"], capture_output=True, text=True,
                                      check=True).stdout)["mean_speed"]
    optimize("rabbit-J", "configs/rabbit-point-foot.yaml")
    optimize("rabbit-perturbed-J", "configs/rabbit-point-foot.yaml", *PERTURBED, "--speed", f"{speed:.6f}")
    optimize("rabbit-1.41-J", "configs/rabbit-point-foot.yaml", "--speed", "1.41")
    footed = optimize("paper-J", "--set", FOOTED_FREE)
    j_max = 1.2 * footed["after"]["J"]
    for name, objective in (("paper-robust", "basin"), ("paper-robust-ratio", "basin_ratio")):
        optimize(name, "configs/optimized/paper-J.yaml", "--set", f"optimize.objective={objective}",
                 "--set", f"optimize.j_max={j_max:.6g}", "--speed", "1.10819")
    optimize("paper-robust-4starts", "configs/optimized/paper-J.yaml", "--set", "optimize.objective=basin",
             "--set", f"optimize.j_max={j_max:.6g}", "--speed", "1.10819", "--set", "optimize.starts=4",
             "--set", "optimize.perturb=3", "--workers", "2")
    # a wider search for the robust design: 24 starts, every angle perturbed by up to 10 degrees
    optimize("paper-robust-24starts", "configs/optimized/paper-J.yaml", "--set", "optimize.objective=basin",
             "--set", f"optimize.j_max={j_max:.6g}", "--speed", "1.10819", "--set", "optimize.starts=24",
             "--set", "optimize.perturb=10", "--workers", "2")
    cmd = ["copwalk", "optimize", "--set", FOOTED_FREE, "--speeds", "0.9,1.0,1.108,1.2,1.3,1.4,1.5",
           "-o", "results/opt/family.h5"]
    print("$", shlex.join(cmd), flush=True)
    print(subprocess.run([sys.executable, "-m", "copwalk", *cmd[1:]], capture_output=True, text=True).stdout,
          flush=True)


if __name__ == "__main__":
    main()
