"""Finite-duration pushes (push.duration > 0, copwalk.core.push_force): the generalised force is
J_p^T F, the plant's equations of motion and its reaction include it while the controller's torques
do not, the push's end is a time event on which the integration lands, the plant's momenta change
by the force's impulse over the push (integrated independently), the run tends to the impulse's as
the duration tends to 0 (first order), and a direction the impulse calls infeasible at any size gets
a finite, non-zero bound."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from copwalk.analysis.push import _start_state, push_vector, pushed_walk, survivable
from copwalk.config import ConfigError, load_config
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core.biped import P_G, P_MASS, dynamics_terms, gravity_forces
from copwalk.core.laws import NATURAL
from copwalk.core.push_force import generalised_force
from copwalk.core.resets import PUSH_HIP, PUSH_TORSO, push_jacobian, push_response
from copwalk.core.step_table import T_SD1, T_TIMPACT, TS_DQ, TS_Q, TS_RX, TS_RZ, TS_S, TS_SD, TS_T, TS_TQ, TS_W
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

S_PUSH = 0.3


@pytest.fixture(scope="module")
def setup():
    cfg = load_config(None, ["push.recovery_steps=2", "push.tolerance=1"])
    problem = Problem.from_config(cfg)
    return problem, _start_state(problem)


def _run(problem, x0, push, n=1, record=True):
    return hy.simulate_steps(x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
                             problem.closed_loop_lp, problem.ctrl, n, 1e-10, 1e-10, 30.0, record, 0, np.zeros(n),
                             problem.restart, push, *hy.tangent_work(0))


def _forced_ctrl(problem, fx, fz, point):
    ctrl = problem.ctrl.copy()
    ctrl[cl.K_PUSH_FX] = fx
    ctrl[cl.K_PUSH_FZ] = fz
    ctrl[cl.K_PUSH_POINT] = point
    return ctrl


def _loop(problem, x, ctrl):
    return cl.closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.closed_loop_lp,
                          ctrl, NATURAL)


def test_the_generalised_force_is_the_push_jacobians_transpose(setup):
    problem, _ = setup
    rng = np.random.default_rng(3)
    for point in (PUSH_HIP, PUSH_TORSO):
        for _ in range(5):
            q = rng.uniform(-0.6, 0.6, 5)
            f = rng.normal(0.0, 50.0, 2)
            expect = push_jacobian(problem.pp, q, point).T @ f
            assert np.allclose(generalised_force(problem.pp, q, point, f[0], f[1]), expect, rtol=1e-13, atol=1e-12)


def test_the_plant_feels_the_force_and_the_controller_does_not(setup):
    """M_p ddq + h_p = Gamma + J_p^T F; the ground supplies m a_G + m g e_z - F; Gamma is the same
    with and without F (the controller acts on the state only)."""
    problem, x0 = setup
    x = x0.copy()
    x[cl.X_DQ:cl.X_DQ + 5] += np.array([0.1, -0.2, 0.3, 0.05, -0.1])  # off the path
    pp = problem.pp
    for point in (PUSH_HIP, PUSH_TORSO):
        fx, fz = 80.0, -30.0
        dx0, aux0, _ = _loop(problem, x, problem.ctrl)
        dx, aux, code = _loop(problem, x, _forced_ctrl(problem, fx, fz, point))
        assert code == 0
        q, dq = x[cl.X_Q:cl.X_Q + 5], x[cl.X_DQ:cl.X_DQ + 5]
        M, h, _, jg, quad = dynamics_terms(pp, q, dq)
        ddq = aux[cl.A_DDQ:cl.A_DDQ + 5]
        tq = aux[cl.A_TQ:cl.A_TQ + 5]
        assert np.array_equal(tq, aux0[cl.A_TQ:cl.A_TQ + 5])
        gen = push_jacobian(pp, q, point).T @ np.array([fx, fz])
        assert np.allclose(M @ ddq + h, tq + gen, rtol=0, atol=1e-9 * np.abs(tq + gen).max())
        assert not np.allclose(ddq, aux0[cl.A_DDQ:cl.A_DDQ + 5], atol=1e-3)
        m = pp[P_MASS]
        reaction = m * (jg @ ddq + quad) + np.array([0.0, m * pp[P_G]]) - np.array([fx, fz])
        assert abs(aux[cl.A_RX] - reaction[0]) < 1e-9 * m * pp[P_G]
        assert abs(aux[cl.A_RZ] - reaction[1]) < 1e-9 * m * pp[P_G]
        assert np.array_equal(dx[cl.X_SD], dx0[cl.X_SD])  # sddot: the controller's law, unaware


def _window(problem, x0, d, ix, iz, point="hip"):
    """The recorded run with the push at S_PUSH: (the state at the push's start, its time, the two
    records at its end (force on, force off), the records)."""
    out = _run(problem, x0, push_vector(S_PUSH, ix, iz, point, d))
    assert out[0] == Outcome.COMPLETED
    rec = out[7]
    i0 = int(np.argmin(np.abs(rec[TS_S] - S_PUSH)))
    assert abs(rec[TS_S, i0] - S_PUSH) < 1e-10
    return rec, i0


def _state(rec, j):
    x = np.zeros(cl.N_X)
    x[cl.X_Q:cl.X_Q + 5] = rec[TS_Q:TS_Q + 5, j]
    x[cl.X_DQ:cl.X_DQ + 5] = rec[TS_DQ:TS_DQ + 5, j]
    x[cl.X_S] = rec[TS_S, j]
    x[cl.X_SD] = rec[TS_SD, j]
    x[cl.X_W] = rec[TS_W, j]
    return x


def test_the_push_ends_on_a_located_time_event(setup):
    """A recorded point lies on t_p + d to round-off, twice: the last point with the force and the
    first without; the reaction jumps there by -(m J_g M^-1 J_p^T - I) F, the torques do not jump."""
    problem, x0 = setup
    d, ix = 0.1, -6.0
    rec, i0 = _window(problem, x0, d, ix, 0.0)
    t_end = rec[TS_T, i0] + d
    at = np.flatnonzero(np.abs(rec[TS_T] - t_end) < 1e-12)
    assert len(at) == 2 and at[1] == at[0] + 1
    on, off = at
    rows = [*range(TS_Q, TS_DQ + 5), TS_S, TS_SD]
    assert np.array_equal(rec[rows, on], rec[rows, off])
    assert np.allclose(rec[TS_TQ:TS_TQ + 5, on], rec[TS_TQ:TS_TQ + 5, off], rtol=0, atol=1e-9)
    _, reaction = push_response(problem.pp, rec[TS_Q:TS_Q + 5, on].copy(), PUSH_HIP)
    jump = -reaction @ np.array([ix / d, 0.0])
    assert abs(jump[0]) > 1.0
    assert np.allclose([rec[TS_RX, off] - rec[TS_RX, on], rec[TS_RZ, off] - rec[TS_RZ, on]], jump, rtol=1e-7,
                       atol=1e-7)


def test_the_momenta_change_by_the_pushs_impulse(setup):
    """Over the push [t_p, t_p + d], integrated independently (SciPy's DOP853 from the kernel's state
    at t_p): the robot's linear momentum changes by int R dt + F d - m g d e_z, and the generalised
    momentum of the stance-ankle angle q5 (the angular momentum about the ankle; M does not depend on
    q5) by int (Gamma_5 - dV/dq5 + (J_p^T F)_5) dt; the kernel's state at the push's end is SciPy's to
    the integrators' tolerance."""
    problem, x0 = setup
    pp = problem.pp
    m = pp[P_MASS]
    for point, name in ((PUSH_HIP, "hip"), (PUSH_TORSO, "torso")):
        d, ix, iz = 0.1, -6.0, 2.0
        f = np.array([ix, iz]) / d
        rec, i0 = _window(problem, x0, d, ix, iz, name)
        t0 = rec[TS_T, i0]
        end = int(np.flatnonzero(np.abs(rec[TS_T] - (t0 + d)) < 1e-12)[0])
        ctrl = _forced_ctrl(problem, f[0], f[1], point)

        def ode(_, z, ctrl=ctrl, point=point):
            x = z[:cl.N_X]
            dx, aux, _ = _loop(problem, x, ctrl)
            q = x[cl.X_Q:cl.X_Q + 5]
            gen = push_jacobian(pp, q, point).T @ f
            return np.concatenate([dx, [aux[cl.A_RX], aux[cl.A_RZ],
                                        aux[cl.A_TQ + 4] - gravity_forces(pp, q)[4] + gen[4]]])

        z0 = np.concatenate([_state(rec, i0), np.zeros(3)])
        sol = solve_ivp(ode, (t0, t0 + d), z0, method="DOP853", rtol=1e-12, atol=1e-12)
        z1 = sol.y[:, -1]
        x_a, x_b = z0[:cl.N_X], z1[:cl.N_X]
        assert np.allclose(x_b[:cl.N_X - 1], _state(rec, end)[:cl.N_X - 1], rtol=0, atol=1e-7)

        def momenta(x):
            q, dq = x[cl.X_Q:cl.X_Q + 5], x[cl.X_DQ:cl.X_DQ + 5]
            M, _, _, jg, _ = dynamics_terms(pp, q, dq)
            return m * (jg @ dq), (M @ dq)[4]

        (pa, sa), (pb, sb) = momenta(x_a), momenta(x_b)
        expect = z1[cl.N_X:cl.N_X + 2] + f * d - np.array([0.0, m * pp[P_G] * d])
        assert np.allclose(pb - pa, expect, rtol=0, atol=1e-8)
        assert abs((sb - sa) - z1[cl.N_X + 2]) < 1e-8
        assert np.linalg.norm(f * d) > 1.0  # the impulse is far above the tolerance


