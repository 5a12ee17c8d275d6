"""The post-impact Bezier correction (control.correction: bezier): its formulas, hybrid invariance on
uneven ground, the full-order run against the zero dynamics of the corrected path, and the exact
monodromy with the correction's dependence on the post-impact state."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from copwalk.analysis import floquet as fq
from copwalk.analysis.correction import corrected_zero_dynamics, tracking_errors
from copwalk.analysis.simulate import simulate
from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import correction as co
from copwalk.core import correction_tangents as ct
from copwalk.core import variational as va
from copwalk.problem import Problem

UNEVEN = ["terrain.distribution=table", "terrain.heights=[-0.003,0.003]", "sim.speed_factor=1.0", "sim.steps=4",
          "sim.rtol=1e-11", "sim.atol=1e-11"]


def test_the_tangent_layout_is_the_variational_one():
    assert (ct.N_V, ct.V_Q, ct.V_DQ, ct.V_SD) == (va.N_V, va.V_Q, va.V_DQ, va.V_SD)


def test_the_bezier_correction_meets_its_end_conditions():
    rng = np.random.default_rng(3)
    b = rng.normal(size=(5, co.N_BERN))
    sc = 0.4
    q, d1, d2, d3 = co.evaluate(b, sc, 0.0)
    assert np.allclose(q, b[:, 0], rtol=0, atol=1e-15)
    assert np.allclose(d1, 4.0 * (b[:, 1] - b[:, 0]) / sc, rtol=1e-14, atol=1e-14)
    assert np.allclose(d2, 12.0 * (b[:, 2] - 2 * b[:, 1] + b[:, 0]) / sc**2, rtol=1e-13, atol=1e-12)
    # against numpy's Bernstein polynomial and its derivatives, inside the blend
    sig = np.polynomial.Polynomial([0.0, 1.0 / sc])
    for s in (0.05, 0.2, 0.37):
        got = co.evaluate(b, sc, s)
        for i in range(5):
            poly = sum(b[i, k] * math.comb(4, k) * sig**k * (1 - sig) ** (4 - k) for k in range(5))
            for m in range(4):
                assert got[m][i] == pytest.approx(poly.deriv(m)(s) if m else poly(s), rel=1e-12, abs=1e-10)
    # with b_2 = b_3 = b_4 = 0 it vanishes with two derivatives at s_c, and is zero beyond
    b[:, 2:] = 0.0
    near = co.evaluate(b, sc, sc * (1 - 1e-3))
    nearer = co.evaluate(b, sc, sc * (1 - 5e-4))
    for m in range(3):  # q_c^(m) ~ (s_c - s)^(3 - m)
        assert nearer[m] / near[m] == pytest.approx(np.full(5, 0.5 ** (3 - m)), rel=2e-3)
    assert all(np.all(v == 0.0) for v in co.evaluate(b, sc, sc))


@pytest.fixture(scope="module")
def uneven():
    runs = {}
    for kind in ("none", "bezier"):
        cfg = load_config(None, UNEVEN + [f"control.correction={kind}"])
        runs[kind] = (simulate(cfg), Problem.from_config(cfg))
    return runs


def test_with_the_correction_the_tracking_error_starts_and_stays_zero_on_uneven_ground(uneven):
    sim, problem = uneven["bezier"]
    assert sim.outcome.label == "completed" and sim.steps_completed == 4
    assert np.all(np.abs(sim.ground) == 0.003) and len(set(sim.ground)) == 2  # steps up and down
    err = tracking_errors(sim, problem, True)
    assert np.all(err[:, 0] <= 1e-14) and np.all(err[:, 1] <= 1e-12)  # zero to round-off after each impact
    assert np.all(err[:, 2] <= 1e-10) and np.all(err[:, 3] <= 1e-8)  # and the zero dynamics stays invariant
    assert np.all(sim.steps.error_start[:4] <= 1e-14)  # the kernel's own error is against q^d + q_c


def test_without_the_correction_the_post_impact_state_is_off_the_path(uneven):
    sim, problem = uneven["none"]
    err = tracking_errors(sim, problem, False)
    assert np.all(err[1:, 0] > 1e-3) and np.all(err[1:, 1] > 1e-2)
    assert np.all(sim.steps.error_start[1:4] > 1e-3)
    # and the transient is what the correction removes: the torques it needed
    assert sim.max_torque > 1.5 * uneven["bezier"][0].max_torque


def test_the_full_order_run_is_the_zero_dynamics_of_the_corrected_path(uneven):
    sim, problem = uneven["bezier"]
    q0, d1, _ = problem.reference.point(0.0)
    for k in (2, 3, 4):  # steps that start after an impact on uneven ground
        m = np.flatnonzero(sim.step == k)[0]
        b = co.coefficients(sim.q[m], sim.dq[m], sim.ds[m], q0, d1, problem.config.control.blend)
        assert np.max(np.abs(b)) > 1e-3
        row = k - 1
        got = corrected_zero_dynamics(problem, b, sim.steps.sdot_start[row], sim.steps.s_end[row])
        assert got == pytest.approx(sim.steps.sdot_end[row], rel=1e-9)
        # the nominal path's zero dynamics from the same sdot is another speed: the check can fail
        assert abs(corrected_zero_dynamics(problem, 0 * b, sim.steps.sdot_start[row], sim.steps.s_end[row])
                   - sim.steps.sdot_end[row]) > 1e-4


@pytest.fixture(scope="module")
def slow_controller():
    """epsilon = 0.2 s: without the correction the tracking errors do not die within a step."""
    out = {}
    for kind in ("none", "bezier"):
        cfg = load_config(None, ["control.epsilon=0.2", f"control.correction={kind}"])
        out[kind] = (fq.floquet(cfg), Problem.from_config(cfg))
    return out


def test_with_the_correction_the_reduced_slope_is_the_only_nonzero_multiplier(slow_controller):
    fl, problem = slow_controller["bezier"]
    assert fl.converged
    assert abs(fl.dominant.real - fl.reduced_slope) <= 1e-8
    assert abs(fl.dominant.real - fl.reduced_slope) <= fl.multiplier_error[0]
    assert np.all(np.abs(fl.multipliers[1:]) < 1e-10)  # the transverse errors are zeroed at each impact
    none, _ = slow_controller["none"]
    assert np.abs(none.multipliers[1]) > 1e-6  # without it they are not


def test_the_monodromy_with_the_correction_equals_central_differences(slow_controller):
    fl, problem = slow_controller["bezier"]
    z = fl.fixed_state.copy()
    z_off = z.copy()  # a post-impact state off the path, as on uneven ground: db != 0 along every column
    z_off[:5] += 1e-3 * np.array([1.0, -2.0, 0.5, 1.0, -1.0])
    z_off[5:] *= 1.02
    for state in (z, z_off):
        J = fq.monodromy(problem, state)[0]
        J_fd, outcome = fq.jacobian(problem, state, 1e-5)
        assert np.max(np.abs(J - J_fd)) < 1e-5 * np.max(np.abs(J))
    ev = np.sort(np.abs(np.linalg.eigvals(fq.monodromy(problem, z_off)[0])))[::-1]
    assert ev[1] < 1e-10 < ev[0]


def test_with_the_correction_the_step_map_does_not_depend_on_the_joint_controller(slow_controller):
    """With the tracking error zero from each impact on, the motion is the corrected path's zero dynamics:
    the finite-time controller's epsilon drops out of DP (it does not without the correction)."""
    fl_slow, _ = slow_controller["bezier"]
    fl_fast = fq.floquet(load_config(None, ["control.correction=bezier"]))
    scale = np.max(np.abs(fl_fast.jacobian))
    assert np.max(np.abs(fl_slow.jacobian - fl_fast.jacobian)) < 1e-7 * scale
    none_slow, _ = slow_controller["none"]
    none_fast = fq.floquet(load_config(None, []))
    assert np.max(np.abs(none_slow.jacobian - none_fast.jacobian)) > 1e-4 * scale


