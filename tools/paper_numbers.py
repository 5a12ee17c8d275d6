"""Print every reduced-model number quoted in docs/paper-comparison.md.

    python tools/paper_numbers.py

Each table is computed here from the shipped configuration with --set-style overrides; nothing is
typed in by hand. The sensitivity rows bypass the admissibility checks of the path (marked), because
some of those variants (no rotor inertia) violate the take-off hypothesis of the impact.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from copwalk.analysis.poincare import analyse, law1_step_quadrature
from copwalk.config import load_config
from copwalk.core import zd_table as zt
from copwalk.problem import Problem


def zero_dynamics(cfg):
    return Problem.from_config(cfg).zero_dynamics()


def fmt(r) -> str:
    if r.status != "cycle":
        return (f"| {r.status} | – | – | – | [{r.basin_min:.3f}, {r.basin_max:.3f}] | – |")
    return (f"| {r.fixed_point:.4f} | {r.slope:.4f} | {r.mean_speed:.3f} | {r.step_duration:.4f} "
            f"| [{r.basin_min:.3f}, {r.basin_max:.3f}] | [{r.cop_min:.3f}, {r.cop_max:.3f}] |")


HEAD = ("| case | sdot_c(1) [1/s] | slope Delta | mean speed [m/s] | step duration [s] | basin sdot_k(1) [1/s] "
        "| CoP range [m] |\n|---|---|---|---|---|---|---|")


def row(name, overrides=None, cfg=None):
    cfg = cfg or load_config(overrides=overrides or {})
    print(f"| {name} " + fmt(analyse(cfg)))


def unchecked(cfg):
    """Analyse a config whose path would fail the admissibility checks (sensitivity study only)."""
    return analyse(Problem.build(cfg, check=False))


def main() -> None:
    print("## Paper cases (reduced model)\n")
    print(HEAD)
    row("law 1, l^d -0.06 -> 0.18 m")
    row("law 2, K_vs = 2", {"control.law": 2, "control.kvs": 2.0})
    row("law 2, K_vs = 20", {"control.law": 2, "control.kvs": 20.0})
    row("law 2, constant sdot_c = 1", {"control.law": 2, "control.target": 1.0})
    row("law 2, constant sdot_c = 4", {"control.law": 2, "control.target": 4.0})

    print("\n## Law 2, K_vs = 20: one step from sdot(0) (paper: cycle reached in one step for 1.4-2.8)\n")
    z = zero_dynamics(load_config(overrides={"control.law": 2, "control.kvs": 20.0}))
    target = z.table[-1, zt.C_SC]
    print("| sdot(0) [1/s] | sdot(1) [1/s] | relative distance to sdot_c(1) |\n|---|---|---|")
    for s0 in (1.0, 1.4, 2.0, 2.8, 3.2):
        st = z.step(s0)
        print(f"| {s0:.1f} | {st.sdot1:.4f} | {abs(st.sdot1 / target - 1):.2e} |")

    print("\n## Law 1 cross-check: RK4 on the tables vs two quadratures of the model\n")
    cfg = load_config()
    r = analyse(cfg)
    z1 = zero_dynamics(cfg)
    print("| zeta(0) | RK4 zeta(1) | quadrature zeta(1) | relative difference |\n|---|---|---|---|")
    for s0 in (1.2, r.fixed_point / cfg.path.alpha, 3.0):
        zr = 0.5 * z1.step(s0).sdot1 ** 2
        zq = law1_step_quadrature(cfg, 0.5 * s0**2)
        print(f"| {0.5 * s0**2:.6f} | {zr:.12f} | {zq:.12f} | {abs(zr / zq - 1):.1e} |")
    b = law1_step_quadrature(cfg, 0.0)
    a = law1_step_quadrature(cfg, 1.0) - b
    alpha = cfg.path.alpha
    print(f"\nclosed form from the quadratures: zeta(1) = {a:.10f} zeta(0) + {b:.10f}; "
          f"sdot_c(1) = sqrt(2b / (1 - a/alpha^2)) = {np.sqrt(2 * b / (1 - a / alpha**2)):.10f}, "
          f"Delta = a / alpha^2 = {a / alpha**2:.10f}")

    print("\n## Full-order simulation vs the iterated reduced map (perfect model, 20 steps from 1.6x)\n")
    from copwalk.analysis.simulate import simulate

    print("| law | max relative difference of sdot_k(1), k = 1..20 |\n|---|---|")
    for law in (1, 2):
        c = load_config(overrides={"control.law": law})
        sim = simulate(c, record=False)
        zr = zero_dynamics(c)
        x = zr.step(float(sim.sdot0)).sdot1
        reduced = [x]
        for _ in range(len(sim.sdot_end) - 1):
            x = float(zr.return_map(x)[0])
            reduced.append(x)
        diff = np.max(np.abs(np.asarray(sim.sdot_end) / np.asarray(reduced) - 1.0))
        print(f"| {law} | {diff:.1e} |")

    print("\n## Grid convergence (analysis.grid = RK4 intervals in s)\n")
    print("| grid | sdot_c(1) law 1 | Delta law 1 | Delta law 2 K_vs=2 | basin law 1 |\n|---|---|---|---|---|")
    for g in (125, 250, 500, 1000, 2000):
        r1 = analyse(load_config(overrides={"analysis.grid": g}))
        r2 = analyse(load_config(overrides={"analysis.grid": g, "control.law": 2, "control.kvs": 2.0}))
        print(f"| {g} | {r1.fixed_point:.12f} | {r1.slope:.10f} | {r2.slope:.6f} "
              f"| [{r1.basin_min:.7f}, {r1.basin_max:.7f}] |")

    print("\n## Sensitivity of law 1 to modelling choices the paper leaves open (path checks bypassed)\n")
    print(HEAD)
    base = load_config()
    variants = {
        "as shipped": base,
        "no rotor inertia (I_m = 0)": dataclasses.replace(base, robot=dataclasses.replace(base.robot, rotor_inertia=0.0)),
        "gravity 9.80": load_config(overrides={"robot.gravity": 9.80}),
        "h_p -> 0 (ankle on the sole)": dataclasses.replace(
            base, robot=dataclasses.replace(base.robot, foot=dataclasses.replace(base.robot.foot, height=1e-9))),
        "inertias read as about the CoM": load_config(overrides={
            "robot.torso.inertia": 1.8694 + 17.05 * 0.1434**2, "robot.thigh.inertia": 0.25 + 6.8 * 0.123**2,
            "robot.shank.inertia": 0.10 + 3.2 * 0.163**2}),
        "alpha = 1.9": load_config(overrides={"path.alpha": 1.9}),
        "alpha = 2.05": load_config(overrides={"path.alpha": 2.05}),
    }
    for name, c in variants.items():
        print(f"| {name} " + fmt(unchecked(c)))

    print("\n## Sect. 7: CoP profile (law 1)\n")
    print(HEAD)
    for d in (-0.02, -0.01, 0.0, 0.01, 0.02):
        start = max(-0.06, -0.06 + d)
        row(f"l^d {start:+.2f} -> {0.18 + d:+.2f} (shift {d:+.2f})", {"cop.start": start, "cop.end": 0.18 + d})
    for lo, hi in ((0.06, 0.06), (0.03, 0.09), (0.0, 0.12), (-0.03, 0.15), (-0.06, 0.18)):
        row(f"l^d {lo:+.2f} -> {hi:+.2f} (mean 0.06, variation {hi - lo:.2f})", {"cop.start": lo, "cop.end": hi})
    for c in (-0.06, 0.0, 0.05, 0.08, 0.09, 0.1, 0.15):
        row(f"l^d constant {c:+.2f}", {"cop.start": c, "cop.end": c})


if __name__ == "__main__":
    main()
