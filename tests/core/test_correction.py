"""The post-impact Bezier correction (control.correction: bezier): its formulas, hybrid invariance on
uneven ground, the full-order run against the zero dynamics of the corrected path, and the exact
monodromy with the correction's dependence on the post-impact state."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from copwalk.analysis import floquet as fq
from copwalk.analysis.simulate import simulate
from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import correction as co
from copwalk.core import correction_tangents as ct
from copwalk.core import variational as va
from copwalk.core.laws import NATURAL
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


def _errors(sim, problem, corrected):
    """Per step: the tracking error q - q^d - q_c and its rate dq - (q^d' + q_c') sdot, at the start and
    their largest over the step, from the recorded series (q_c from the step's initial state)."""
    q0, d1, _ = problem.reference.point(0.0)
    sc = problem.config.control.blend
    out = []
    for k in range(1, sim.steps_completed + 1):
        m = sim.step == k
        q, dq, s, sd = sim.q[m], sim.dq[m], sim.s[m], sim.ds[m]
        b = co.coefficients(q[0], dq[0], sd[0], q0, d1, sc) if corrected else np.zeros((5, co.N_BERN))
        e = np.empty(len(s))
        de = np.empty(len(s))
        for i in range(len(s)):
            r, r1, *_ = co.evaluate(b, sc, s[i])
            qd, qd1, _ = problem.reference.point(s[i])
            e[i] = np.max(np.abs(q[i] - qd - r))
            de[i] = np.max(np.abs(dq[i] - (qd1 + r1) * sd[i]))
        out.append((e[0], de[0], e.max(), de.max()))
    return np.array(out)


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
    err = _errors(sim, problem, True)
    assert np.all(err[:, 0] <= 1e-14) and np.all(err[:, 1] <= 1e-12)  # zero to round-off after each impact
    assert np.all(err[:, 2] <= 1e-10) and np.all(err[:, 3] <= 1e-8)  # and the zero dynamics stays invariant
    assert np.all(sim.steps.error_start[:4] <= 1e-14)  # the kernel's own error is against q^d + q_c


def test_without_the_correction_the_post_impact_state_is_off_the_path(uneven):
    sim, problem = uneven["none"]
    err = _errors(sim, problem, False)
    assert np.all(err[1:, 0] > 1e-3) and np.all(err[1:, 1] > 1e-2)
    assert np.all(sim.steps.error_start[1:4] > 1e-3)
    # and the transient is what the correction removes: the torques it needed
    assert sim.max_torque > 1.5 * uneven["bezier"][0].max_torque


def _zero_dynamics_end(problem, b, sd0, s_end):
    """sdot at s_end of the 1-DoF zero dynamics on the corrected path q^d + q_c, by solve_ivp in s on
    zeta = sdot^2 / 2 (sddot from the closed loop at the state on the corrected path, where psi = 0)."""
    ctrl = problem.ctrl.copy()
    ctrl[cl.K_CORR + co.C_B: cl.K_CORR + co.C_B + co.N_B] = b.ravel()
    sc = problem.config.control.blend

    def rhs(s, zeta):
        sd = math.sqrt(2.0 * zeta[0])
        qd, qd1, _ = problem.reference.point(s)
        r, r1, *_ = co.evaluate(b, sc, s)
        x = np.zeros(cl.N_X)
        x[cl.X_Q:cl.X_Q + 5] = qd + r
        x[cl.X_DQ:cl.X_DQ + 5] = (qd1 + r1) * sd
        x[cl.X_S] = s
        x[cl.X_SD] = sd
        _, aux, code = cl.closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
                                      problem.closed_loop_lp, ctrl, NATURAL)
        return [aux[cl.A_SDD]]

    sol = solve_ivp(rhs, (0.0, s_end), [0.5 * sd0 * sd0], method="DOP853", rtol=1e-12, atol=1e-12)
    return math.sqrt(2.0 * sol.y[0, -1])


def test_the_full_order_run_is_the_zero_dynamics_of_the_corrected_path(uneven):
    sim, problem = uneven["bezier"]
    q0, d1, _ = problem.reference.point(0.0)
    for k in (2, 3, 4):  # steps that start after an impact on uneven ground
        m = np.flatnonzero(sim.step == k)[0]
        b = co.coefficients(sim.q[m], sim.dq[m], sim.ds[m], q0, d1, problem.config.control.blend)
        assert np.max(np.abs(b)) > 1e-3
        row = k - 1
        got = _zero_dynamics_end(problem, b, sim.steps.sdot_start[row], sim.steps.s_end[row])
        assert got == pytest.approx(sim.steps.sdot_end[row], rel=1e-9)
        # the nominal path's zero dynamics from the same sdot is another speed: the check can fail
        assert abs(_zero_dynamics_end(problem, 0 * b, sim.steps.sdot_start[row], sim.steps.s_end[row])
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
