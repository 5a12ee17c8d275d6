"""Print every number of docs/correction.md: the post-impact Bezier correction in the full-order model.

    python tools/correction_numbers.py            # about two minutes once compiled

Tables: the tracking error and its rate after each impact on uneven ground (table heights +-3 mm),
with and without the correction; sdot at the next impact against the zero dynamics of the corrected
path (solve_ivp); the Floquet multipliers and the gait sensitivity norm with and without it
(epsilon = 0.05 s and 0.2 s, laws 1 and 2); the monodromy against central differences. Nothing is
typed in by hand.
"""

from __future__ import annotations

import numpy as np

from copwalk.analysis import floquet as fq
from copwalk.analysis.correction import corrected_zero_dynamics, tracking_errors
from copwalk.analysis.gsn import DISTURBANCES, gait_sensitivity
from copwalk.analysis.simulate import simulate
from copwalk.config import load_config
from copwalk.problem import Problem

from copwalk.core import correction as co


UNEVEN = ["terrain.distribution=table", "terrain.heights=[-0.003,0.003]", "sim.speed_factor=1.0", "sim.steps=4",
          "sim.rtol=1e-11", "sim.atol=1e-11"]  # as tests/core/test_correction.py


def invariance() -> None:
    print("## Hybrid invariance on uneven ground\n")
    print("`copwalk simulate --set terrain.distribution=table --set \"terrain.heights=[-0.003,0.003]\" --set "
          "sim.speed_factor=1.0 --steps 4 --set sim.rtol=1e-11 --set sim.atol=1e-11 [--set control.correction=bezier]`"
          "\n")
    print("| correction | step | ground before it [mm] | error at s = 0 [rad] | its rate [rad/s] | max error over the "
          "step | max rate | max torque [N m] | sdot_k(1) full order | zero dynamics of the corrected path "
          "(solve_ivp) | relative difference |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for kind in ("none", "bezier"):
        cfg = load_config(None, UNEVEN + [f"control.correction={kind}"])
        sim = simulate(cfg)
        problem = Problem.from_config(cfg)
        err = tracking_errors(sim, problem, kind == "bezier")
        q0, d1, _ = problem.reference.point(0.0)
        for k in range(1, sim.steps_completed + 1):
            row = k - 1
            m = np.flatnonzero(sim.step == k)[0]
            b = co.coefficients(sim.q[m], sim.dq[m], sim.ds[m], q0, d1, cfg.control.blend)
            if kind == "none":
                b = 0 * b
            zd = corrected_zero_dynamics(problem, b, sim.steps.sdot_start[row], sim.steps.s_end[row])
            ground = sim.ground[k - 2] * 1000 if k > 1 else 0.0
            print(f"| {kind} | {k} | {ground:g} | {err[row, 0]:.1e} | {err[row, 1]:.1e} | {err[row, 2]:.1e} | "
                  f"{err[row, 3]:.1e} | {sim.steps.max_torque[row]:.4g} | {sim.steps.sdot_end[row]:.10f} | {zd:.10f} | "
                  f"{abs(zd / sim.steps.sdot_end[row] - 1):.1e} |")
    print()


CASES = [("law 1, eps 0.05", []), ("law 1, eps 0.2", ["control.epsilon=0.2"]),
         ("law 2 K_vs = 5, eps 0.2", ["control.law=2", "control.kvs=5", "control.epsilon=0.2"]),
         ("law 2 K_vs = 20, eps 0.05", ["control.law=2", "control.kvs=20"])]


def multipliers() -> None:
    print("## Floquet multipliers and the gait sensitivity norm\n")
    print("| case | correction | dominant multiplier | reduced slope | difference | its accuracy estimate | "
          "abs(2nd multiplier) | GSN ground | GSN push_x | GSN ankle_torque |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, sets in CASES:
        for kind in ("none", "bezier"):
            cfg = load_config(None, sets + [f"control.correction={kind}"])
            fl = fq.floquet(cfg)
            g = gait_sensitivity(cfg, fl)
            norm = dict(zip(DISTURBANCES, g.norm))
            print(f"| {name} | {kind} | {fl.dominant.real:.12f} | {fl.reduced_slope:.12f} | "
                  f"{abs(fl.dominant.real - fl.reduced_slope):.1e} | {fl.multiplier_error[0]:.1e} | "
                  f"{abs(fl.multipliers[1]):.1e} | {norm['ground']:.6g} | {norm['push_x']:.4g} | "
                  f"{norm['ankle_torque']:.4g} |")
    print()


def against_differences() -> None:
    print("## The monodromy against central differences of the one-step map (law 1, eps 0.2, correction)\n")
    cfg = load_config(None, ["control.epsilon=0.2", "control.correction=bezier"])
    problem = Problem.from_config(cfg)
    z = fq.floquet(problem).fixed_state
    z_off = z.copy()
    z_off[:5] += 1e-3 * np.array([1.0, -2.0, 0.5, 1.0, -1.0])
    z_off[5:] *= 1.02
    print("| state | difference step | max abs(DP - DP_fd) | max abs(DP) | abs(2nd eigenvalue of DP) |")
    print("|---|---|---|---|---|")
    for label, state in (("the cycle", z), ("off the path (q + 1 mrad, dq x 1.02)", z_off)):
        J = fq.monodromy(problem, state)[0]
        ev = np.sort(np.abs(np.linalg.eigvals(J)))[::-1]
        for h in (1e-4, 1e-5, 1e-6):
            J_fd, _ = fq.jacobian(problem, state, h)
            print(f"| {label} | {h:g} | {np.max(np.abs(J - J_fd)):.1e} | {np.max(np.abs(J)):.3g} | {ev[1]:.1e} |")
    print()


def plant_error() -> None:
    print("## The same with the heavier plant of Fig. 12 (configs/paper-model-error.yaml, eps 0.2, correction)\n")
    cfg = load_config("configs/paper-model-error.yaml", ["control.correction=bezier", "control.epsilon=0.2"])
    problem = Problem.from_config(cfg)
    fl = fq.floquet(problem)
    z = fl.fixed_state.copy()
    z[:5] += 1e-3 * np.array([1.0, -2.0, 0.5, 1.0, -1.0])
    z[5:] *= 1.02
    J = fq.monodromy(problem, z)[0]
    print("| multipliers at the cycle (abs, first three) | difference step | max abs(DP - DP_fd) off the path | max abs(DP) |")
    print("|---|---|---|---|")
    for h in (1e-4, 1e-5):
        J_fd, _ = fq.jacobian(problem, z, h)
        print(f"| {', '.join(f'{abs(v):.3g}' for v in fl.multipliers[:3])} | {h:g} | "
              f"{np.max(np.abs(J - J_fd)):.1e} | {np.max(np.abs(J)):.3g} |")
    print()


def epsilon() -> None:
    print("## DP against the joint controller's epsilon (law 1)\n")
    print("| correction | max abs(DP(eps 0.05) - DP(eps 0.2)) / max abs(DP) |")
    print("|---|---|")
    for kind in ("none", "bezier"):
        J = [fq.floquet(load_config(None, [f"control.epsilon={e}", f"control.correction={kind}"])).jacobian
             for e in (0.05, 0.2)]
        print(f"| {kind} | {np.max(np.abs(J[0] - J[1])) / np.max(np.abs(J[0])):.1e} |")
    print()


if __name__ == "__main__":
    invariance()
    multipliers()
    against_differences()
    plant_error()
    epsilon()
