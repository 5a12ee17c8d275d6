"""The impact at s = 1 with the stance foot on its toe: the swing foot lands flat, the old stance foot
(turned by q_f, its ankle moving) leaves the ground.

As in the flat case (copwalk.core.impact, eqs. 12-13) the impulse I_R2 acts at the swing ankle and
nothing impulsive passes the massless feet but that force; the old toe gets no impulse (it must
leave the ground). In the impact's 7-DOF floating coordinates (q~, x_A, z_A), q~ = (q_1..q_4,
q_5 + q_f) (the stance shank's absolute angle), the only change from the flat case is that the
stance ankle moves before the impact, v_A- = r_A'(q_f) dq_f (copwalk.core.toe_model), so

    [M - m Jg^T Jg + m (J2 - Jg)^T (J2 - Jg)] dq+ = (M - m J2^T Jg) dq- + m (Jg - J2)^T v_A-,

the same symmetric positive-definite matrix; v_A+ = -J2 dq+, I_R2 = m Jg (dq+ - dq-) + m (v_A+ - v_A-).

The old toe's velocity after the impact needs the massless foot's rate after it, which no
equation fixes (no impulsive moment reaches a massless foot). Convention (``FOOT_RATE_*``):
``FOOT_RATE_KEPT`` the foot's absolute rate is continuous, dq_f+ = dq_f- (default);
``FOOT_ANKLE_KEPT`` the ankle's rate is, dq_f+ = (dq~_5)+ - dq_5-.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.biped import joint_positions
from copwalk.core.impact import moving_ankle_impact, relabel
from copwalk.core.jit import kernel
from copwalk.core.toe_model import ankle_from_toe_into

FOOT_RATE_KEPT = 0
FOOT_ANKLE_KEPT = 1


@kernel
def toe_impact(p, Q, dQ, convention):
    """The impact at the 6-DoF state (Q, dQ) = ((q_f, q), (dq_f, dq)) of the pivoting robot.

    Returns (q+, dq+ relabelled (5,), the new stance foot flat; I_R2 (2,); the old stance ankle's
    velocity after the impact (2,); the old toe's velocity after it (2,) by ``convention``; the
    swing ankle's position before the impact from the old stance ankle (2,))."""
    qf = Q[0]
    dqf = dQ[0]
    q = np.empty(5, dtype=p.dtype)  # p's dtype: complex128 in a complex-step run
    dq = np.empty(5, dtype=p.dtype)
    for i in range(5):
        q[i] = Q[1 + i]
        dq[i] = dQ[1 + i]
    q[4] += qf
    dq[4] += dqf
    ank = np.empty(6, dtype=p.dtype)
    ankle_from_toe_into(p, qf, ank, np.int64(0))
    v_ankle = np.empty(2, dtype=p.dtype)
    v_ankle[0] = ank[2] * dqf
    v_ankle[1] = ank[3] * dqf
    dq_plus, impulse, v_old = moving_ankle_impact(p, q, dq, v_ankle)
    if convention == FOOT_ANKLE_KEPT:
        w_foot = dq_plus[4] - dQ[5]
    else:
        w_foot = dqf
    # the toe sits at -r_A from the ankle on the foot; a point d of a body turning forward at rate w
    # moves at w (d_z, -d_x)
    v_toe = np.empty(2, dtype=p.dtype)
    v_toe[0] = v_old[0] + w_foot * (-ank[1])
    v_toe[1] = v_old[1] - w_foot * (-ank[0])
    swing = joint_positions(p, q)[5].copy()
    return relabel(q), relabel(dq_plus), impulse, v_old, v_toe, swing
