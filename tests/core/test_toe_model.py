"""The 6-DoF model of the toe-rotation sub-phase (copwalk.core.toe_model) against Pinocchio, and as
physics: M_6 independent of the foot angle, the foot row the moment balance about the toe (and, with
the foot flat, the CoP equation (11) with the CoP at the toe), the toe's reaction the constraint force
of a floating robot held at its toe.

The Pinocchio chain is built here from the robot's parameters as docs/model.md describes the robot,
not from copwalk's T matrix: a revolute joint about the world y axis at the toe (the foot's angle),
the massless foot carrying the ankle l_max behind and h_p above the toe, then the stance ankle,
stance knee, stance hip (torso), swing hip (on the torso) and swing knee, every link drawn along
+z from its joint at the zero configuration, so that Pinocchio's cumulative angles are copwalk's
absolute link directions b. Its joint angles are theta = P Q + p0:
theta = (q_f, q_5, -q_1, pi - q_2, q_4, q_3). The motors are ``model.armature`` on the four hip and
knee joints.
"""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from copwalk import load_config  # noqa: E402
from copwalk.core import biped as core  # noqa: E402
from copwalk.core import toe_model as toe  # noqa: E402
from copwalk.problem.model import pack_robot  # noqa: E402

TOL = 1e-12  # relative to the largest entry of the compared quantity (and at least 1)
# theta = P Q + p0, Q = (q_f, q_1, ..., q_5)
P_MAP = np.zeros((6, 6))
P_MAP[0, 0] = 1.0  # toe: the foot's angle
P_MAP[1, 5] = 1.0  # ankle: q_5 (shank from the foot's normal)
P_MAP[2, 1] = -1.0  # stance knee: b_1 - b_0 = -q_1
P_MAP[3, 2] = -1.0  # stance hip: b_2 - b_1 = pi - q_2
P_MAP[4, 4] = 1.0  # swing hip, on the torso: b_3 - b_2 = q_4
P_MAP[5, 3] = 1.0  # swing knee: b_4 - b_3 = q_3
P0 = np.array([0.0, 0.0, 0.0, np.pi, 0.0, 0.0])
Q_END = np.radians([5.73, 185.08, 40.43, 133.33, 25.81])


