"""The pivoting closed loop (copwalk.core.toe_loop): the controller of the toe-rotation sub-phase.

The foot row of the 6-DoF model gives sddot, the other five rows the torques: the plant then follows
the desired accelerations of all six coordinates (its own solve agrees with the controller's
ddQ^d); with the foot flat before s_r the pivoting loop is law 1 with the CoP at the toe; the work
of the torques is the energy gained by the pivoting robot; the guards.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import laws
from copwalk.core import status
from copwalk.core import toe_loop as tl
from copwalk.core import toe_model as toe
from copwalk.core.toe import foot_angle
from copwalk.core.biped import P_HP, P_LMAX, joint_positions, swing_foot_height
from copwalk.problem import Problem

S_R = 0.7  # configs/toe-roll.yaml: s_r 0.7, q_f^d(1) 2 deg


@pytest.fixture(scope="module")
def problem():
    return Problem.from_config(load_config("configs/toe-roll.yaml"))


def foot_reference(problem, s):
    """(q_f^d, its first two s-derivatives) of the controller's toe roll (copwalk.core.toe)."""
    return foot_angle(problem.pc, s, 0)[:3]


def _state(problem, s, sdot, rng=None, scale=0.0):
    q, d1, _ = problem.reference.point(s)
    qf, dqf, _ = foot_reference(problem, s)
    x = np.zeros(tl.N_XT)
    x[:5], x[5:10], x[cl.X_S], x[cl.X_SD] = q, d1 * sdot, s, sdot
    x[tl.X_QF], x[tl.X_DQF] = qf, dqf * sdot
    if rng is not None:
        x[:10] += rng.uniform(-scale, scale, 10)
        x[tl.X_QF] += rng.uniform(0.0, scale)
        x[tl.X_DQF] += rng.uniform(-scale, scale)
    return x


def _ctrl(problem, nominal: bool, ankle_bias: float = 0.0):
    c = problem.ctrl.copy()
    c[cl.K_NOMINAL] = 1.0 if nominal and ankle_bias == 0.0 else 0.0
    c[cl.K_ANKLE_BIAS] = ankle_bias
    return c


def _rhs(problem, x, ctrl):
    return tl.pivot_closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, ctrl)


def test_the_plant_follows_the_six_desired_accelerations(problem):
    """On and off the path: the torques from the five joint rows make the plant's own 6-DoF solve
    (K_NOMINAL 0) give the controller's ddQ^d = Q^d' sddot + Q^d'' sdot^2 + psi / eps^2, the foot's
    acceleration included, and its foot row is satisfied (no torque on the foot)."""
    rng = np.random.default_rng(11)
    for k in range(8):
        x = _state(problem, rng.uniform(0.62, 0.98), rng.uniform(0.8, 1.6), rng, 0.05 if k else 0.0)
        dx1, aux1, c1 = _rhs(problem, x, _ctrl(problem, True))
        dx0, aux0, c0 = _rhs(problem, x, _ctrl(problem, False))
        assert c1 == c0 == status.COMPLETED
        assert np.max(np.abs(dx1 - dx0)) < 1e-9 * max(1.0, np.max(np.abs(dx1)))
        # the plant's foot row: M_6[f] ddQ + h_6[f] = 0
        Q = np.concatenate([[x[tl.X_QF]], x[:5]])  # the model's Q: the ankle from the foot's normal
        dQ = np.concatenate([[x[tl.X_DQF]], x[5:10]])
        ddQ = np.concatenate([[dx0[tl.X_DQF]], dx0[5:10]])
        Q[5] -= Q[0]
        dQ[5] -= dQ[0]
        ddQ[5] -= ddQ[0]
        M, h, _, _, _ = toe.toe_dynamics_terms(problem.pp, Q, dQ)
        assert abs(M[0] @ ddQ + h[0]) < 1e-9 * np.max(np.abs(h))
        assert np.allclose(M[1:] @ ddQ + h[1:], aux0[cl.A_TQ:cl.A_TQ + 5], rtol=0, atol=1e-9)
        if k == 0:  # on the path: the errors are zero, ddQ = Q' sddot + Q'' sdot^2
            q, d1, d2 = problem.reference.point(x[cl.X_S])
            qf, df, d2f = foot_reference(problem, x[cl.X_S])
            sd, sdd = x[cl.X_SD], aux1[cl.A_SDD]
            assert np.allclose(dx1[5:10], d1 * sdd + d2 * sd**2, rtol=0, atol=1e-12)
            assert dx1[tl.X_DQF] == pytest.approx(df * sdd + d2f * sd**2, abs=1e-12)
            assert aux1[cl.A_ERR] == 0.0 and aux1[tl.A_QF_ERR] == 0.0


def test_flat_foot_before_s_r_is_law_1_with_the_cop_at_the_toe(problem):
    """With the foot flat and its reference flat (s <= s_r), the pivoting loop's sddot and torques
    are the flat loop's under law 1 with l^d = l_max: the foot row is eq. (11) at the toe."""
    lmax = problem.pc[P_LMAX]
    cop = np.array([0.0, 2.0, 0.0, 1.0, lmax, lmax])  # piecewise linear, constant l_max
    lp = problem.lp  # the default config's law is law 1
    assert int(lp[laws.LP_CODE]) == laws.LAW_TRACK
    rng = np.random.default_rng(2)
    for k in range(5):
        x = _state(problem, rng.uniform(0.2, S_R), rng.uniform(0.8, 1.6))
        if k:
            x[:10] += rng.uniform(-0.03, 0.03, 10)
        dx, aux, _ = _rhs(problem, x, _ctrl(problem, True))
        dxf, auxf, _ = cl.closed_loop(x[:cl.N_X].copy(), problem.pc, problem.pp, problem.reference.coeffs, cop, lp,
                                      _ctrl(problem, True), laws.MODE_NATURAL)
        assert aux[cl.A_SDD] == pytest.approx(auxf[cl.A_SDD], rel=1e-11, abs=1e-11)
        assert np.allclose(aux[cl.A_TQ:cl.A_TQ + 5], auxf[cl.A_TQ:cl.A_TQ + 5], rtol=1e-11, atol=1e-9)
        assert np.allclose(dx[:cl.N_X], dxf, rtol=1e-11, atol=1e-9)
        assert abs(dx[tl.X_DQF]) < 1e-9  # the plant's foot stays flat with the CoP exactly at the toe
        assert auxf[cl.A_COP] == pytest.approx(lmax, abs=1e-12)
        assert aux[cl.A_RZ] == pytest.approx(auxf[cl.A_RZ], rel=1e-12)