def test_the_kernel_run_with_the_correction_matches_solve_ivp():
    """An initial state off the path (sim.joint_offset, sim.velocity_error) is corrected like a post-impact
    one: the hybrid kernel against scipy's RK45 driver of the same closed loop (analysis.scipy_check)."""
    from copwalk.analysis.scipy_check import simulate_scipy

    sets = ["control.correction=bezier", "sim.joint_offset=[0.3,-0.2,0.1,0.2,-0.1]",
            "sim.velocity_error=[2,-1,1,0.5,-2]", "sim.speed_factor=1.0", "sim.rtol=1e-10", "sim.atol=1e-10"]
    cfg = load_config(None, sets)
    problem = Problem.from_config(cfg)
    sim = simulate(cfg, steps=2)
    ref = simulate_scipy(problem, steps=2)
    assert sim.steps.error_start[0] <= 1e-14  # corrected at once
    assert np.allclose(sim.sdot_end, ref["sdot_end"], rtol=1e-7, atol=0)
    plain = simulate(load_config(None, sets[1:]), steps=2)
    assert plain.steps.error_start[0] > 1e-3 and abs(plain.sdot_end[0] - sim.sdot_end[0]) > 1e-4


def test_with_the_correction_the_gait_sensitivity_does_not_depend_on_the_joint_controller(slow_controller):
    from copwalk.analysis.gsn import gait_sensitivity

    fl_slow, problem_slow = slow_controller["bezier"]
    fast = Problem.from_config(load_config(None, ["control.correction=bezier"]))
    slow_norm = gait_sensitivity(problem_slow, fl_slow).norm
    fast_norm = gait_sensitivity(fast).norm
    # a ground change acts at the impact, which the correction absorbs: epsilon drops out of its norm;
    # a push or the ankle offset acts mid-step, where the joint controller's transient answers it
    assert slow_norm[0] == pytest.approx(fast_norm[0], rel=1e-8)
    assert np.all(np.abs(slow_norm[1:] / fast_norm[1:] - 1) > 1e-3)
    none_slow, problem_none = slow_controller["none"]
    none_norm = gait_sensitivity(problem_none, none_slow).norm
    assert abs(none_norm[0] / slow_norm[0] - 1) > 1e-2  # the ground's norm: 28.11 without, 29.47 with


