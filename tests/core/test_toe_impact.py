"""The impact at s = 1 with the stance foot on its toe (copwalk.core.toe_impact): against Pinocchio's
floating robot whose stance ankle moves before the impact, the flat case recovered at q_f = 0, the
old toe's velocity after it."""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from copwalk import load_config  # noqa: E402
from copwalk.core import toe_impact as ti  # noqa: E402
from copwalk.core.biped import P_HP, P_LMAX  # noqa: E402
from copwalk.core.impact import impact_solve, relabel  # noqa: E402
from copwalk.core.toe_model import ankle_from_toe_into  # noqa: E402
from copwalk.problem.model import pack_robot  # noqa: E402
from tests.robot.test_pinocchio import DATA, P_MAP, Q_END, PinWalker, _err  # noqa: E402


@pytest.fixture(scope="module")
def p():
    return pack_robot(load_config().robot)


@pytest.fixture(scope="module")
def walker():
    return PinWalker(DATA / "paper-biped.urdf", 0.83, 9.81)


def _pin_impact(walker, q, dq, v_ankle):
    """KKT impact of Pinocchio's 7-DOF floating chain (stance ankle x, z first) with the stance ankle
    moving at v_ankle before it: (dq+, impulse at the swing ankle, v_A+)."""
    model = walker.free
    data = model.createData()
    x = np.concatenate([[0.0, 0.0], walker.theta(q)])
    v = np.concatenate([v_ankle, P_MAP @ dq])
    frame = model.getFrameId("swing_ankle")
    pin.computeJointJacobians(model, data, x)
    pin.updateFramePlacements(model, data)
    jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[[0, 2], :]
    mass = pin.crba(model, data, x)
    mass = np.triu(mass) + np.triu(mass, 1).T
    kkt = np.block([[mass, -jac.T], [jac, np.zeros((2, 2))]])
    sol = np.linalg.solve(kkt, np.concatenate([mass @ v, np.zeros(2)]))
    return np.linalg.solve(P_MAP, sol[2:7]), sol[7:], sol[:2]


def _states(n=5, seed=7):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        Q = np.concatenate([[rng.uniform(0.02, 0.3)], Q_END + rng.uniform(-0.2, 0.2, 5)])
        dQ = np.concatenate([[rng.uniform(0.2, 2.0)], rng.uniform(-3.0, 3.0, 5)])
        yield Q, dQ


def test_moving_ankle_impact_matches_pinocchio(p, walker):
    worst = 0.0
    for Q, dQ in _states():
        q = Q[1:].copy()
        q[4] += Q[0]
        dq = dQ[1:].copy()
        dq[4] += dQ[0]
        ank = np.empty(6)
        ankle_from_toe_into(p, Q[0], ank, 0)
        v_ankle = ank[2:4] * dQ[0]
        dq_plus, impulse, v_old = ti.moving_ankle_impact(p, q, dq, v_ankle)
        ref = _pin_impact(walker, q, dq, v_ankle)
        worst = max(worst, _err(dq_plus, ref[0]), _err(impulse, ref[1]), _err(v_old, ref[2]))
        # and it is not the flat impact: the ankle's motion matters
        assert _err(dq_plus, impact_solve(p, q, dq)[0]) > 1e-3
    assert worst <= 1e-12, worst


def test_flat_foot_is_the_flat_impact(p):
    rng = np.random.default_rng(1)
    for _ in range(4):
        q = Q_END + rng.uniform(-0.2, 0.2, 5)
        dq = rng.uniform(-3.0, 3.0, 5)
        Q = np.concatenate([[0.0], q])
        dQ = np.concatenate([[0.0], dq])
        q_new, dq_new, impulse, v_old, v_toe, _ = ti.toe_impact(p, Q, dQ, ti.FOOT_RATE_KEPT)
        ref = impact_solve(p, q, dq)
        assert _err(dq_new, relabel(ref[0])) < 1e-13
        assert _err(impulse, ref[1]) < 1e-13 and _err(v_old, ref[2]) < 1e-13
        assert np.array_equal(q_new, relabel(q))
        assert np.allclose(v_toe, v_old, rtol=0, atol=1e-15)  # a flat foot at rest moves with its ankle


def test_old_toe_velocity(p):
    """The old toe's velocity after the impact is its ankle's plus the foot's turn about the ankle,
    the foot's rate by the convention: checked by differentiating the toe's position."""
    for Q, dQ in _states(3, seed=3):
        for convention in (ti.FOOT_RATE_KEPT, ti.FOOT_ANKLE_KEPT):
            _, dq_new, _, v_old, v_toe, _ = ti.toe_impact(p, Q, dQ, convention)
            q = Q[1:].copy()
            q[4] += Q[0]
            dq = dQ[1:].copy()
            dq[4] += dQ[0]
            ank = np.empty(6)
            ankle_from_toe_into(p, Q[0], ank, 0)
            dq_plus = ti.moving_ankle_impact(p, q, dq, ank[2:4] * dQ[0])[0]
            w = dQ[0] if convention == ti.FOOT_RATE_KEPT else dq_plus[4] - dQ[5]

            def toe_at(t):
                a = ank[:2] + v_old * t
                th = Q[0] + w * t
                d = np.array([p[P_LMAX], -p[P_HP]])  # toe from ankle with the foot flat
                return a + np.array([d[0] * np.cos(th) + d[1] * np.sin(th), -d[0] * np.sin(th) + d[1] * np.cos(th)])

            h = 1e-6
            fd = (toe_at(h) - toe_at(-h)) / (2 * h)
            assert np.allclose(v_toe, fd, rtol=0, atol=1e-8)
            assert np.allclose(toe_at(0.0), 0.0, atol=1e-15)  # the toe is the origin


def test_before_the_impact_the_toe_is_at_rest(p):
    """With dq_f kept, a zero impulse would leave the toe at rest: the pre-impact toe velocity of
    the pivoting robot is zero (ankle velocity r_A' dq_f plus the foot's turn)."""
    for Q, dQ in _states(3, seed=5):
        ank = np.empty(6)
        ankle_from_toe_into(p, Q[0], ank, 0)
        v_a = ank[2:4] * dQ[0]
        v_toe = v_a + dQ[0] * np.array([-ank[1], ank[0]])
        assert np.allclose(v_toe, 0.0, atol=1e-15)
