"""Pushes and rough ground in the toe roll's contact-mode simulator (copwalk.analysis.toe_push): the
pivoting robot's generalised force against the push point's kinematics, the pivoting loop's plant and
toe reaction with a finite push's force, the finite push's momentum balance and its run against an
independent piecewise integration, the impulse as the finite push's limit, a zero push equal to the
unpushed walk, an impulse that turns the flat foot about its toe, and the landing on a foothold at
height h."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from copwalk.analysis import toe_push as tp
from copwalk.analysis.push import _start_state, push_vector
from copwalk.analysis.toe_contact import simulate_toe
from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core import toe_loop as tl
from copwalk.core.biped import P_COM, P_G, P_HP, P_MASS, joint_positions, link_angles
from copwalk.core.push_force import pivot_generalised_force
from copwalk.core.resets import PUSH_HIP, PUSH_TORSO
from copwalk.core.toe_model import ankle_from_toe_into, toe_dynamics_terms
from copwalk.problem import Problem

TOL = ["sim.rtol=1e-10", "sim.atol=1e-10"]


@pytest.fixture(scope="module")
def setup():
    problem = Problem.from_config(load_config("configs/toe-roll.yaml", TOL))
    return problem, _start_state(problem)


def _stop(s, step=1):
    push = np.zeros(hy.N_PU)
    push[hy.PU_STEP], push[hy.PU_S], push[hy.PU_STOP] = step, s, 1.0
    return push


def _point(pp, Q, point):
    """The push point from the toe at Q (independent kinematics: the ankle on its circle, the joint
    positions of the flat model at q~, the torso's centre of mass along link 2)."""
    q = np.array(Q[1:], dtype=np.float64)
    q[4] += Q[0]
    ank = np.empty(6)
    ankle_from_toe_into(pp, Q[0], ank, 0)
    p = ank[:2] + joint_positions(pp, q)[2]
    if point == PUSH_TORSO:
        b = link_angles(q)[2]
        p = p + pp[P_COM + 2] * np.array([math.sin(b), math.cos(b)])
    return p


def test_the_pivot_force_is_the_virtual_work_of_the_push(setup):
    """J_p(Q)^T F from central differences of the push point's position in Q (h = 1e-6)."""
    problem, _ = setup
    pp = problem.pp
    rng = np.random.default_rng(5)
    for point in (PUSH_HIP, PUSH_TORSO):
        for _ in range(4):
            Q = np.concatenate([[rng.uniform(0.0, 0.3)], rng.uniform(-0.5, 0.5, 5)])
            F = rng.normal(0.0, 40.0, 2)
            J = np.empty((2, 6))
            for k in range(6):
                e = np.zeros(6)
                e[k] = 1e-6
                J[:, k] = (_point(pp, Q + e, point) - _point(pp, Q - e, point)) / 2e-6
            got = pivot_generalised_force(pp, Q, point, F[0], F[1])
            assert np.allclose(got, J.T @ F, rtol=0, atol=1e-7 * np.abs(F).max())


def _pivot_state(problem, x0, s):
    r = simulate_toe(problem, steps=1, x0=x0, push=_stop(s))
    assert r["outcome"] == "completed" and len(r["x_end"]) == tl.N_XT
    return r["x_end"]


def _ctrl(problem, fx, fz, point=PUSH_HIP):
    ctrl = problem.ctrl.copy()
    ctrl[cl.K_PUSH_FX], ctrl[cl.K_PUSH_FZ], ctrl[cl.K_PUSH_POINT] = fx, fz, point
    return ctrl


def test_the_pivoting_plant_feels_the_force_and_the_controller_does_not(setup):
    """M_6 ddQ + h_6 = (0, Gamma) + J_p^T F; the toe supplies m a_G + m g e_z - F; Gamma and sddot
    are the same with and without F."""
    problem, x0 = setup
    pp = problem.pp
    x = _pivot_state(problem, x0, 0.8)
    for point in (PUSH_HIP, PUSH_TORSO):
        fx, fz = 70.0, -25.0
        dx0, aux0, _ = tl.pivot_closed_loop(x, problem.pc, pp, problem.reference.coeffs, problem.ctrl)
        dx, aux, code = tl.pivot_closed_loop(x, problem.pc, pp, problem.reference.coeffs, _ctrl(problem, fx, fz, point))
        assert code == 0
        Q, dQ = tp.to_q(x)
        M, h, _, jg, quad = toe_dynamics_terms(pp, Q, dQ)
        ddQ = np.concatenate([[aux[tl.A_DDQF]], aux[cl.A_DDQ:cl.A_DDQ + 5]])
        ddQ[5] -= ddQ[0]
        tq = aux[cl.A_TQ:cl.A_TQ + 5]
        assert np.array_equal(tq, aux0[cl.A_TQ:cl.A_TQ + 5]) and dx[cl.X_SD] == dx0[cl.X_SD]
        rhs = np.concatenate([[0.0], tq]) + pivot_generalised_force(pp, Q, point, fx, fz)
        assert np.allclose(M @ ddQ + h, rhs, rtol=0, atol=1e-9 * np.abs(rhs).max())
        assert abs(aux[tl.A_DDQF] - aux0[tl.A_DDQF]) > 1e-2
        m = pp[P_MASS]
        R = m * (jg @ ddQ + quad) + np.array([0.0, m * pp[P_G]]) - np.array([fx, fz])
        assert np.allclose([aux[cl.A_RX], aux[cl.A_RZ]], R, rtol=0, atol=1e-9 * m * pp[P_G])


def _pivot_field(problem, ctrl):
    def f(t, y):
        return tl.pivot_closed_loop(y, problem.pc, problem.pp, problem.reference.coeffs, ctrl)[0]
    return f


def _com_velocity(pp, x):
    Q, dQ = tp.to_q(x)
    return toe_dynamics_terms(pp, Q, dQ)[3] @ dQ


def test_a_finite_push_on_the_toe_changes_the_momentum_by_its_impulse(setup):
    """From the pivoting state at s = 0.75, the force I/d for d, integrated independently (DOP853):
    m (v_G(d) - v_G(0)) = int R dt + I - m g d e_z, R the pivoting loop's toe reaction; and the
    simulator's pushed step lands where the piecewise run (stop at the push, the independent
    integration over d, the simulator from there unpushed) lands."""
    problem, x0 = setup
    pp = problem.pp
    m = pp[P_MASS]
    s_p, d, ix, iz = 0.75, 0.05, -4.0, 1.5
    x = _pivot_state(problem, x0, s_p)
    ctrl = _ctrl(problem, ix / d, iz / d)
    sol = solve_ivp(_pivot_field(problem, ctrl), (0.0, d), x, method="DOP853", rtol=1e-12, atol=1e-12,
                    dense_output=True)
    ts = np.linspace(0.0, d, 2001)
    aux = [tl.pivot_closed_loop(sol.sol(t), problem.pc, pp, problem.reference.coeffs, ctrl)[1] for t in ts]
    R = np.array([a[[cl.A_RX, cl.A_RZ]] for a in aux])
    w = np.full(len(ts), 2.0)
    w[1:-1:2], w[0], w[-1] = 4.0, 1.0, 1.0
    impulse_R = (d / (len(ts) - 1) / 3.0) * (w @ R)  # Simpson
    dp = m * (_com_velocity(pp, sol.y[:, -1]) - _com_velocity(pp, x))
    expect = impulse_R + np.array([ix, iz]) - np.array([0.0, m * pp[P_G] * d])
    assert np.allclose(dp, expect, rtol=0, atol=1e-8)
    assert np.abs(dp - impulse_R + np.array([0.0, m * pp[P_G] * d])).max() > 1.0  # the push is felt
    pushed = simulate_toe(problem, steps=1, x0=x0, push=push_vector(s_p, ix, iz, "hip", d))
    rest = simulate_toe(problem, steps=1, x0=sol.y[:, -1])
    assert pushed["outcome"] == rest["outcome"] == "completed"
    assert abs(pushed["sdot_end"][0] - rest["sdot_end"][0]) < 1e-6
    plain = simulate_toe(problem, steps=1, x0=x0)
    assert abs(pushed["sdot_end"][0] - plain["sdot_end"][0]) > 1e-3


def test_the_impulse_on_the_toe_is_the_finite_pushs_limit(setup):
    """The pivoting robot's jump (toe held) against the force I/d over d, independently integrated: the
    velocities differ by O(d) (ratio ~2 when d halves)."""
    problem, x0 = setup
    pp = problem.pp
    x = _pivot_state(problem, x0, 0.8)
    ix, iz = -3.0, 0.0
    label, y = tp.pivot_impulse(pp, x, ix, iz, PUSH_HIP, np.inf)
    assert label is None
    assert abs(y[tl.X_DQF] - x[tl.X_DQF]) > 1e-2
    errs = []
    for d in (1e-4, 5e-5):
        sol = solve_ivp(_pivot_field(problem, _ctrl(problem, ix / d, iz / d)), (0.0, d), x, method="DOP853",
                        rtol=1e-12, atol=1e-12)
        v = sol.y[[*range(cl.X_DQ, cl.X_DQ + 5), tl.X_DQF], -1]
        errs.append(np.abs(v - y[[*range(cl.X_DQ, cl.X_DQ + 5), tl.X_DQF]]).max())
    assert errs[1] < 3e-2 * np.abs(y[cl.X_DQ:cl.X_DQ + 5] - x[cl.X_DQ:cl.X_DQ + 5]).max()
    assert 1.9 < errs[0] / errs[1] < 2.1  # first order in d: the jump is the limit


def test_a_zero_push_is_the_unpushed_walk(setup):
    """Impulse 0 (at once or over 0.1 s) at s = 0.3 and s = 0.8 of step 1: three steps as without it
    (the integration only restarts at the push: the integrator's tolerance)."""
    problem, x0 = setup
    plain = simulate_toe(problem, steps=2, x0=x0)
    for s in (0.3, 0.8):
        for d in (0.0, 0.1):
            r = simulate_toe(problem, steps=2, x0=x0, push=push_vector(s, 0.0, 0.0, "hip", d))
            assert r["outcome"] == "completed" and r["start_mode"] == plain["start_mode"]
            assert np.allclose(r["sdot_end"], plain["sdot_end"], rtol=1e-8, atol=0)
            assert np.allclose(r["rotation_s"], plain["rotation_s"], rtol=0, atol=1e-8)


def test_an_impulse_the_flat_foot_cannot_take_turns_it_about_its_toe(setup):
    """At s = 0.5, 5 N s forward and 9.5 deg down: the flat contact would have to pull (I_Rz <= 0), the
    pivoting robot's jump presses the toe and lifts the heel: the foot turns (start ``push``) and the
    walk goes on in the pivot mode to the landing; the next step rotates at s_r again."""
    problem, x0 = setup
    pp = problem.pp
    x = simulate_toe(problem, steps=1, x0=x0, push=_stop(0.5))["x_end"]
    a = math.radians(-9.5)
    ix, iz = 5.0 * math.cos(a), 5.0 * math.sin(a)
    from copwalk.core.resets import apply_push

    ok, irz, _ = apply_push(pp, x[:cl.N_X].copy(), ix, iz, PUSH_HIP, 0, 0)
    assert not ok and irz < 0.0
    label, y = tp.flat_impulse(pp, x, ix, iz, PUSH_HIP, np.inf)
    assert label is None and len(y) == tl.N_XT and y[tl.X_DQF] > 0.0 and y[tl.X_QF] == 0.0
    label_p, y_p = tp.pivot_impulse(pp, np.concatenate([x, [0.0, 0.0]]), ix, iz, PUSH_HIP, np.inf)
    assert label_p is None and np.array_equal(y, y_p)
    r = simulate_toe(problem, steps=2, x0=x0, push=push_vector(0.5, ix, iz, "hip"))
    assert r["start_mode"][:1] == ["push"] and abs(r["rotation_s"][0] - 0.5) < 1e-9
    assert r["outcome"] == "completed" and r["start_mode"] == ["push", "at_s_r"]
    assert tp.flat_impulse(pp, x, ix, iz, PUSH_HIP, 0.1)[0] == "slipped"  # the toe's cone


@pytest.mark.parametrize("h", [0.004, -0.004])
def test_the_landing_on_a_foothold_at_height_h(setup, h):
    """The step lands when the swing sole reaches h (its height at the impact state, from the joint
    positions with the stance foot on its toe, equals h to 1e-9 m), later on a lower foothold and
    earlier on a higher one; ground 0 is the flat-ground walk bit for bit."""
    problem, x0 = setup
    pp = problem.pp
    flat = simulate_toe(problem, steps=2, x0=x0)
    assert np.array_equal(simulate_toe(problem, steps=2, x0=x0, ground=np.zeros(2))["sdot_end"], flat["sdot_end"])
    r = simulate_toe(problem, steps=2, x0=x0, ground=np.array([h, 0.0]))
    assert r["outcome"] == "completed" and r["start_mode"][0] == "at_s_r"
    xi = r["x_impact"][0]
    ank = np.empty(6)
    ankle_from_toe_into(pp, xi[tl.X_QF], ank, 0)
    sole = ank[1] + joint_positions(pp, xi[cl.X_Q:cl.X_Q + 5].copy())[5, 1] - pp[P_HP]
    assert abs(sole - h) < 1e-9
    assert (r["t_impact"][0] - flat["t_impact"][0]) * h < 0.0
    assert r["sdot_end"][1] != flat["sdot_end"][1]


def test_the_late_modes_flat_plant_feels_the_force(setup):
    """The ``late`` mode (flat plant, pivot law's torques): with a force, M ddq + h = Gamma + J_p^T F and
    the CoP from the foot's balance with R = m (J_g ddq + quad) + m g e_z - F; without one, the same
    CoP as eq. (11) of the unforced dynamics (1e-9 m): the two routes are one physics."""
    from copwalk.core.biped import dynamics_terms
    from copwalk.core.resets import push_jacobian

    problem, x0 = setup
    pp = problem.pp
    x = simulate_toe(problem, steps=1, x0=x0, push=_stop(0.5))["x_end"]
    torque = np.array([10.0, -20.0, 5.0, 8.0, -30.0])
    q, dq = x[cl.X_Q:cl.X_Q + 5].copy(), x[cl.X_DQ:cl.X_DQ + 5].copy()
    M, h, _, jg, quad = dynamics_terms(pp, q, dq)
    m = pp[P_MASS]
    ddq0, l0, rz0 = tp.late_dynamics(pp, x, torque, problem.ctrl)
    R0 = m * (jg @ ddq0 + quad) + np.array([0.0, m * pp[P_G]])
    assert abs(l0 - (-(torque[4] + pp[P_HP] * R0[0]) / R0[1])) < 1e-9 and abs(rz0 - R0[1]) < 1e-9 * m * pp[P_G]
    fx, fz = 60.0, -20.0
    ddq, l, rz = tp.late_dynamics(pp, x, torque, _ctrl(problem, fx, fz))
    gen = push_jacobian(pp, q, PUSH_HIP).T @ np.array([fx, fz])
    assert np.allclose(M @ ddq + h, torque + gen, rtol=0, atol=1e-9 * np.abs(torque + gen).max())
    R = m * (jg @ ddq + quad) + np.array([0.0, m * pp[P_G]]) - np.array([fx, fz])
    assert abs(rz - R[1]) < 1e-9 * m * pp[P_G] and abs(l - (-(torque[4] + pp[P_HP] * R[0]) / R[1])) < 1e-12
    assert abs(l - l0) > 1e-3