def test_the_monodromy_with_the_correction_and_a_plant_error_equals_central_differences():
    """The heavier plant of Fig. 12 (the plant's own solve in the correction's tangent term): no invariance
    (the controller's model is wrong, the second multiplier is not zero), but DP stays exact."""
    cfg = load_config(Path(__file__).parents[2] / "configs" / "paper-model-error.yaml",
                      ["control.correction=bezier", "control.epsilon=0.2"])
    problem = Problem.from_config(cfg)
    assert problem.ctrl[cl.K_NOMINAL] == 0.0
    fl = fq.floquet(problem)
    assert fl.converged and abs(fl.multipliers[1]) > 1e-3
    z = fl.fixed_state.copy()
    z[:5] += 1e-3 * np.array([1.0, -2.0, 0.5, 1.0, -1.0])
    z[5:] *= 1.02
    J = fq.monodromy(problem, z)[0]
    J_fd, _ = fq.jacobian(problem, z, 1e-4)
    assert np.max(np.abs(J - J_fd)) < 1e-6 * np.max(np.abs(J))


# A post-impact state whose corrected path sends the pole of (29) through the foot at s = 0.025 < s_c: law 2's
# branch switches there at the middle of the gap, where sddot jumps (between the clamps at heel and toe, of
# order 1e7 near the pole: an artificial state, found by a seeded search over e0, e1, that no walking gait
# meets, but a step that completes and whose switch must carry the guard's dependence on b).
SWITCH_E0 = [-0.031992961295482694, 0.06081170867893684, -0.14200694881000026, 0.0032295383931636823,
             0.12400181153090653]
SWITCH_E1 = [-0.07558925779611453, 0.07016027486303744, 0.8717880978505975, 1.1196346409535214, -0.7737533393616225]


def test_a_law2_switch_inside_the_corrected_stretch_carries_the_guards_dependence_on_b():
    from copwalk.analysis.simulate import no_push
    from copwalk.core import hybrid as hy
    from copwalk.core import step_table as st

    cfg = load_config(None, ["control.law=2", "control.kvs=20", "control.correction=bezier"])
    problem = Problem.from_config(cfg)
    q0, d1, _ = problem.reference.point(0.0)
    sd0 = problem.initial_state()[cl.X_SD]
    z = np.concatenate([np.real(q0) + SWITCH_E0, (np.real(d1) + SWITCH_E1) * sd0])
    x0 = problem.state(z[:5], z[5:], 0.0)
    code, _, _, _, _, _, table, rec, *_ = hy.simulate_steps(
        x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
        problem.closed_loop_lp, problem.ctrl, 1, fq.RTOL, fq.ATOL, cfg.sim.max_time, True, 0, np.zeros(1),
        problem.restart, no_push(), *hy.tangent_work(0))
    assert code == 0 and table[0, st.T_SWITCHES] >= 1
    s, sdd = rec[st.TS_S], rec[st.TS_SDD]
    jump = (sdd[:-1] * sdd[1:] < 0) & (np.minimum(np.abs(sdd[:-1]), np.abs(sdd[1:])) > 1e6)
    assert np.any(jump) and np.all(s[:-1][jump] < cfg.control.blend)  # sddot jumps heel <-> toe before s_c
    J, outcome, _ = fq.monodromy(problem, z)
    J_fd, outcome_fd = fq.jacobian(problem, z, 1e-5)
    assert outcome.label == outcome_fd.label == "completed"
    assert np.max(np.abs(J - J_fd)) < 1e-5 * np.max(np.abs(J))  # 2.0e-6; without dg/db 0.94
