"""The runs of docs/optimize.md, in order, each printed before it runs (about 5 min on one core).

    PYTHONPATH=. python tools/optimize_runs.py        # results in results/opt/, configs in configs/optimized/
    PYTHONPATH=. python tools/optimize_runs.py --law2-gsn   # only the law-2 and gait-sensitivity runs
    PYTHONPATH=. python tools/optimize_runs.py --robust-front   # only the cheapest gait with a 1.3x basin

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
    if out.returncode not in (0, 3, 4):  # 3: the full-order check failed, 4: no feasible start (results)
        raise SystemExit(out.stderr)
    res = json.loads(out.stdout)
    b, a = res["before"], res["after"] or {}
    print(f"  J {b['J']:.6g} -> {a.get('J', float('nan')):.6g}, speed {b['mean_speed']:.6g} -> "
          f"{a.get('mean_speed', float('nan')):.6g} m/s, basin [{a.get('basin_min')}, {a.get('basin_max')}], "
          f"starts: {[(s['feasible'], s['iterations'], round(s['seconds'], 1)) for s in res['starts']]}, "
          f"check {res['verification']}, fine re-check max {max((res['fine_violations'] or {0: 0}).values()):.2g}, "
          f"active {res['active']}, outcome {res['outcome']}",
          flush=True)
    return res


LAW2 = ["--set", "control.law=2", "--set", "control.kvs=5", "--set", "control.target=2.0",
        "--set", "optimize.free=[path.q_end, path.dq_end, path.q_mid, path.alpha, control.target]"]


def law2_and_gsn(j_max: float) -> None:
    """Law 2 (K_vs = 5 and 2, its constant target free) at the paper path's law-1 speed; law 1's smallest
    gait sensitivity norm under the same J bound as the robust design."""
    # from the paper's path SLSQP finds no feasible point at K_vs = 5 (its CoP is 20 cm off the foot);
    # warm-started from law 1's optimum it does
    optimize("paper-law2-J", "configs/optimized/paper-J.yaml", *LAW2, "--speed", "1.10819")
    optimize("paper-law2-kvs2-J", *LAW2, "--set", "control.kvs=2", "--speed", "1.10819")
    optimize("paper-gsn", "configs/optimized/paper-J.yaml", "--set", "optimize.objective=gsn",
             "--set", f"optimize.j_max={j_max:.6g}", "--speed", "1.10819")
    print("full-order GSN of each optimum (copwalk poincare --full-order), against the optimiser's reduced one:")
    for name in ("paper-J", "paper-gsn", "paper-law2-J", "paper-law2-kvs2-J"):
        cfg = f"configs/optimized/{name}.yaml"
        full = json.loads(subprocess.run([sys.executable, "-m", "copwalk", "poincare", cfg, "--full-order", "--no-save",
                                          "--json"], capture_output=True, text=True, check=True).stdout)
        reduced = json.loads(subprocess.run([sys.executable, "-c", REDUCED_GSN, cfg], capture_output=True, text=True,
                                            check=True).stdout)
        print(f"  {name}: J {reduced['J']:.6g}, Delta {full['slope']:.4g}, reduced GSN {reduced['gsn']:.4g}; full-order "
              + ", ".join(f"{k} {v:.4g}" for k, v in full["gsn"].items()), flush=True)


REDUCED_GSN = """
import json, sys
from copwalk.config import load_config
from copwalk.optimize.gait import Evaluator, gait_sensitivity
cfg = load_config(sys.argv[1]); g = Evaluator(cfg, cfg.analysis.grid).gait(cfg)
print(json.dumps({"J": float(g.J), "gsn": float(gait_sensitivity(g)["gsn"])}))
"""


def robust_front() -> None:
    """The cheapest law-1 gait whose basin is 1.3x as wide as the paper path's (J minimised with the
    width as a bound), 8 starts: how much J the robust design's target costs."""
    paper = json.loads(subprocess.run([sys.executable, "-m", "copwalk", "poincare", "--no-save", "--json"],
                                      capture_output=True, text=True, check=True).stdout)
    width = 1.3 * (paper["basin_max"] - paper["basin_min"])
    print(f"1.3 x the paper path's basin width: {width:.6g} 1/s", flush=True)
    optimize("paper-robust-1.3x-cheapest", "configs/optimized/paper-robust.yaml", "--set", "optimize.objective=torque",
             "--set", f"optimize.basin_width_min={width:.6g}", "--set", "optimize.j_max=null", "--speed", "1.10819",
             "--set", "optimize.starts=8", "--set", "optimize.perturb=5", "--workers", "2")


def main() -> None:
    if sys.argv[1:] == ["--robust-front"]:
        robust_front()
        return
    if sys.argv[1:] == ["--law2-gsn"]:  # only the law-2 and GSN runs (the J bound from results/opt/paper-J's config)
        from copwalk.config import load_config
        from copwalk.optimize.design import Design

        cfg = load_config("configs/optimized/paper-J.yaml")
        law2_and_gsn(1.2 * float(Design(cfg).start.J))
        return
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
    robust_front()
    law2_and_gsn(j_max)
    cmd = ["copwalk", "optimize", "--set", FOOTED_FREE, "--speeds", "0.9,1.0,1.108,1.2,1.3,1.4,1.5",
           "-o", "results/opt/family.h5"]
    print("$", shlex.join(cmd), flush=True)
    print(subprocess.run([sys.executable, "-m", "copwalk", *cmd[1:]], capture_output=True, text=True).stdout,
          flush=True)


if __name__ == "__main__":
    main()
