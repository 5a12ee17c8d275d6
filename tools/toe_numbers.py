"""Print every number of docs/toe-rotation.md: the toe-roll gait of configs/toe-roll.yaml against the
flat-foot gait at the same mean speed, both laws (fixed point, slope, basin, Delta, loads), law 2's
convergence, and the feasible window of s_r.

    python tools/toe_numbers.py            # the tables
    python tools/toe_numbers.py --window   # and the s_r scan (about a minute)

The toe-roll gait is configs/toe-roll.yaml. The flat-foot gait at its speed is the paper's path with the
CoP reaching the toe at s_k and staying there, l^d = table [0, s_k, 1] -> [-l_min, l_max, l_max], s_k
found by a root (law 1's cycle speed falls as s_k moves back; the toe gait cannot reach the paper's
1.108 m/s: its basin ends below by take-off). Law 2 runs its cyclic target on each gait's law-1 cycle.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from copwalk.analysis.poincare import analyse
from copwalk.config import load_config, with_overrides
from copwalk.problem import Problem, ProblemError
from copwalk.problem.reduced import search_cycle

ROOT = Path(__file__).resolve().parent.parent
TOE = ROOT / "configs" / "toe-roll.yaml"


def speed(cfg) -> float:
    r = analyse(cfg)
    return r.mean_speed if r.fixed_point == r.fixed_point else math.nan


def flat_at(v: float):
    """The paper's path with l^d at the toe from s_k on, s_k chosen for law 1's mean speed v."""
    base = load_config()

    def cfg(s_k):
        return with_overrides(base, ["cop.profile=table", f"cop.s=[0, {s_k!r}, 1]", "cop.l=[-0.06, 0.2, 0.2]"])
    s_k = brentq(lambda x: speed(cfg(x)) - v, 0.9, 1.0 - 1e-9, xtol=1e-12)
    return cfg(s_k), s_k


def law2_steps(cfg) -> str:
    """Law 2's reduced map from the basin's ends and +-20 %: |sdot_k(1) - sdot_c(1)| after 1 and 2 steps."""
    zd = Problem.from_config(cfg).zero_dynamics()
    cyc = search_cycle(zd)
    x = cyc.fixed_point
    out = []
    for x0 in (1.02 * cyc.basin_min, 0.8 * x, 1.2 * x, 0.98 * cyc.basin_max):
        x1 = float(zd.return_map(x0)[0])
        x2 = float(zd.return_map(x1)[0])
        out.append(f"{x0:.3f}: {abs(x1 - x):.1e}, {abs(x2 - x):.1e}")
    return "; ".join(out)


def table(rows) -> None:
    print("| gait | law | sdot_c(1) [1/s] | Delta | basin sdot_k(1) [1/s] | basin/sdot_c | mean speed [m/s] "
          "| min R_z [N] | max abs(R_x/R_z) | max abs(torque) [N m] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, cfg in rows:
        for law in (1, 2):
            r = analyse(with_overrides(cfg, [f"control.law={law}"]))
            print(f"| {name} | {law} | {r.fixed_point:.5f} | {r.slope:.4g} | [{r.basin_min:.4f}, {r.basin_max:.4f}] "
                  f"| [{r.basin_min / r.fixed_point:.3f}, {r.basin_max / r.fixed_point:.3f}] | {r.mean_speed:.4f} "
                  f"| {r.min_rz:.4g} | {r.max_friction:.3f} | {r.max_torque:.4g} |")


def window(angle: float) -> None:
    base = load_config()
    print(f"\ns_r window at q_f^d(1) = {angle:g} deg (law 1's stable cycle and law 2's with its cyclic target):")
    print("| s_r | law 1 sdot_c(1) | law 1 Delta | law 1 basin | law 2 Delta | law 2 basin |")
    print("|---|---|---|---|---|---|")
    for s_r in np.round(np.arange(0.40, 0.92, 0.04), 2):
        cells = []
        for law in (1, 2):
            cfg = with_overrides(base, [f"path.toe_roll={{start: {s_r}, angle: {angle}}}", f"control.law={law}"])
            try:
                cyc = search_cycle(Problem.build(cfg).zero_dynamics())
                ok = cyc.fixed_point == cyc.fixed_point and abs(cyc.slope) < 1
                cells.append((f"{cyc.fixed_point:.4f}" if law == 1 else None,
                              f"{cyc.slope:.4g}" if ok else cyc.outcome.name.lower(),
                              f"[{cyc.basin_min:.3f}, {cyc.basin_max:.3f}]" if ok else "–"))
            except Exception as exc:  # noqa: BLE001 (a path refused, or law 2 without a law-1 cycle)
                cells.append(("–", type(exc).__name__, "–"))
        (x1, d1, b1), (_, d2, b2) = cells
        print(f"| {s_r:g} | {x1} | {d1} | {b1} | {d2} | {b2} |")


def stable(s_r: float, angle: float) -> bool:
    """Whether law 1 has a stable cycle with the toe roll from s_r (law 2's cyclic target needs it)."""
    cfg = with_overrides(load_config(), [f"path.toe_roll={{start: {s_r!r}, angle: {angle}}}"])
    try:
        cyc = search_cycle(Problem.build(cfg).zero_dynamics(), basin=False)
    except ProblemError:
        return False
    return cyc.fixed_point == cyc.fixed_point and abs(cyc.slope) < 1


def edge(ok: float, bad: float, angle: float) -> float:
    """The s_r between a stable ``ok`` and an unstable ``bad``, to 1e-4."""
    while abs(bad - ok) > 1e-4:
        mid = 0.5 * (ok + bad)
        ok, bad = (mid, bad) if stable(mid, angle) else (ok, mid)
    return ok


def main() -> None:
    toe = load_config(TOE)
    v = speed(toe)
    flat, s_k = flat_at(v)
    print(f"toe-roll gait: {TOE.name} (s_r = {toe.path.toe_roll.start:g}, q_f^d(1) = {toe.path.toe_roll.angle:g} deg), "
          f"law 1 mean speed {v:.6f} m/s")
    print(f"flat-foot gait at that speed: the paper's path, l^d at the toe from s_k = {s_k:.6f}\n")
    table([("flat foot, paper", load_config()), ("flat foot, same speed", flat), ("toe roll", toe)])
    print("\nlaw 2's convergence, sdot_k(1): |sdot_k+1(1) - sdot_c(1)|, |sdot_k+2(1) - sdot_c(1)| [1/s]")
    for name, cfg in (("flat foot, paper", load_config()), ("flat foot, same speed", flat), ("toe roll", toe)):
        print(f"  {name}: {law2_steps(with_overrides(cfg, ['control.law=2']))}")
    if "--window" in sys.argv:
        angle = toe.path.toe_roll.angle
        window(angle)
        print(f"\nfeasible window at {angle:g} deg (law 1 stable, to 1e-4): s_r in [{edge(0.48, 0.44, angle):.4f}, "
              f"{edge(0.68, 0.72, angle):.4f}]")


if __name__ == "__main__":
    try:
        main()
    except ProblemError as exc:
        sys.exit(f"toe_numbers: {exc}")
