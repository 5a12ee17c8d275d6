"""copwalk's M(q), h(q, dq) and impact map against Pinocchio (CRBA, RNEA, nonlinear effects, impulse
dynamics), to 1e-12, on the paper's robot and on an imported URDF.

Pinocchio reads each URDF with its own parser (urdfdom: fixed joints merged, rpy, axes); the test
then re-roots the walker at the stance ankle as copwalk's model is rooted (docs/model.md): a chain of
five revolute joints about the world y axis — stance ankle, stance knee, stance hip, swing hip, swing
knee — each body's spatial inertia moved from the URDF's tree by Pinocchio's own SE3 algebra, the
motors as ``model.armature`` on the four hip and knee joints. Its joint angles theta are affine in
copwalk's q: absolute rotations phi = L theta (L lower-triangular ones), copwalk's link directions
b = phi + beta (beta read from Pinocchio's zero-configuration placements) and b = T q + c, so
theta = P q + p0 with P = L^-1 T; then M = P^T M_pin P and h = P^T h_pin. The impact adds the stance
ankle's x and z as two prismatic joints (copwalk's 7-DOF model) and takes the swing ankle's point
Jacobian from a Pinocchio frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from copwalk import load_config  # noqa: E402
from copwalk.core import biped as core  # noqa: E402
from copwalk.core.impact import impact_map, impact_solve  # noqa: E402
from copwalk.problem.model import pack_robot  # noqa: E402
from copwalk.robot import import_urdf  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"
TOL = 1e-12  # relative to the largest entry of the compared quantity (and at least 1)
L_ONES = np.tril(np.ones((5, 5)))
P_MAP = np.linalg.solve(L_ONES, core.T_MATRIX)  # theta = P q + p0
Q_END = np.radians([5.73, 185.08, 40.43, 133.33, 25.81])
DQ_END = np.radians([3.57, 32.60, -61.60, 0.09, 29.50]) * 3.7


class PinWalker:
    """The walker of a URDF as Pinocchio models rooted at the stance (first) leg's ankle."""

    def __init__(self, urdf: Path, armature: float, gravity: float):
        names = import_urdf(urdf, tolerance=1e-9).names  # only the joints' names (roles) are taken from copwalk
        tree = pin.buildModelFromUrdf(str(urdf))
        data = tree.createData()
        pin.forwardKinematics(tree, data, pin.neutral(tree))  # the zero configuration
        hip_s, knee_s, ankle_s = (tree.getJointId(names[k][0]) for k in ("hip", "knee", "ankle"))
        hip_w, knee_w, ankle_w = (tree.getJointId(names[k][1]) for k in ("hip", "knee", "ankle"))
        torso = tree.parents[hip_s]
        assert tree.parents[hip_w] == torso
        pin.computeJointJacobians(tree, data, pin.neutral(tree))
        for j in (hip_s, knee_s, ankle_s, hip_w, knee_w, ankle_w):  # every axis along the world's y
            axis = pin.getJointJacobian(tree, data, j, pin.WORLD)[3:, tree.joints[j].idx_v]
            assert np.allclose(np.abs(axis), [0, 1, 0], atol=1e-14)
        pos = {j: data.oMi[j].translation.copy() for j in (hip_s, knee_s, ankle_s, hip_w, knee_w, ankle_w)}
        world = {j: data.oMi[j].act(tree.inertias[j]) for j in (knee_s, hip_s, torso, hip_w, knee_w)}
        self.joints = [(ankle_s, knee_s), (knee_s, hip_s), (hip_s, torso), (hip_w, hip_w), (knee_w, knee_w)]
        self.pos, self.world = pos, world
        self.ankle_w = pos[ankle_w]
        # copwalk's link lines at the zero configuration: beta_j from the upward vertical towards +x
        torso_com = world[torso].lever
        lines = [pos[knee_s] - pos[ankle_s], pos[hip_s] - pos[knee_s], torso_com - pos[hip_s],
                 pos[knee_w] - pos[hip_w], pos[ankle_w] - pos[knee_w]]
        self.beta = np.array([np.arctan2(v[0], v[2]) for v in lines])
        self.p0 = np.linalg.solve(L_ONES, core.T_OFFSET - self.beta)
        self.armature, self.gravity = armature, gravity
        self.chain = self._chain(floating=False)
        self.free = self._chain(floating=True)

    def _chain(self, floating: bool):
        model = pin.Model()
        model.gravity = pin.Motion(np.array([0.0, 0.0, -self.gravity, 0.0, 0.0, 0.0]))
        parent, at = 0, np.zeros(3)
        if floating:  # the stance ankle's x and z: copwalk's 7-DOF impact model
            parent = model.addJoint(parent, pin.JointModelPX(), pin.SE3.Identity(), "ankle_x")
            parent = model.addJoint(parent, pin.JointModelPZ(), pin.SE3.Identity(), "ankle_z")
        for k, (joint, body) in enumerate(self.joints):
            where = self.pos[joint]
            parent = model.addJoint(parent, pin.JointModelRY(), pin.SE3(np.eye(3), where - at), f"j{k}")
            model.appendBodyToJoint(parent, pin.SE3(np.eye(3), -where).act(self.world[body]), pin.SE3.Identity())
            at = where
        model.addFrame(pin.Frame("swing_ankle", parent, 0, pin.SE3(np.eye(3), self.ankle_w - at), pin.FrameType.OP_FRAME))
        arm = np.zeros(model.nv)
        arm[model.nv - 4:] = self.armature  # stance knee, stance hip, swing hip, swing knee
        model.armature = arm
        return model

    def theta(self, q):
        return P_MAP @ q + self.p0

    def terms(self, q, dq):
        """(M, h from nonLinearEffects, h from RNEA, M from CRBA symmetrised) in copwalk's coordinates."""
        model = self.chain
        data = model.createData()
        th, dth = self.theta(q), P_MAP @ dq
        m_pin = pin.crba(model, data, th)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        nle = pin.nonLinearEffects(model, data, th, dth)
        rnea = pin.rnea(model, data, th, dth, np.zeros(5))
        return P_MAP.T @ m_pin @ P_MAP, P_MAP.T @ nle, P_MAP.T @ rnea

    def impact(self, q, dq_minus, method: str = "kkt"):
        """(dq+ in the old labels, impulse on the swing foot (x, z), old stance ankle velocity (x, z))."""
        model = self.free
        data = model.createData()
        x = np.concatenate([[0.0, 0.0], self.theta(q)])
        v = np.concatenate([[0.0, 0.0], P_MAP @ dq_minus])
        frame = model.getFrameId("swing_ankle")
        pin.computeJointJacobians(model, data, x)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[[0, 2], :]
        if method == "kkt":
            mass = pin.crba(model, data, x)
            mass = np.triu(mass) + np.triu(mass, 1).T
            kkt = np.block([[mass, -jac.T], [jac, np.zeros((2, 2))]])
            sol = np.linalg.solve(kkt, np.concatenate([mass @ v, np.zeros(2)]))
            v_plus, impulse = sol[:7], sol[7:]
        else:
            v_plus = pin.impulseDynamics(model, data, x, v, jac, 0.0, 0.0).copy()
            impulse = data.impulse_c.copy()
        return np.linalg.solve(P_MAP, v_plus[2:]), impulse, v_plus[:2]