def test_a_short_push_tends_to_the_impulse_to_first_order(setup):
    """sdot_k(1) and the impact time of the pushed step against the impulse's, for d = 8, 4, 2, 1 ms:
    the error halves with d (the force's centre lags the impulse by d / 2)."""
    problem, x0 = setup
    ix, iz = -8.0, 0.0
    ref = _run(problem, x0, push_vector(S_PUSH, ix, iz, "hip"), record=False)[6][0]
    errs = []
    for d in (0.008, 0.004, 0.002, 0.001):
        row = _run(problem, x0, push_vector(S_PUSH, ix, iz, "hip", d), record=False)[6][0]
        errs.append(max(abs(row[T_SD1] - ref[T_SD1]), abs(row[T_TIMPACT] - ref[T_TIMPACT])))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 1e-3
    assert np.all((orders > 0.9) & (orders < 1.1)), (errs, orders)


def test_an_infeasible_direction_gets_a_finite_bound(setup):
    """The forward push at the hip at mid-step lifts the foot at any size as an impulse; spread over
    0.2 s the walk survives a finite impulse, and just above it fails."""
    problem, x0 = setup
    assert pushed_walk(problem, x0, 0.5, 0.01, 1.0) == (Outcome.TOOK_OFF, 1)
    cfg = load_config(None, ["push.recovery_steps=2", "push.tolerance=1", "push.duration=0.2"])
    finite = Problem.from_config(cfg)
    bound, code, step, _ = survivable(finite, x0, 0.5, 1.0)
    assert 1.0 < bound < cfg.push.max_impulse
    assert pushed_walk(finite, x0, 0.5, bound, 1.0)[0] == Outcome.COMPLETED
    assert pushed_walk(finite, x0, 0.5, bound + cfg.push.tolerance, 1.0) == (code, step) != (Outcome.COMPLETED, 0)


def test_the_duration_is_checked_and_left_out_at_its_default():
    from copwalk.config import config_hash, to_yaml

    assert "duration" not in to_yaml(load_config())
    assert config_hash(load_config(None, ["push.duration=0"])) == config_hash(load_config())
    assert math.isclose(load_config(None, ["push.duration=0.05"]).push.duration, 0.05)
    with pytest.raises(ConfigError, match="push.duration"):
        load_config(None, ["push.duration=-0.1"])
