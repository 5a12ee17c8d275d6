"""The speed study of issue 26: `copwalk optimize` (law 1, objective J) at each mean speed with and
without the toe-rotation sub-phase, under the same constraints (optimize.torque_limit, optimize.mu,
optimize.clearance, the joint limits below), each speed started from the previous speed's optimum of
the same variant (a continuation; the first from configs/toe-roll.yaml or the paper's gait). Prints
the table (J, the active constraints, the full-order check) and writes docs/figures/toe-speed-study.png.

    PYTHONPATH=. python tools/toe_speed_study.py                      # 0.8, 1.1, 1.4, 1.7, 2.0 m/s
    PYTHONPATH=. python tools/toe_speed_study.py --speeds 0.8,1.1     # fewer
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the same constraints for both variants: the optimiser's defaults (|Gamma| <= 150 N m, mu 0.7, 5 cm
# clearance, R_z >= 20 N) and joint limits: no knee hyperextension (q1, q3 in [0, 70] deg) and the stance
# ankle joint (q5 - q_f with a toe roll) in [-30, 45] deg
COMMON = ["--set", "robot.joint_limits=[[0, 70], null, [0, 70], null, [-30, 45]]"]
FREE = "path.q_end, path.dq_end, path.q_mid, path.alpha"
VARIANTS = {
    "flat foot": (None, [f"optimize.free=[{FREE}]"]),
    "toe roll": (ROOT / "configs" / "toe-roll.yaml",
                 [f"optimize.free=[{FREE}, path.toe_roll.start, path.toe_roll.angle]"]),
}


def run(config, sets, speed, written):
    cmd = ["copwalk", "optimize", *([str(config)] if config else []), *COMMON,
           *[a for s in sets for a in ("--set", s)], "--speed", f"{speed:g}", "--no-save", "--json",
           "--write-config", str(written)]
    print("$", shlex.join(cmd), flush=True)
    out = subprocess.run([sys.executable, "-m", "copwalk", *cmd[1:]], capture_output=True, text=True, cwd=ROOT)
    if out.returncode not in (0, 3, 4):  # 3: the full-order check failed, 4: no feasible start (results)
        return {"refused": (out.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(out.stdout)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", default="0.8,1.1,1.4,1.7,2.0")
    ap.add_argument("--figure", default=str(ROOT / "docs" / "figures" / "toe-speed-study.png"))
    args = ap.parse_args(argv)
    speeds = [float(v) for v in args.speeds.split(",")]
    tmp = Path(tempfile.mkdtemp(prefix="toe-speed-"))
    rows = {}
    for name, (config, sets) in VARIANTS.items():
        start = config
        for v in speeds:
            written = tmp / f"{name.replace(' ', '-')}-{v:g}.yaml"
            res = run(start, sets if start == config else [], v, written)
            rows[name, v] = res
            if res.get("after") is not None and written.exists():
                start = written  # the next speed starts from this optimum
            after = res.get("after") or {}
            print(f"  {name} {v:g} m/s: J {after.get('J')}, outcome {res.get('outcome', res.get('refused'))}", flush=True)
    print()
    print("| speed [m/s] | gait | J [N^2 m s] | s_r, q_f^d(1) | active constraints | full-order check |")
    print("|---|---|---|---|---|---|")
    for v in speeds:
        for name in VARIANTS:
            res = rows[name, v]
            if "refused" in res:
                print(f"| {v:g} | {name} | – | – | refused: {res['refused']} | – |")
                continue
            if res["after"] is None:
                print(f"| {v:g} | {name} | no feasible gait | – | {res['error']} | – |")
                continue
            toe = "–"
            if name == "toe roll":
                vals = dict(zip(res["keys"], min(res["starts"], key=lambda s: s["objective"])["values"]))
                toe = f"{vals['path.toe_roll.start']:.3f}, {vals['path.toe_roll.angle']:.3g} deg"
            ver = res["verification"]
            check = f"{'passed' if ver['passed'] else 'failed'}: {ver['outcome']}, {ver['steps']} steps; " \
                    f"max torque {ver['max_torque']:.4g} N m, max friction {ver['friction_needed']:.3g}" \
                    + ("" if ver["passed"] else f" ({ver['message']})")
            print(f"| {v:g} | {name} | {res['after']['J']:.6g} | {toe} | {', '.join(res['active'])} | {check} |")
    figure(rows, speeds, args.figure)
    print(f"\nfigure: {args.figure}")


def figure(rows, speeds, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for name, marker in zip(VARIANTS, ("o", "s")):
        js = [((rows[name, v].get("after") or {}).get("J") or math.nan) for v in speeds]
        ok = [bool((rows[name, v].get("verification") or {}).get("passed")) for v in speeds]
        line, = ax.plot(speeds, js, marker=marker, label=name, mfc="none")
        ax.plot([v for v, o in zip(speeds, ok) if o], [j for j, o in zip(js, ok) if o], marker, color=line.get_color(),
                label=f"{name}: full-order check passed")
    ax.set_xlabel("mean speed [m/s]")
    ax.set_ylabel(r"optimal J = (1/d) $\int |\Gamma|^2 dt$ [N$^2$ m s]")
    ax.set_title("copwalk optimize (law 1): J with and without toe rotation")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