def _err(a, b) -> float:
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def build_chain(p, floating: bool):
    """The robot of parameter vector p as a Pinocchio chain rooted at the toe (or, floating, with the
    toe's x and z as two prismatic joints first)."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -p[core.P_G], 0.0, 0.0, 0.0]))
    parent = 0
    if floating:
        parent = model.addJoint(parent, pin.JointModelPX(), pin.SE3.Identity(), "toe_x")
        parent = model.addJoint(parent, pin.JointModelPZ(), pin.SE3.Identity(), "toe_z")
    foot = model.addJoint(parent, pin.JointModelRY(), pin.SE3.Identity(), "toe")
    model.addFrame(pin.Frame("toe_point", foot, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    L = p[core.P_LEN:core.P_LEN + 5]
    mass = p[core.P_LINK_MASS:core.P_LINK_MASS + 5]
    d = p[core.P_COM:core.P_COM + 5]
    inertia = p[core.P_INERTIA:core.P_INERTIA + 5]

    def body(joint, link, com_from_joint):
        ic = inertia[link] - mass[link] * d[link] ** 2  # the table's inertia is about the joint d away
        model.appendBodyToJoint(joint, pin.Inertia(mass[link], np.array([0.0, 0.0, com_from_joint]),
                                                   np.diag([ic, ic, ic])), pin.SE3.Identity())

    def up(z):
        return pin.SE3(np.eye(3), np.array([0.0, 0.0, z]))

    ankle = model.addJoint(foot, pin.JointModelRY(),
                           pin.SE3(np.eye(3), np.array([-p[core.P_LMAX], 0.0, p[core.P_HP]])), "ankle")
    body(ankle, 0, L[0] - d[0])  # stance shank, its CoM d from the knee
    knee = model.addJoint(ankle, pin.JointModelRY(), up(L[0]), "knee")
    body(knee, 1, L[1] - d[1])  # stance thigh, its CoM d from the hip
    hip = model.addJoint(knee, pin.JointModelRY(), up(L[1]), "hip")
    body(hip, 2, d[2])  # torso
    swing_hip = model.addJoint(hip, pin.JointModelRY(), pin.SE3.Identity(), "swing_hip")
    body(swing_hip, 3, d[3])
    swing_knee = model.addJoint(swing_hip, pin.JointModelRY(), up(L[3]), "swing_knee")
    body(swing_knee, 4, d[4])
    arm = np.zeros(model.nv)
    arm[model.nv - 4:] = p[core.P_ROTOR]
    model.armature = arm
    return model


@pytest.fixture(scope="module")
def p():
    return pack_robot(load_config().robot)


@pytest.fixture(scope="module")
def chains(p):
    return build_chain(p, floating=False), build_chain(p, floating=True)


def _states(n: int = 6, seed: int = 29):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        Q = np.concatenate([[rng.uniform(-0.1, 0.5)], Q_END + rng.uniform(-0.6, 0.6, 5)])
        out.append((Q, rng.uniform(-4.0, 4.0, 6), rng.uniform(-30.0, 30.0, 6)))
    return out


def _pin_terms(model, Q, dQ):
    data = model.createData()
    th, dth = P_MAP @ Q + P0, P_MAP @ dQ
    m_pin = pin.crba(model, data, th)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    nle = pin.nonLinearEffects(model, data, th, dth)
    return P_MAP.T @ m_pin @ P_MAP, P_MAP.T @ nle


def test_mass_matrix_and_bias_match_pinocchio(p, chains):
    worst_m = worst_h = 0.0
    for Q, dQ, _ in _states():
        M, h, _, _, _ = toe.toe_dynamics_terms(p, Q, dQ)
        m_ref, h_ref = _pin_terms(chains[0], Q, dQ)
        worst_m = max(worst_m, _err(M, m_ref))
        worst_h = max(worst_h, _err(h, h_ref))
    assert worst_m <= TOL and worst_h <= TOL, (worst_m, worst_h)


def test_the_comparison_is_not_vacuous(p, chains):
    """Order-one terms that vary with the joints, a gravity row that varies with q_f, and a foot
    row that differs from the flat-foot ankle row (the toe lever arm is in it)."""
    Q, dQ, _ = _states()[0]
    m1, h1 = _pin_terms(chains[0], Q, dQ)
    m2, h2 = _pin_terms(chains[0], Q + np.array([0, 0.3, 0.3, 0, 0, 0]), dQ)
    assert np.max(np.abs(m1)) > 0.5 and np.max(np.abs(h1)) > 10
    assert _err(m1, m2) > 1e-3 and _err(h1, h2) > 1e-3
    M5 = core.mass_matrix(p, Q[1:])
    assert abs(m1[0, 0] - M5[4, 4]) > 0.1


def test_mass_matrix_does_not_depend_on_the_foot_angle(p, chains):
    """Turning the foot at fixed joints turns the robot rigidly about the toe (copwalk and Pinocchio)."""
    for Q, dQ, _ in _states(3):
        turned = Q + np.array([0.37, 0, 0, 0, 0, 0])
        M1 = toe.toe_dynamics_terms(p, Q, dQ)[0]
        M2 = toe.toe_dynamics_terms(p, turned, dQ)[0]
        assert _err(M1, M2) < 1e-13
        assert _err(_pin_terms(chains[0], Q, dQ)[0], _pin_terms(chains[0], turned, dQ)[0]) < 1e-13
        # while gravity's terms do depend on it
        assert _err(toe.toe_dynamics_terms(p, Q, dQ)[1], toe.toe_dynamics_terms(p, turned, dQ)[1]) > 1e-3


def test_foot_row_is_the_moment_balance_about_the_toe(p, chains):
    """M_6[f] dQ = sigma_T and M_6[f] ddQ + h_6[f] = d sigma_T/dt - m g x_G, the angular momentum about
    the toe from Pinocchio's centroidal momentum (h_G + r_G x m v_G, and its rate)."""
    model = chains[0]
    m = p[core.P_MASS]
    for Q, dQ, ddQ in _states():
        data = model.createData()
        th, dth, ddth = P_MAP @ Q + P0, P_MAP @ dQ, P_MAP @ ddQ
        pin.computeCentroidalMomentumTimeVariation(model, data, th, dth, ddth)
        pin.centerOfMass(model, data, th, dth, ddth)
        rg, vg, ag = data.com[0], data.vcom[0], data.acom[0]

        def cross_y(r, f):
            return r[2] * f[0] - r[0] * f[2]

        sigma = data.hg.angular[1] + cross_y(rg, m * vg)
        dsigma = data.dhg.angular[1] + cross_y(rg, m * ag)
        M, h, g_toe, _, _ = toe.toe_dynamics_terms(p, Q, dQ)
        assert abs(M[0] @ dQ - sigma) <= TOL * max(1.0, abs(sigma))
        row = M[0] @ ddQ + h[0]
        ref = dsigma - m * p[core.P_G] * rg[0]
        assert abs(row - ref) <= TOL * max(1.0, abs(ref)), (row, ref)
        assert np.allclose(g_toe, [rg[0], rg[2]], rtol=0, atol=1e-14)


