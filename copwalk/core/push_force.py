"""A push of finite duration: a constant force F on the hip or the torso's centre of mass, acting
through the plant's dynamics (``push.duration`` > 0; duration 0 is the impulse of
:func:`copwalk.core.resets.apply_push`).

While the push lasts, the plant is

    M_p(q) ddq + h_p(q, dq) = Gamma + J_p(q)^T F,

J_p the (2, 5) Jacobian of the push point (the same point as the impulse's,
:func:`copwalk.core.resets.push_jacobian`), and the stance foot's reaction is what the ground must
supply beside F: m a_G = R + F - m g e_z, so R = m (J_g ddq + dq^T d2f dq) + m g e_z - F. The
controller does not know F: Gamma of (23) is computed from its model at the measured state, so the
push reaches it only through the tracking errors it causes (its feedback).

The force F = impulse / duration, so that the bisection runs on the same impulse (N s) at every
duration and the curves compare; as duration -> 0 the run tends to the impulse's (tests: first order
in the duration).

Through an impact the force keeps acting on the same body: the hip is the joint of both thighs and
the torso is not relabelled, so the same physical point is pushed whichever leg is in stance, and
J_p evaluated in the new stance's coordinates is its Jacobian. A finite force adds nothing to the
impact's impulses.

The force travels to the closed loop's right-hand side in the control vector
(``copwalk.core.closed_loop.K_PUSH_*``, zero when no push acts); the hybrid loop switches it on at
the push's phase and off at its end (a time event: the integrator's step is cut to end on it,
:mod:`copwalk.core.hybrid`).
"""

from __future__ import annotations

import numpy as np

from copwalk.core.biped import P_COM, P_LEN, TB_CB, TB_SB, TB_SIZE, model_terms
from copwalk.core.jit import inline_kernel, kernel
from copwalk.core.toe_model import N_Y, TT_ANK, TT_B5, TT_SIZE, toe_terms

PUSH_TORSO = 1  # as copwalk.core.resets.PUSH_TORSO (the hip: any other value)


@inline_kernel
def add_generalised_force(p, w, o, point, fx, fz, out, oo):
    """out[oo:oo + 5] += J_p(q)^T (fx, fz), with the sines and cosines of the absolute link angles
    taken from the model block w[o:] (copwalk.core.biped.model_terms of the same q).

    The push point is the stance ankle plus the stance shank and thigh (the hip), plus the torso's
    centre-of-mass offset for PUSH_TORSO; in link angles b its Jacobian is L_j (cos b_j, -sin b_j),
    and J_p = J_b T, so J_p^T F = T^T (J_b^T F): only links 0-2 enter."""
    g0, g1, g2 = _link_forces(p, w, o, point, fx, fz)
    # T^T: b0 = q5, b1 = q5 - q1, b2 = b1 - q2 + pi, b3 = b2 + q4, b4 = b3 + q3
    out[oo] += -(g1 + g2)
    out[oo + 1] += -g2
    out[oo + 4] += g0 + g1 + g2


@inline_kernel
def _link_forces(p, w, o, point, fx, fz):
    """(J_b^T F)_j of links 0-2 (the others carry no push point), from the model block w[o:]."""
    s0 = w[o + TB_SB]
    s1 = w[o + TB_SB + 1]
    c0 = w[o + TB_CB]
    c1 = w[o + TB_CB + 1]
    g0 = p[P_LEN] * (c0 * fx - s0 * fz)
    g1 = p[P_LEN + 1] * (c1 * fx - s1 * fz)
    g2 = 0.0
    if point == PUSH_TORSO:
        g2 = p[P_COM + 2] * (w[o + TB_CB + 2] * fx - w[o + TB_SB + 2] * fz)
    return g0, g1, g2


@inline_kernel
def add_pivot_force(p, w, o, point, fx, fz, out, oo):
    """out[oo:oo + 6] += J_p(Q)^T (fx, fz) for the robot pivoting on its toe, Q = (q_f, q_1..q_4,
    q_5 - q_f) (copwalk.core.toe_model), with the toe-model block w[o:] (toe_terms of the same Q).

    The push point is the ankle, on its circle r_A(q_f) about the toe, plus the flat-foot offset at
    q~ = (q_1..q_4, q_5): the five joint rows are the flat J_p^T F at q~ (the block's TT_B5), and
    the foot's row, at fixed Q, moves the ankle by r_A' and turns the shank with the foot, so it is
    r_A' . F plus the shank's row."""
    g0, g1, g2 = _link_forces(p, w, o + TT_B5, point, fx, fz)
    shank = g0 + g1 + g2
    out[oo + 1] += -(g1 + g2)
    out[oo + 2] += -g2
    out[oo + 5] += shank
    out[oo] += shank + w[o + TT_ANK + 2] * fx + w[o + TT_ANK + 3] * fz


@kernel
def generalised_force(p, q, point, fx, fz):
    """J_p(q)^T F (5,), allocating: for Python callers and tests."""
    x = np.zeros(10)
    for i in range(5):
        x[i] = q[i]
    w = np.empty(TB_SIZE)
    model_terms(p, x, 0, w, 0)
    out = np.zeros(5)
    add_generalised_force(p, w, 0, point, fx, fz, out, 0)
    return out


@kernel
def pivot_generalised_force(p, Q, point, fx, fz):
    """J_p(Q)^T F (6,) of the pivoting robot at Q (6,), allocating: for Python callers and tests."""
    y = np.zeros(N_Y)
    for i in range(6):
        y[i] = Q[i]
    w = np.zeros(TT_SIZE)
    toe_terms(p, y, 0, w, 0)
    out = np.zeros(6)
    add_pivot_force(p, w, 0, point, fx, fz, out, 0)
    return out
