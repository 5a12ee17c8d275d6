"""The numbers of docs/toe-contact.md: the pivot law against the reduced toe rows, the full-order
toe-roll plant on the reduced cycle, the return map's slope and monodromy by central differences, and
where a plant error starts the rotation.

    PYTHONPATH=. python tools/toe_contact_numbers.py [--floquet] [--monodromy [--start=S_R]]

--monodromy: the exact monodromy (copwalk.analysis.toe_monodromy) on the cycle of both laws, its
dominant multiplier against the reduced slope, without the switch's saltation, and against central
differences of the simulator along two directions; then with a plant ankle-torque offset that starts
the rotation early (-40 N m, s_r = 0.7) or, for Sect. 6's heavier plant (configs/paper-model-error.yaml),
late (s_r = 0.65) from the cycle's section state,
against central differences; each with its time and one plain step's (the simulator, rtol 1e-12).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from copwalk.analysis.toe_contact import return_map_jacobian, simulate_toe
from copwalk.config import load_config, with_overrides
from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.core import zd_table as zt
from copwalk.core.toe import foot_angle
from copwalk.problem import Problem


def main() -> None:
    pr = Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"), ["sim.speed_factor=1"]))
    p = pr.pc
    print("s, reduced sddot, full-order sddot, reduced R_z, full-order R_z (sdot = 2, on the path)")
    for s0 in (0.72, 0.85, 0.97):
        v = 2.0
        row = zt.build_table(p, pr.reference.coeffs, pr.cop, pr.lp, np.array([s0, s0, s0]))[0]
        ld = row[zt.C_LD]
        d, a, g = (row[zt.C_D0] + ld * row[zt.C_DL], row[zt.C_A0] + ld * row[zt.C_AL], row[zt.C_G0] + ld * row[zt.C_GL])
        sdd = -(a * v * v + g) / d
        rz = row[zt.C_DL] * sdd + row[zt.C_AL] * v * v + row[zt.C_GL]
        q, d1, _ = pr.reference.point(s0)
        qf, df, _, _ = foot_angle(p, s0, 0)
        x = np.zeros(tl.N_XT)
        x[:5], x[5:10], x[cl.X_S], x[cl.X_SD], x[tl.X_QF], x[tl.X_DQF] = q, d1 * v, s0, v, qf, df * v
        _, aux, _ = tl.pivot_closed_loop(x, pr.pc, pr.pp, pr.reference.coeffs, pr.ctrl)
        print(f"{s0} {sdd!r} {aux[cl.A_SDD]!r} {rz!r} {aux[cl.A_RZ]!r}")
    r = simulate_toe(pr, steps=4, rtol=1e-11, atol=1e-12)
    print("four steps:", r["outcome"], "sdot(1)", r["sdot_end"], "rotation s", r["rotation_s"], r["start_mode"],
          "q_f at landing (deg)", np.degrees(r["qf_impact"]), "old toe v_z", [float(v[1]) for v in r["v_toe"]])
    print("reduced fixed point", pr.cycle.fixed_point, "slope", pr.cycle.slope)
    fp, alpha = pr.cycle.fixed_point, pr.alpha
    q0, d10, _ = pr.reference.point(0.0)
    for h in (1e-3, 1e-4):
        ends = []
        for k in (1, -1):
            sd0 = fp / alpha * (1 + k * h)
            x = np.zeros(cl.N_X)
            x[:5], x[5:10], x[cl.X_SD] = q0, d10 * sd0, sd0
            ends.append(simulate_toe(pr, steps=1, x0=x, rtol=1e-12, atol=1e-12)["sdot_end"][0])
        print(f"central-difference slope h = {h:g}: {(ends[0] - ends[1]) / (2 * h * fp / alpha) / alpha!r}")
    for bias in (-40.0, -34.0, -3.0, 3.0, 60.0, 120.0):
        c = pr.ctrl.copy()
        c[cl.K_ANKLE_BIAS], c[cl.K_NOMINAL] = bias, 0.0
        rb = simulate_toe(pr, steps=2, ctrl=c)
        print(f"ankle offset {bias:+g} N m: {rb['outcome']}, rotation s {rb['rotation_s']}, {rb['start_mode']}")
    for factor in (1.0, 1.6):
        p2 = Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"),
                                                ["control.law=2", f"sim.speed_factor={factor}"]))
        r2 = simulate_toe(p2, steps=3)
        print(f"law 2 from {factor} x the cyclic speed: {r2['outcome']}, sdot(1) {r2['sdot_end']!r}, rotation s "
              f"{r2['rotation_s']}, {r2['start_mode']}; reduced {p2.cycle.fixed_point!r}, slope {p2.cycle.slope!r}")
    if "--floquet" in sys.argv:
        t0 = time.time()
        x0 = simulate_toe(pr, steps=1, rtol=1e-12, atol=1e-12)["x_end"]
        ev = np.linalg.eigvals(return_map_jacobian(pr, x0, h=1e-5))
        ev = ev[np.argsort(-np.abs(ev))]
        print(f"monodromy by central differences (h = 1e-5, {time.time() - t0:.0f} s): {ev[0]!r}, "
              f"the others below {np.max(np.abs(ev[1:])):.2g}")
    if "--monodromy" in sys.argv:
        monodromy_numbers()


def monodromy_numbers() -> None:
    from copwalk.analysis.toe_monodromy import toe_monodromy

    extra = [f"path.toe_roll={{start: {a.split('=', 1)[1]}, angle: 2.0}}" for a in sys.argv if a.startswith("--start=")]
    for law in (1, 2):
        pl = Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"),
                                                ["sim.speed_factor=1", f"control.law={law}", *extra]))
        q0, d1, _ = pl.reference.point(0.0)
        z = np.concatenate([q0, d1 * pl.cycle.fixed_point / pl.alpha])
        for salt in (True, False):
            t0 = time.time()
            pz, D, info = toe_monodromy(pl, z, saltation=salt)
            ev = np.linalg.eigvals(D)
            ev = ev[np.argsort(-np.abs(ev))]
            print(f"law {law} exact monodromy{'' if salt else ' WITHOUT the saltation at s_r'} ({time.time() - t0:.1f} s,"
                  f" rotation {info['start_mode']} s = {info['rotation_s']!r}): dominant {ev[0].real!r}, reduced "
                  f"slope {pl.cycle.slope!r}, difference {ev[0].real - pl.cycle.slope:.2g}; |others| <= "
                  f"{np.max(np.abs(ev[1:])):.2g}; |P(z) - z| {np.max(np.abs(pz - z)):.2g}")
            if law == 1 and salt:
                _against_differences(pl, z, D, None, d1)
    if extra:
        return
    heavier = ["plant_error.torso.mass=0.5", "plant_error.torso.inertia=0.3", "plant_error.thigh.mass=0.1",
               "plant_error.thigh.inertia=0.1", "plant_error.shank.mass=0.3", "plant_error.shank.inertia=0.3"]
    for case, sets, bias in (("early", ["path.toe_roll={start: 0.7, angle: 2.0}"], -40.0), ("late", heavier, None)):
        pl = Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"), ["sim.speed_factor=1", *sets]))
        q0, d1, _ = pl.reference.point(0.0)
        z = np.concatenate([q0, d1 * pl.cycle.fixed_point / pl.alpha])
        c = pl.ctrl.copy()
        if bias is not None:
            c[cl.K_ANKLE_BIAS], c[cl.K_NOMINAL] = bias, 0.0
        t0 = time.perf_counter()
        pz, D, info = toe_monodromy(pl, z, ctrl=c)
        t_mono = time.perf_counter() - t0
        t0 = time.perf_counter()
        simulate_toe(pl, steps=1, x0=pl.state(z[:5], z[5:10], 0.0), ctrl=c.copy(), rtol=1e-12, atol=1e-12)
        t_plain = time.perf_counter() - t0
        D0 = toe_monodromy(pl, z, ctrl=c, saltation=False)[1]
        plant = "the heavier plant, s_r = 0.65" if bias is None else f"ankle offset {bias:+g} N m, {sets[0]}"
        print(f"{case} ({plant}): rotation {info['start_mode']} "
              f"s = {info['rotation_s']!r}, monodromy {t_mono:.2f} s, plain step {t_plain:.2f} s "
              f"({t_mono / t_plain:.2f} plain steps); |D - D without the rotation's saltations| "
              f"{np.max(np.abs(D - D0)):.2g}")
        _against_differences(pl, z, D, c, d1)


def _against_differences(pl, z, D, ctrl, d1) -> None:
    from copwalk.analysis.toe_monodromy import _fd_map

    for name, v in (("on the path (sdot)", np.concatenate([np.zeros(5), d1])), ("dq_3", np.eye(10)[7])):
        for h in (1e-3, 1e-4, 1e-5):
            e = [_fd_map(pl, z + sg * h * v, 1e-12, 1e-12, ctrl)[1] for sg in (1.0, -1.0)]
            fd = (e[0] - e[1]) / (2.0 * h)
            print(f"  D v - central differences along {name}, h = {h:g}: {np.max(np.abs(D @ v - fd)):.2g}"
                  f" (|fd| {np.max(np.abs(fd)):.3g})")


if __name__ == "__main__":
    main()