def test_toe_reaction_is_the_pivot_constraint_force(p, chains):
    """A floating robot (the toe's x, z free) held at its toe by a point contact: Pinocchio's
    constrained dynamics (KKT with the toe frame's Jacobian and drift) gives the toe's acceleration 0,
    the joints' ddQ of toe_forward_dynamics and the contact force of toe_reaction."""
    model = chains[1]
    frame = model.getFrameId("toe_point")
    for Q, dQ, _ in _states():
        torque = np.random.default_rng(int(1e3 * abs(Q[0]))).uniform(-80.0, 80.0, 5)
        data = model.createData()
        x = np.concatenate([[0.0, 0.0], P_MAP @ Q + P0])
        v = np.concatenate([[0.0, 0.0], P_MAP @ dQ])
        tau_q = np.concatenate([[0.0], torque])  # (0, Gamma) on Q
        tau = np.concatenate([[0.0, 0.0], np.linalg.solve(P_MAP.T, tau_q)])
        pin.forwardKinematics(model, data, x, v, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, x)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[[0, 2], :]
        drift = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).linear[[0, 2]]
        mass = pin.crba(model, data, x)
        mass = np.triu(mass) + np.triu(mass, 1).T
        nle = pin.nonLinearEffects(model, data, x, v)
        kkt = np.block([[mass, -jac.T], [jac, np.zeros((2, 2))]])
        sol = np.linalg.solve(kkt, np.concatenate([tau - nle, -drift]))
        ddq_ref = np.linalg.solve(P_MAP, sol[2:model.nv])
        ddQ = toe.toe_forward_dynamics(p, Q, dQ, torque)
        assert _err(ddQ, ddq_ref) <= TOL, _err(ddQ, ddq_ref)
        assert np.max(np.abs(sol[:2])) < 1e-12  # the toe does not move
        R = toe.toe_reaction(p, Q, dQ, ddQ)
        assert _err(R, sol[model.nv:]) <= TOL, (R, sol[model.nv:])


def test_flat_foot_row_is_the_cop_equation_at_the_toe(p):
    """With q_f = dq_f = ddq_f = 0, M_6[f] ddQ + h_6[f] is (N0 + l Nl) ddq + h0 + l hl of eq. (11) at
    l = l_max, for any ddq (so the pivot's s-dynamics starts where law 1's with l^d = l_max is)."""
    rng = np.random.default_rng(3)
    lmax = p[core.P_LMAX]
    for _ in range(6):
        q = Q_END + rng.uniform(-0.6, 0.6, 5)
        dq = rng.uniform(-4.0, 4.0, 5)
        ddq = rng.uniform(-30.0, 30.0, 5)
        M, h, _, _, _ = toe.toe_dynamics_terms(p, np.concatenate([[0.0], q]), np.concatenate([[0.0], dq]))
        M5, h5, _, jac, quad = core.dynamics_terms(p, q, dq)
        n0, nl, h0, hl = core.cop_coefficients(p, M5, h5, jac, quad)
        row = M[0, 1:] @ ddq + h[0]
        ref = (n0 + lmax * nl) @ ddq + h0 + lmax * hl
        assert abs(row - ref) <= 1e-12 * max(1.0, abs(ref))
        assert _err(M[1:, 1:], M5) == 0.0  # the joint block is the flat-foot M itself


def test_pivot_and_flat_dynamics_agree_with_the_cop_at_the_toe(p):
    """At q_f = dq_f = 0, torques for which the pivot's foot does not accelerate make the flat-foot
    plant put its CoP exactly at the toe, with the same joint accelerations: the vector field is
    continuous across the flat -> pivot switch (what its saltation matrix assumes)."""
    rng = np.random.default_rng(5)
    for _ in range(4):
        Q = np.concatenate([[0.0], Q_END + rng.uniform(-0.3, 0.3, 5)])
        dQ = np.concatenate([[0.0], rng.uniform(-2.0, 2.0, 5)])
        torque = rng.uniform(-60.0, 60.0, 5)
        # ddq_f is affine in the ankle torque: the one that keeps it 0
        a0 = toe.toe_forward_dynamics(p, Q, dQ, torque)[0]
        t1 = torque.copy()
        t1[4] += 1.0
        a1 = toe.toe_forward_dynamics(p, Q, dQ, t1)[0]
        torque[4] -= a0 / (a1 - a0)
        ddQ = toe.toe_forward_dynamics(p, Q, dQ, torque)
        assert abs(ddQ[0]) < 1e-10
        ddq5 = core.forward_dynamics(p, Q[1:], dQ[1:], torque)
        assert _err(ddQ[1:], ddq5) < 1e-10
        l, _ = core.cop_position(p, Q[1:], dQ[1:], ddq5)
        assert abs(l - p[core.P_LMAX]) < 1e-10


def test_heel_height(p):
    assert toe.heel_height(p, 0.0) == 0.0
    assert toe.heel_height(p, 0.2) == pytest.approx((p[core.P_LMIN] + p[core.P_LMAX]) * np.sin(0.2), abs=0, rel=1e-15)
