"""Print every stability number quoted in docs/stability.md (and the stability rows of
docs/paper-comparison.md).

    python tools/stability_numbers.py            # about a minute once compiled

Tables: the slope of the return map (reduced, full order, law 2's closed form exp(-K_vs T)/alpha);
what finite differences give instead; the grid study of the reduced model; the gait sensitivity norm
of law 1 and law 2 (K_vs = 2, 20); the derivatives of the gait with respect to config keys.
Nothing is typed in by hand.
"""

from __future__ import annotations

import math

from copwalk.analysis.floquet import floquet
from copwalk.analysis.gsn import DISTURBANCE_UNITS, DISTURBANCES, INDICATOR_UNITS, INDICATORS, gait_sensitivity
from copwalk.analysis.poincare import analyse
from copwalk.analysis.sensitivity import sensitivities
from copwalk.config import load_config
from copwalk.problem import Problem

LAWS = [("law 1", ["control.law=1"]), ("law 2, K_vs = 2", ["control.law=2", "control.kvs=2"]),
        ("law 2, K_vs = 5", ["control.law=2", "control.kvs=5"]),
        ("law 2, K_vs = 20", ["control.law=2", "control.kvs=20"])]


def slopes() -> None:
    print("## Slope of the return map\n")
    print("| case | closed form exp(-K_vs T)/alpha | reduced Delta (grid 500) | full-order dominant multiplier "
          "| its accuracy estimate | relative difference full/reduced | absolute difference full/closed form "
          "(full-order T) | 2nd multiplier |")
    print("|---|---|---|---|---|---|---|---|")
    for name, sets in LAWS:
        problem = Problem.from_config(load_config(None, sets))
        r = analyse(problem)
        fl = floquet(problem)
        closed, full_closed = "–", "–"
        if problem.law.code == 2:
            kvs = problem.config.control.kvs
            closed = f"{math.exp(-kvs * r.step_duration) / problem.alpha:.10g}"
            # the closed form at the full order's own period, as tests/analysis/test_floquet.py checks it
            full_closed = f"{abs(fl.dominant.real - math.exp(-kvs * fl.period) / problem.alpha):.1e}"
        rel = abs(fl.dominant.real / r.slope - 1)
        print(f"| {name} | {closed} | {r.slope:.10g} | {fl.dominant.real:.10g} | {fl.multiplier_error[0]:.1e} "
              f"| {rel:.1e} | {full_closed} | {abs(fl.multipliers[1]):.1e} |")
    print("\nT (the cyclic step duration, full order): "
          f"{floquet(load_config(None, ['control.law=2', 'control.kvs=2'])).period:.10f} s\n")
    print("Law 2, K_vs = 5, against the integrator's tolerance (rtol = atol):\n")
    print("| tolerance | dominant multiplier | its accuracy estimate | absolute difference from the closed form |")
    print("|---|---|---|---|")
    cfg = load_config(None, ["control.law=2", "control.kvs=5"])
    alpha = Problem.from_config(cfg).alpha
    for tol in (1e-10, 1e-12, 1e-13):
        fl = floquet(cfg, rtol=tol, atol=tol)
        closed = math.exp(-5.0 * fl.period) / alpha
        print(f"| {tol:g} | {fl.dominant.real:.10g} | {fl.multiplier_error[0]:.1e} | {abs(fl.dominant.real - closed):.1e} |")
    print()


def finite_differences() -> None:
    print("## Finite differences (method fd) against the monodromy, law 2 K_vs = 2\n")
    print("| method | difference step | dominant multiplier |\n|---|---|---|")
    cfg = load_config(None, ["control.law=2", "control.kvs=2"])
    print(f"| monodromy | – | {floquet(cfg).dominant.real:.7f} |")
    for step in (1e-6, 1e-5, 1e-4):
        print(f"| fd | {step:g} | {floquet(cfg, method='fd', fd_step=step).dominant.real:.7f} |")
    print()


def grid_study() -> None:
    print("## Reduced model against the grid (analysis.grid)\n")
    print("| grid | sdot_c(1) law 1 | Delta law 1 | basin law 1 [1/s] | Delta law 2 K_vs = 2 | basin law 2 K_vs = 2 |")
    print("|---|---|---|---|---|---|")
    for grid in (125, 250, 500, 1000, 2000, 4000):
        r1 = analyse(load_config(None, ["control.law=1", f"analysis.grid={grid}"]))
        r2 = analyse(load_config(None, ["control.law=2", "control.kvs=2", f"analysis.grid={grid}"]))
        print(f"| {grid} | {r1.fixed_point:.12f} | {r1.slope:.12f} | [{r1.basin_min:.11f}, {r1.basin_max:.11f}] "
              f"| {r2.slope:.12f} | [{r2.basin_min:.10f}, {r2.basin_max:.10f}] |")
    print()


def gsn() -> None:
    print("## Gait sensitivity norm (full order, per unit disturbance)\n")
    heads = " | ".join(f"{d} [{DISTURBANCE_UNITS[d]}]" for d in DISTURBANCES)
    print(f"| case | indicator | {heads} |\n|---|---|" + "---|" * len(DISTURBANCES))
    for name, sets in [LAWS[0], LAWS[1], LAWS[3]]:
        g = gait_sensitivity(load_config(None, sets))
        for i, ind in enumerate(INDICATORS):
            cells = " | ".join(f"{g.pair[i, j]:.3e}" for j in range(len(DISTURBANCES)))
            print(f"| {name} | {ind} [{INDICATOR_UNITS[ind]}] | {cells} |")
        cells = " | ".join(f"**{g.norm[j]:.3e}** (± {g.error[j]:.0e})" for j in range(len(DISTURBANCES)))
        print(f"| {name} | GSN (all three) | {cells} |")
    print()


KEYS = ["path.alpha", "path.q_end[1]", "path.q_mid[2]", "cop.start", "cop.end", "robot.torso.mass",
        "robot.torso.com", "robot.thigh.mass", "robot.shank.inertia", "robot.foot.height", "robot.rotor_inertia"]


def derivatives() -> None:
    print("## Elasticities (key / quantity) d quantity / d key\n")
    for name, sets in [LAWS[0], LAWS[1]]:
        cfg = load_config(None, sets)
        keys = KEYS + (["control.kvs"] if cfg.control.law == 2 else [])
        sens = sensitivities(cfg, keys)
        qs = list(sens.values)
        print(f"### {name}\n")
        print("| key | value | " + " | ".join(qs) + " |\n|---|---|" + "---|" * len(qs))
        for key in keys:
            print(f"| {key} | {sens.key_values[key]:.4g} | "
                  + " | ".join(f"{sens.elasticity(key, q):+.3f}" for q in qs) + " |")
        print()


def main() -> None:
    slopes()
    finite_differences()
    grid_study()
    gsn()
    derivatives()


if __name__ == "__main__":
    main()