def test_work_of_the_torques_is_the_energy_gained(problem):
    """A plant different from the controller (an ankle-torque offset): integrated with SciPy, the
    torques' work W equals the pivoting robot's change of kinetic plus potential energy."""
    ctrl = _ctrl(problem, False, ankle_bias=3.0)
    x0 = _state(problem, 0.7, 1.2)

    def f(_, x):
        return _rhs(problem, x, ctrl)[0]

    sol = solve_ivp(f, (0.0, 0.12), x0, rtol=1e-11, atol=1e-12, method="DOP853")
    x1 = sol.y[:, -1]
    k0, p0 = tl.pivot_energy(problem.pp, x0)
    k1, p1 = tl.pivot_energy(problem.pp, x1)
    gained = (k1 + p1) - (k0 + p0)
    assert abs(gained) > 1.0  # the test moves energy
    assert x1[cl.X_W] == pytest.approx(gained, rel=1e-7)
    assert x1[tl.X_QF] > x0[tl.X_QF]  # still rotating forward


def test_guards(problem):
    ctrl = _ctrl(problem, True)
    x = _state(problem, 0.8, 1.2)
    _, aux, _ = _rhs(problem, x, ctrl)
    g = np.empty(cl.N_EV)
    tl.pivot_guards_into(x, aux, ctrl, g)
    assert g[cl.E_HEEL] == x[tl.X_QF] > 0.0
    assert g[cl.E_TOOK_OFF] == aux[cl.A_RZ] > 0.0
    assert tl.PIVOT_EVENT_CODE[cl.E_HEEL] == status.HEEL_DOWN == 13
    # with the foot flat the swing sole's height is the flat model's; turned, the ankle's rise adds
    x0 = x.copy()
    x0[tl.X_QF] = 0.0
    _, aux0, _ = _rhs(problem, x0, ctrl)
    assert aux0[cl.A_SWING] == pytest.approx(swing_foot_height(problem.pc, x[:5]), abs=1e-14)
    # turned, the swing sole's height is the ankle's rise above the toe plus the swing ankle's height
    # above the stance ankle  minus h_p
    r_a = np.empty(6)
    toe.ankle_from_toe_into(problem.pc, x[tl.X_QF], r_a, 0)
    swing = joint_positions(problem.pc, x[:5])[5]  # q_5 is the shank's absolute angle
    assert aux[cl.A_SWING] == pytest.approx(r_a[1] + swing[1] - problem.pc[P_HP], abs=1e-14)
    assert abs(aux[cl.A_SWING] - aux0[cl.A_SWING]) > 1e-3  # the foot's angle matters (3 mm at q_f = 0.04)


def _sig(x, a, delta):
    """sign(x) |x|^a regularised as docs/simulation.md states it: x (x^2 + delta^2)^((a - 1) / 2)."""
    return x * (x * x + delta * delta) ** ((a - 1.0) / 2.0)


def test_finite_time_feedback_on_all_six_coordinates(problem):
    """Off the path, every coordinate's acceleration (the foot's too) is eq. (18)-(20):
    ddQ_k = Q_k' sddot + Q_k'' sdot^2 + psi_k / eps^2, psi of eq. (19) on e = Q - Q^d(s) (computed
    here from the formula, not from the kernel's series)."""
    c = problem.ctrl
    eps, nu, delta = c[cl.K_EPS], c[cl.K_NU], c[cl.K_DELTA]
    rng = np.random.default_rng(23)
    for _ in range(6):
        x = _state(problem, rng.uniform(0.65, 0.95), rng.uniform(0.9, 1.5), rng, 0.04)
        dx, aux, _ = _rhs(problem, x, _ctrl(problem, False))
        s, sd, sdd = x[cl.X_S], x[cl.X_SD], aux[cl.A_SDD]
        q, d1, d2 = problem.reference.point(s)
        qf, df, d2f = foot_reference(problem, s)
        Qd = np.concatenate([[qf], q])
        D1 = np.concatenate([[df], d1])
        D2 = np.concatenate([[d2f], d2])
        Q = np.concatenate([[x[tl.X_QF]], x[:5]])
        dQ = np.concatenate([[x[tl.X_DQF]], x[5:10]])
        e = Q - Qd
        z = eps * (dQ - D1 * sd)
        phi = e + _sig(z, 2.0 - nu, delta) / (2.0 - nu)
        psi = -_sig(z, nu, delta) - _sig(phi, nu / (2.0 - nu), delta)
        expected = D1 * sdd + D2 * sd**2 + psi / eps**2
        got = np.concatenate([[dx[tl.X_DQF]], dx[5:10]])
        assert abs(psi[0]) / eps**2 > 1.0  # the foot's error is fed back, visibly (rad/s^2)
        assert np.allclose(got, expected, rtol=1e-9, atol=1e-9)