def _err(a, b) -> float:
    """Largest difference relative to the largest entry of b (at least 1)."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def _states(n: int = 6, seed: int = 13):
    rng = np.random.default_rng(seed)
    out = [(Q_END, DQ_END)]
    for _ in range(n):
        out.append((Q_END + rng.uniform(-0.6, 0.6, 5), rng.uniform(-4.0, 4.0, 5)))
    return out


# (URDF, motor inertia at the joint and gravity as the robot's makers state them, copwalk's robot: None
# for the URDF imported by copwalk). Pinocchio's URDF parser reads no motors, so the armature is given.
ROBOTS = {
    "paper": (DATA / "paper-biped.urdf", 0.83, 9.81, lambda: load_config().robot),  # Sect. 2.1, configs/paper.yaml
    "walker2": (DATA / "walker2.urdf", 1.2e-4 * 50**2, 9.81, None),  # its transmissions: rotor 1.2e-4, gear 50
}


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def case(request, tmp_path_factory):
    urdf, armature, gravity, config_robot = ROBOTS[request.param]
    if config_robot is None:
        out = tmp_path_factory.mktemp("urdf") / "robot.yaml"
        out.write_text(import_urdf(urdf).to_yaml())
        robot = load_config(out).robot
    else:
        robot = config_robot()
    return request.param, PinWalker(urdf, armature, gravity), pack_robot(robot)


def agreement(walker: PinWalker, p) -> dict[str, float]:
    """Largest relative difference per quantity over the test states (the figures of the report)."""
    worst: dict[str, float] = {}

    def keep(key, value):
        worst[key] = max(worst.get(key, 0.0), value)

    for q, dq in _states():
        m_pin, nle, rnea = walker.terms(q, dq)
        keep("M (CRBA)", _err(core.mass_matrix(p, q), m_pin))
        keep("h (nonLinearEffects)", _err(core.bias_forces(p, q, dq), nle))
        keep("h (RNEA)", _err(core.bias_forces(p, q, dq), rnea))
        keep("gravity (RNEA at rest)", _err(core.gravity_forces(p, q), walker.terms(q, np.zeros(5))[1]))
        dq_plus, impulse, v_old = impact_solve(p, q, dq)
        for method in ("kkt", "impulseDynamics"):
            ref = walker.impact(q, dq, method)
            keep(f"impact dq+ ({method})", _err(dq_plus, ref[0]))
            keep(f"impact impulse ({method})", _err(impulse, ref[1]))
            keep(f"impact v_A+ ({method})", _err(v_old, ref[2]))
        q_new, dq_new, _, _ = impact_map(p, q, dq)
        keep("impact map E dq+", _err(dq_new, core.E_MATRIX @ walker.impact(q, dq)[0]))
        keep("impact map E q", _err(q_new, core.E_MATRIX @ q))
    return worst


def test_mass_matrix_bias_and_impact_match_pinocchio(case):
    name, walker, p = case
    worst = agreement(walker, p)
    bad = {k: v for k, v in worst.items() if not v <= TOL}
    assert not bad, f"{name}: differences above {TOL:g}: {bad}"


def test_the_comparison_is_not_vacuous(case):
    """The terms compared are of order 1 (kg m^2, N m, m/s) and vary with q: a 1e-12 agreement is a
    strong statement; and a zero velocity gives a zero impact in both."""
    _, walker, p = case
    m1, h1, _ = walker.terms(Q_END, DQ_END)
    m2, h2, _ = walker.terms(Q_END + 0.3, DQ_END)
    assert np.max(np.abs(m1)) > 0.5 and np.max(np.abs(h1)) > 10
    assert _err(m1, m2) > 1e-3 and _err(h1, h2) > 1e-3
    assert np.allclose(walker.impact(Q_END, np.zeros(5))[0], 0.0, atol=1e-15)


def test_the_chain_is_rooted_at_the_stance_ankle(case):
    """q5 alone turns the robot rigidly about the stance ankle: M does not depend on it (paper, Sect. 2.2)."""
    _, walker, _ = case
    m1, _, _ = walker.terms(Q_END, DQ_END)
    m2, _, _ = walker.terms(Q_END + np.array([0, 0, 0, 0, 0.7]), DQ_END)
    assert _err(m1, m2) < 1e-13
