"""Physics of the single-support and impact models of Sect. 2 (copwalk.problem.model over copwalk.core.biped).

Where a quantity can be computed a second way, the test computes it from the documented convention
(docs/model.md) written out again here, link by link, with velocities by complex-step differentiation,
so that the closed-form core is checked against first principles rather than against itself.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import null_space

from copwalk.core import biped as core
from copwalk.core.linalg import cholesky_solve
from copwalk.problem.model import Biped

SETTINGS = settings(max_examples=40, deadline=None)

# Sensible ranges of q (rad): knees flexed forward, hips around the upright posture, shank +-45 deg.
Q_LOW = np.radians([-5.0, 120.0, -5.0, 100.0, -45.0])
Q_HIGH = np.radians([70.0, 240.0, 90.0, 230.0, 45.0])


def _vectors(low, high):
    return st.tuples(*[st.floats(lo, hi) for lo, hi in zip(low, high)]).map(np.array)


configurations = _vectors(Q_LOW, Q_HIGH)
velocities = _vectors(-4.0 * np.ones(5), 4.0 * np.ones(5))  # rad/s
accelerations = _vectors(-8.0 * np.ones(5), 8.0 * np.ones(5))  # rad/s^2


# ---- the convention, written out independently of the core ------------------------------------------


def _u(b):
    """Unit vector of direction b, measured from the upward vertical towards +x."""
    return np.array([np.sin(b), np.cos(b)])


def _links(p):
    """(lengths, masses, joint->CoM distances, inertias about the CoM) from the raw parameter entries."""
    length = p[core.P_LEN : core.P_LEN + 5]
    mass = p[core.P_LINK_MASS : core.P_LINK_MASS + 5]
    d = p[core.P_COM : core.P_COM + 5]
    inertia_joint = p[core.P_INERTIA : core.P_INERTIA + 5]
    return length, mass, d, inertia_joint - mass * d**2  # parallel-axis theorem


def _geometry(p, q):
    """Absolute angles, joints (ankle, knee, hip, head, swing knee, swing ankle) and link CoMs.

    q1 stance knee flexion, q2 stance hip (thigh to torso), q3 swing knee flexion, q4 swing hip
    (torso to swing thigh), q5 stance shank from the vertical; forward (clockwise) positive.
    Works on complex q for complex-step derivatives.
    """
    length, _, d, _ = _links(p)
    b0 = q[4]
    b1 = b0 - q[0]
    b2 = b1 + np.pi - q[1]
    b3 = b2 + q[3]
    b4 = b3 + q[2]
    ankle = np.zeros(2, dtype=np.asarray(q).dtype)
    knee = ankle + length[0] * _u(b0)
    hip = knee + length[1] * _u(b1)
    head = hip + length[2] * _u(b2)
    knee2 = hip + length[3] * _u(b3)
    ankle2 = knee2 + length[4] * _u(b4)
    coms = np.array(
        [
            knee - d[0] * _u(b0),  # shank CoM measured from the knee
            hip - d[1] * _u(b1),  # thigh CoM measured from the hip
            hip + d[2] * _u(b2),
            hip + d[3] * _u(b3),
            knee2 + d[4] * _u(b4),
        ]
    )
    return np.array([b0, b1, b2, b3, b4]), np.array([ankle, knee, hip, head, knee2, ankle2]), coms


def _rates(p, q, dq):
    """d/dt of (angles, joints, CoMs) at (q, dq) by complex step: exact to rounding."""
    step = 1e-30
    b, joints, coms = _geometry(p, q + 1j * step * dq)
    return b.imag / step, joints.imag / step, coms.imag / step


def _cross(r, v):
    """Planar moment r x v, clockwise (forward) positive: z v_x - x v_z."""
    return r[..., 1] * v[..., 0] - r[..., 0] * v[..., 1]


def _kinetic_energy(p, q, dq, base_velocity=np.zeros(2)):
    """Sum over links of 1/2 m v^2 + 1/2 I w^2, plus the rotors 1/2 I_m dq_i^2 (i = 1..4)."""
    _, mass, _, inertia = _links(p)
    omega, _, v_rel = _rates(p, q, dq)
    v = v_rel + base_velocity
    return 0.5 * (mass @ np.sum(v**2, axis=1) + inertia @ omega**2 + p[core.P_ROTOR] * dq[:4] @ dq[:4])


def _angular_momentum(p, q, dq, point=np.zeros(2), base_velocity=np.zeros(2)):
    """Angular momentum of the links about `point` (stance-ankle frame), forward positive."""
    _, mass, _, inertia = _links(p)
    omega, _, v_rel = _rates(p, q, dq)
    _, _, coms = _geometry(p, q)
    return mass @ _cross(coms - point, v_rel + base_velocity) + inertia @ omega


def _momentum_along(p, q, dq, base_velocity, delta):
    """Generalized momentum of the floating-base (7-DOF) robot along delta = (dq_e, dv_A): dK/d(velocity) . delta.

    K is quadratic in the velocities, so (K(v + delta) - K(v - delta)) / 4 is exact.
    """
    plus = _kinetic_energy(p, q, dq + delta[:5], base_velocity + delta[5:])
    minus = _kinetic_energy(p, q, dq - delta[:5], base_velocity - delta[5:])
    return 0.25 * (plus - minus)


def _com(p, q):
    _, mass, _, _ = _links(p)
    return mass @ _geometry(p, q)[2] / mass.sum()


def _com_velocity(p, q, dq, base_velocity=np.zeros(2)):
    _, mass, _, _ = _links(p)
    return mass @ _rates(p, q, dq)[2] / mass.sum() + base_velocity


def _com_acceleration(p, q, dq, ddq):
    """d^2 f(q(t))/dt^2 = df/dq ddq + dq^T d2f/dq2 dq, by a second central difference in time."""
    tau = 1e-4
    f = [_com(p, q + dq * t + 0.5 * ddq * t * t) for t in (-tau, 0.0, tau)]
    return (f[0] - 2.0 * f[1] + f[2]) / tau**2


# ---- parameters -----------------------------------------------------------------------------------------


def test_parameters_are_the_papers(robot):
    """Sect. 2.1: link data, foot size, rotor inertia; total mass 37.05 kg."""
    p = robot.params
    np.testing.assert_allclose(p[core.P_LEN : core.P_LEN + 5], [0.4, 0.4, 0.625, 0.4, 0.4])
    np.testing.assert_allclose(p[core.P_LINK_MASS : core.P_LINK_MASS + 5], [3.2, 6.8, 17.05, 6.8, 3.2])
    np.testing.assert_allclose(p[core.P_COM : core.P_COM + 5], [0.163, 0.123, 0.1434, 0.123, 0.163])
    np.testing.assert_allclose(p[core.P_INERTIA : core.P_INERTIA + 5], [0.10, 0.25, 1.8694, 0.25, 0.10])
    assert robot.foot == pytest.approx((0.08, 0.06, 0.20))
    assert p[core.P_ROTOR] == pytest.approx(0.83)
    assert robot.mass == pytest.approx(37.05)


# ---- inertia matrix ------------------------------------------------------------------------------------


@SETTINGS
@given(q=configurations, q5_shift=st.floats(-1.0, 1.0))
def test_mass_matrix_spd_and_independent_of_q5(robot, q, q5_shift):
    M = robot.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 1e-3
    shifted = q.copy()
    shifted[4] += q5_shift
    np.testing.assert_allclose(robot.mass_matrix(shifted), M, rtol=0, atol=1e-12)  # M = M(q_c)


@SETTINGS
@given(q=configurations, dq=velocities)
def test_kinetic_energy_matches_link_by_link_sum(robot, q, dq):
    """1/2 dq^T M dq equals sum 1/2 m v_c^2 + 1/2 I_c w^2 + rotors, from the convention alone."""
    kinetic, _ = robot.energy(q, dq)
    assert kinetic == pytest.approx(_kinetic_energy(robot.params, q, dq), rel=1e-12, abs=1e-12)


@SETTINGS
@given(q=configurations)
def test_rotor_inertia_only_on_the_actuated_diagonal(robot, q):
    without = robot.params.copy()
    without[core.P_ROTOR] = 0.0
    difference = robot.mass_matrix(q) - Biped(without).mass_matrix(q)
    rotor = robot.params[core.P_ROTOR]
    np.testing.assert_allclose(difference, np.diag([rotor, rotor, rotor, rotor, 0.0]), rtol=0, atol=1e-12)


# ---- bias forces ---------------------------------------------------------------------------------------


def _central_difference(fun, q, step=1e-6):
    """Stack of d fun / d q_k, k = 0..4, by central differences."""
    out = []
    for k in range(5):
        e = np.zeros(5)
        e[k] = step
        out.append((np.asarray(fun(q + e)) - np.asarray(fun(q - e))) / (2.0 * step))
    return np.array(out)


@SETTINGS
@given(q=configurations, dq=velocities)
def test_bias_is_christoffel_plus_gradient_of_potential(robot, q, dq):
    """h_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) dq_j dq_k + dP/dq_i  (Lagrange, eq. 1)."""
    dM = _central_difference(robot.mass_matrix, q)  # dM[k, i, j] = dM_ij / dq_k
    coriolis = np.einsum("kij,j,k->i", dM, dq, dq) - 0.5 * np.einsum("ijk,j,k->i", dM, dq, dq)
    gravity = _central_difference(lambda x: robot.energy(x, np.zeros(5))[1], q)
    h = robot.bias(q, dq)
    np.testing.assert_allclose(robot.bias(q, np.zeros(5)), gravity, rtol=1e-7, atol=1e-6)
    np.testing.assert_allclose(h - gravity, coriolis, rtol=1e-6, atol=1e-5)


def test_potential_energy_is_m_g_zg(robot, q_mid):
    _, potential = robot.energy(q_mid, np.zeros(5))
    assert potential == pytest.approx(robot.mass * 9.81 * _com(robot.params, q_mid)[1], rel=1e-13)
    np.testing.assert_allclose(robot.com(q_mid), _com(robot.params, q_mid), rtol=0, atol=1e-14)


def test_energy_conserved_without_torques(robot, q_mid, dq_end):
    """Gamma = 0: K + P constant along a tightly integrated single-support motion of 0.3 s."""

    def rhs(_t, y):
        return np.concatenate([y[5:], robot.forward_dynamics(y[:5], y[5:], np.zeros(5))])

    y0 = np.concatenate([q_mid, 1.5 * dq_end])
    sol = solve_ivp(rhs, (0.0, 0.3), y0, method="DOP853", rtol=1e-11, atol=1e-12)
    assert sol.success
    energy = np.array([sum(robot.energy(y[:5], y[5:])) for y in sol.y.T])
    kinetic = np.array([robot.energy(y[:5], y[5:])[0] for y in sol.y.T])
    assert np.ptp(kinetic) > 10.0  # a real exchange between kinetic and potential energy took place
    assert np.max(np.abs(energy - energy[0])) / abs(energy[0]) < 1e-8


# ---- angular momentum, eqs. (4)-(5) -----------------------------------------------------------------


@SETTINGS
@given(q=configurations, dq=velocities)
def test_sigma_a_is_angular_momentum_about_the_ankle(robot, q, dq):
    """sigma_A = N(q_c) dq (eq. 4) = sum m r_c x v_c + I_c w about the stance ankle."""
    expected = _angular_momentum(robot.params, q, dq)
    assert robot.angular_momentum(q, dq) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_angular_momentum_balance_along_a_trajectory(robot, q_mid, dq_end):
    """Eq. (5): d sigma_A/dt - m g x_g = Gamma_5 under random constant torques."""
    rng = np.random.default_rng(5)
    torque = rng.normal(0.0, 30.0, 5)

    def flow(y):
        return np.concatenate([y[5:], robot.forward_dynamics(y[:5], y[5:], torque)])

    sol = solve_ivp(lambda _t, y: flow(y), (0.0, 0.2), np.concatenate([q_mid, dq_end]), rtol=1e-9)
    assert sol.success
    p = robot.params
    m, g = robot.mass, robot.gravity
    delta = 1e-5
    for y in sol.y.T[:: max(1, sol.y.shape[1] // 8)]:
        f = flow(y)
        # time derivative along the motion = directional derivative along the vector field
        sigma = [_angular_momentum(p, *np.split(y + s * delta * f, 2)) for s in (1.0, -1.0)]
        dsigma = (sigma[0] - sigma[1]) / (2.0 * delta)
        x_g = _com(p, y[:5])[0]
        assert dsigma - m * g * x_g == pytest.approx(torque[4], abs=1e-5 * (1.0 + abs(m * g * x_g)))


# ---- ground reaction and CoP, eqs. (7)-(11) ---------------------------------------------------------


@SETTINGS
@given(q=configurations, dq=velocities, ddq=accelerations)
def test_cop_of_eq11_is_the_foot_moment_balance(robot, q, dq, ddq):
    """l of (11) = l of (9) with R = m (d2 G/dt2 + g e_z) (eq. 7) and Gamma_a = (M ddq + h)_5."""
    p = robot.params
    m, g = robot.mass, robot.gravity
    h_p = robot.foot[0]
    R = m * _com_acceleration(p, q, dq, ddq) + np.array([0.0, m * g])
    np.testing.assert_allclose(robot.ground_reaction(q, dq, ddq), R, rtol=1e-6, atol=1e-4)
    if R[1] < 0.2 * m * g:  # nearly unloaded foot: l is ill-conditioned, nothing physical to compare
        return
    ankle_torque = robot.inverse_dynamics(q, dq, ddq)[4]
    l_balance = -(ankle_torque + h_p * R[0]) / R[1]  # eq. (9): -Gamma_a - l R_z - h_p R_x = 0
    assert robot.cop(q, dq, ddq) == pytest.approx(l_balance, rel=1e-6, abs=1e-6)
    assert core.cop_from_foot_balance(p, ankle_torque, R) == pytest.approx(l_balance, rel=1e-6, abs=1e-6)
    N0, Nl, h0, hl = robot.cop_coefficients(q, dq)
    l11 = robot.cop(q, dq, ddq)
    assert (N0 + l11 * Nl) @ ddq + h0 + l11 * hl == pytest.approx(0.0, abs=1e-8 * (1.0 + abs(h0)))


@SETTINGS
@given(q=configurations)
def test_static_cop_is_under_the_centre_of_mass(robot, q):
    zero = np.zeros(5)
    assert robot.cop(q, zero, zero) == pytest.approx(_com(robot.params, q)[0], rel=1e-12, abs=1e-12)


# ---- impact, eqs. (12)-(13) -------------------------------------------------------------------------


def _check_impact(robot, q, dq_minus):
    p = robot.params
    res = robot.impact(q, dq_minus)
    dq_plus = robot.relabel(res.dq_plus)  # E is an involution: back to the old labels
    v_base = res.old_stance_velocity
    _, joints, _ = _geometry(p, q)
    contact = joints[5]

    np.testing.assert_allclose(res.q_plus, robot.relabel(q), rtol=0, atol=1e-15)  # q is continuous
    np.testing.assert_allclose(robot.impact_matrix(q) @ dq_minus, dq_plus, rtol=1e-10, atol=1e-10)

    # the new stance ankle stops: base velocity + J2 dq+ = 0 (core Jacobian and first principles)
    j2 = core.swing_ankle(p, q, dq_minus)[2]
    np.testing.assert_allclose(v_base + j2 @ dq_plus, 0.0, atol=1e-10)
    np.testing.assert_allclose(v_base + _rates(p, q, dq_plus)[1][5], 0.0, atol=1e-10)

    # the only impulse acts at the contact point: angular momentum about it is conserved ...
    before = _angular_momentum(p, q, dq_minus, point=contact)
    after = _angular_momentum(p, q, dq_plus, point=contact, base_velocity=v_base)
    assert after == pytest.approx(before, rel=1e-10, abs=1e-10)

    # ... and the linear momentum jumps by the impulse (eq. 13)
    jump = robot.mass * (_com_velocity(p, q, dq_plus, v_base) - _com_velocity(p, q, dq_minus))
    np.testing.assert_allclose(res.impulse, jump, rtol=1e-10, atol=1e-10)

    # complete statement: the generalized momentum is conserved along every virtual motion of the
    # floating robot that keeps the contact point still (5 directions); eq. (12) has no other content
    j2_independent = np.column_stack([_rates(p, q, e)[1][5] for e in np.eye(5)])
    for delta in null_space(np.hstack([j2_independent, np.eye(2)])).T:
        assert _momentum_along(p, q, dq_plus, v_base, delta) == pytest.approx(
            _momentum_along(p, q, dq_minus, np.zeros(2), delta), rel=1e-9, abs=1e-9
        )

    # an inelastic impact dissipates; the relabelled state carries the same kinetic energy
    k_minus = _kinetic_energy(p, q, dq_minus)
    k_plus = _kinetic_energy(p, q, dq_plus, v_base)
    assert k_plus <= k_minus
    assert robot.energy(res.q_plus, res.dq_plus)[0] == pytest.approx(k_plus, rel=1e-10)
    return res


def test_impact_at_the_papers_double_support(robot, q_end, dq_end):
    _check_impact(robot, q_end, 3.9 * dq_end)


@SETTINGS
@given(
    dq_err=velocities,
    q_err=_vectors(-0.05 * np.ones(5), 0.05 * np.ones(5)),
)
def test_impact_at_nearby_states(robot, q_end, dq_end, q_err, dq_err):
    _check_impact(robot, q_end + q_err, 3.9 * dq_end + 0.5 * dq_err)


def test_impact_takes_off_at_the_papers_velocity(robot, q_end, dq_end):
    """With dq^d(1)/ds the ground pushes up on the new stance foot and the old one lifts off."""
    res = robot.impact(q_end, dq_end)
    assert res.impulse[1] > 0.0
    assert res.old_stance_velocity[1] > 0.0


@SETTINGS
@given(q=configurations)
def test_relabelling_is_an_involution(robot, q):
    np.testing.assert_allclose(robot.relabel(robot.relabel(q)), q, rtol=0, atol=1e-13)


@SETTINGS
@given(q=configurations)
def test_relabelling_swaps_the_legs(robot, q):
    """E q is the same robot seen from the other ankle: joints reordered, origin moved to it."""
    joints = robot.joint_positions(q)
    swapped = robot.joint_positions(robot.relabel(q))
    order = [5, 4, 2, 3, 1, 0]  # new: stance ankle, stance knee, hip, head, swing knee, swing ankle
    np.testing.assert_allclose(swapped, joints[order] - joints[5], rtol=0, atol=1e-12)
    np.testing.assert_allclose(joints, _geometry(robot.params, q)[1], rtol=0, atol=1e-12)


def test_relabelled_double_support_has_its_swing_foot_on_the_ground(robot, q_end):
    assert abs(robot.swing_foot_height(robot.relabel(q_end))) < 1e-4


# ---- the paper's configuration --------------------------------------------------------------------------


def test_q_end_closes_the_double_support(robot, q_end):
    """Both soles on the ground at q^d(1); step length about 0.46 m."""
    ankle2 = _geometry(robot.params, q_end)[1][5]
    assert abs(ankle2[1]) < 1e-4
    assert abs(robot.swing_foot_height(q_end)) < 1e-4
    assert ankle2[0] == pytest.approx(0.46, abs=0.005)
    np.testing.assert_allclose(core.swing_ankle(robot.params, q_end, np.zeros(5))[0], ankle2, atol=1e-14)


def test_q_mid_has_the_swing_foot_in_the_air(robot, q_mid):
    assert robot.swing_foot_height(q_mid) > 0.01


# ---- linear algebra ------------------------------------------------------------------------------------


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), q=configurations)
def test_cholesky_solve_matches_numpy(robot, seed, q):
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(5, 5))
    rhs = rng.normal(size=5)
    for A in (B @ B.T + 0.1 * np.eye(5), robot.mass_matrix(q)):
        np.testing.assert_allclose(cholesky_solve(A, rhs), np.linalg.solve(A, rhs), rtol=1e-8, atol=1e-10)
