"""The speed study of issue 26: `copwalk optimize` (law 1, objective J) at each mean speed with and
without the toe-rotation sub-phase, under the same constraints (optimize.torque_limit, optimize.mu,
optimize.clearance, the joint limits below), each speed started from the previous speed's optimum of
the same variant (a continuation; the first from configs/toe-roll.yaml or the paper's gait); the toe
roll also from that start turned to q_f^d(1) = RESTART_ANGLE (SLSQP is local: the lower J of the two
is the variant's). Prints the table (J, the active constraints, the full-order check of
`copwalk optimize`, from 1.1 x the cyclic sdot(0), and for a toe roll the same plant from the cycle
itself) and writes docs/figures/toe-speed-study.png.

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
RESTART_ANGLE = 4.0  # deg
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


def _toe(config):
    from copwalk.config import load_config

    t = load_config(config).path.toe_roll
    return {"start": t.start, "angle": t.angle}


def on_cycle(config):
    """The toe-roll optimum's full-order plant (SciPy, contact modes) started on its reduced cycle."""
    from copwalk.analysis.toe_contact import simulate_toe
    from copwalk.config import load_config, with_overrides
    from copwalk.problem import Problem

    problem = Problem.from_config(with_overrides(load_config(config), ["sim.speed_factor=1"]))
    r = simulate_toe(problem, steps=20, needs=True)
    ends = r["sdot_end"]
    err = abs(ends[-1] / problem.cycle.fixed_point - 1) if len(ends) else math.nan
    return (f"from the cycle: {r['outcome']}, {len(ends)} steps, |sdot(1)/sdot_c(1) - 1| = {err:.1e}, "
            f"max torque {r['max_torque']:.4g} N m, max friction {r['friction_needed']:.4g}")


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
            first = sets if start == config else []
            res = run(start, first, v, written)
            if name == "toe roll":  # the same start with the foot turned further
                other = tmp / f"toe-roll-{v:g}-restart.yaml"
                s_r = _toe(start)["start"]
                again = run(start, first + [f"path.toe_roll={{start: {s_r}, angle: {RESTART_ANGLE}}}"], v, other)
                res["restart_J"] = (again.get("after") or {}).get("J")
                if (again.get("after") or {}).get("J", math.inf) < (res.get("after") or {}).get("J", math.inf):
                    again["restart_J"], again["continued_J"] = res["restart_J"], (res.get("after") or {}).get("J")
                    res = again
                    written.write_bytes(other.read_bytes())
                if res.get("after") is not None:
                    res["on_cycle"] = on_cycle(written)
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
                other = res.get("continued_J") or res.get("restart_J")
                which = "restart" if "continued_J" in res else "continued"
                toe += f" ({which}; the other start: J {other:.6g})" if other else f" ({which})"
            ver = res["verification"]
            if ver["outcome"] != "completed":  # its needs are those of a robot leaving the ground: not shown
                check = f"failed: {ver['outcome']} in step {ver['steps'] + 1}"
            else:
                check = f"{'passed' if ver['passed'] else 'failed'}: {ver['steps']} steps; " \
                        f"max torque {ver['max_torque']:.4g} N m, max friction {ver['friction_needed']:.3g}" \
                        + ("" if ver["passed"] else f" ({ver['message']})")
            check += f"; {res['on_cycle']}" if "on_cycle" in res else ""
            print(f"| {v:g} | {name} | {res['after']['J']:.6g} | {toe} | {', '.join(res['active'])} | {check} |")
    figure(rows, speeds, args.figure)
    print(f"\nfigure: {args.figure}")


def figure(rows, speeds, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    js = {}
    for name, marker in zip(VARIANTS, ("o", "s")):
        js[name] = [((rows[name, v].get("after") or {}).get("J") or math.nan) for v in speeds]
        ok = [bool((rows[name, v].get("verification") or {}).get("passed")) for v in speeds]
        line, = ax.plot(speeds, js[name], marker=marker, label=name, mfc="none")
        ax.plot([v for v, o in zip(speeds, ok) if o], [j for j, o in zip(js[name], ok) if o], marker,
                color=line.get_color(), label=f"{name}: full-order check passed (from 1.1 x the cycle)")
    ax.set_xlabel("mean speed [m/s]")
    ax.set_ylabel(r"optimal J = (1/d) $\int |\Gamma|^2 dt$ [N$^2$ m s]")
    ax.set_title("copwalk optimize (law 1)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    bx.plot(speeds, [t / f for t, f in zip(js["toe roll"], js["flat foot"])], "s-", color="C1")
    bx.axhline(1.0, color="k", lw=0.8)
    bx.set_xlabel("mean speed [m/s]")
    bx.set_ylabel("J with toe roll / J flat foot")
    bx.set_title(r"toe roll: $q_f^d(1)$ at its lower bound 0.1 deg" if all(
        "bound path.toe_roll.angle" in (rows["toe roll", v].get("active") or []) for v in speeds) else "toe roll")
    bx.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
