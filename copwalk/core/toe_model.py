"""The biped standing on the toe of its stance foot: the 6-DoF model of the toe-rotation sub-phase.

Coordinates Q = (q_f, q_1, ..., q_5). q_f is the stance foot's angle about its toe, positive forward
(heel up), the sign of every other angle of docs/model.md (a rotation about the world y axis); q_f = 0
is the foot flat. q_1..q_4 are the joints of the flat-foot model and q_5 is now the stance ankle
angle measured from the foot's normal, so the stance shank's absolute direction is b_0 = q_5 + q_f and
every link direction is b = T q + c + q_f. The origin is the toe T, the pivot; the ankle A sits at
r_A(q_f) = R(q_f) (-l_max, h_p): a massless sixth "link" of length |TA| ahead of the five.

The foot is massless, so the model is the ankle-rooted model (copwalk.core.biped) moved by the
ankle's motion: with q~ = (q_1..q_4, q_5 + q_f) (the flat-foot coordinates, shank angle absolute)
and x = (q~, x_A, z_A) the 7-DoF floating coordinates of the impact model (docs/model.md), Q -> x is
an embedding with Jacobian G = [[e_5, I_5], [r_A', 0]], and

    M_6 = G^T D_e G,     h_6 = G^T (D_e dG/dt dQ + h_e),

D_e = [[M, m J^T], [m J, m I]], h_e = (h(q~, dq~), m dq~^T d2f dq~ + m g e_z) (the coupling terms of
the floating model cancel, since J is a gradient). Hence, with a = r_A', c = r_A'' = -r_A:

    M_6[q, q] = M(q_c),   M_6[q, f] = M[:, 5] + m J^T a,   M_6[f, f] = M[5, 5] + 2 m J[:, 5].a + m |a|^2,
    h_6[q] = h + m J^T c dq_f^2,
    h_6[f] = h_5 + m J[:, 5].c dq_f^2 + m a.(c dq_f^2 + dq~^T d2f dq~ + g e_z).

M, J and a all turn with q_f (M not at all), so M_6 depends on q_c only: rotating the foot at fixed
joints turns the robot rigidly about the toe. The generalised forces are (0, Gamma): the toe pivot
does no work and the foot has no actuator against the ground, so the foot row

    M_6[f, :] ddQ + h_6[f] = 0

is the moment balance about the toe (d sigma_T / dt = m g x_G, x_G from the toe); at q_f = dq_f =
ddq_f = 0 it is, term by term, the CoP equation (11) with l = l_max. The toe-pivot constraint holds
by construction (the toe is the origin); what it costs is the toe's reaction
R = m d2 r_G/dt2 + m g e_z (eqs. 7-8 with the CoM measured from the toe), whose R_z must stay
positive and, with friction, R_x within the cone.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.biped import P_G, P_HP, P_LMAX, P_LMIN, P_MASS, TB_F, TB_H, TB_J, TB_M, TB_QUAD, TB_SIZE, model_terms
from copwalk.core.jit import kernel
from copwalk.core.linalg import spd_solve_into

# ---- the 6-DoF state in a source vector: Q (6) then dQ (6) -----------------------------------------
Y_QF = 0  # foot angle q_f about the toe, rad
Y_Q = 1  # q_1..q_5 (q_5: ankle angle from the foot's normal)
Y_DQF = 6
Y_DQ = 7
N_Y = 12

# ---- one block of toe-model terms (toe_terms writes w[o:o + TT_SIZE]) -------------------------------
TT_M = 0  # M_6 (36, row major, order q_f, q_1..q_5)
TT_H = 36  # h_6 (6): Coriolis, centrifugal and gravity
TT_JG = 42  # Jacobian of the CoM from the toe with respect to Q (2 x 6, rows x then z)
TT_QG = 54  # dQ^T d2 r_G / dQ2 dQ (2)
TT_G = 56  # CoM from the toe (2)
TT_ANK = 58  # r_A, r_A', r_A'' (3 x 2): the ankle from the toe and its derivatives in q_f
TT_X5 = 64  # scratch: the flat-foot state (q~, dq~) (10)
TT_B5 = 74  # the flat-foot model block at (q~, dq~) (copwalk.core.biped.TB_*)
TT_SIZE = TT_B5 + TB_SIZE


@kernel
def ankle_from_toe_into(p, qf, out, oo):
    """r_A, dr_A/dq_f, d2r_A/dq_f2 of the stance ankle from the toe into ``out[oo:oo + 6]``: the
    ankle is l_max behind and h_p above the toe with the foot flat, the foot turned by q_f."""
    lt = p[P_LMAX]
    hp = p[P_HP]
    c = np.cos(qf)
    s = np.sin(qf)
    out[oo] = -lt * c + hp * s
    out[oo + 1] = lt * s + hp * c
    out[oo + 2] = lt * s + hp * c
    out[oo + 3] = lt * c - hp * s
    out[oo + 4] = lt * c - hp * s
    out[oo + 5] = -lt * s - hp * c


@kernel
def toe_terms(p, src, so, w, o):
    """M_6, h_6, the CoM Jacobian and quadratic term from the toe, the CoM and the ankle at
    Q = src[so:so + 6], dQ = src[so + 6:so + 12] into ``w[o:o + TT_SIZE]`` (``TT_*``), from the
    flat-foot terms at q~ = (q_1..q_4, q_5 + q_f) (module docstring)."""
    x5 = o + TT_X5
    b5 = o + TT_B5
    ak = o + TT_ANK
    for i in range(5):
        w[x5 + i] = src[so + Y_Q + i]
        w[x5 + 5 + i] = src[so + Y_DQ + i]
    w[x5 + 4] += src[so + Y_QF]
    w[x5 + 9] += src[so + Y_DQF]
    model_terms(p, w, x5, w, b5)
    ankle_from_toe_into(p, src[so + Y_QF], w, ak)
    m = p[P_MASS]
    dqf2 = src[so + Y_DQF] * src[so + Y_DQF]
    a0 = w[ak + 2]
    a1 = w[ak + 3]
    c0 = w[ak + 4] * dqf2
    c1 = w[ak + 5] * dqf2
    om = o + TT_M
    for i in range(5):
        jx = w[b5 + TB_J + i]
        jz = w[b5 + TB_J + 5 + i]
        for k in range(5):
            w[om + 6 * (1 + i) + 1 + k] = w[b5 + TB_M + 5 * i + k]
        mf = w[b5 + TB_M + 5 * i + 4] + m * (jx * a0 + jz * a1)
        w[om + 1 + i] = mf
        w[om + 6 * (1 + i)] = mf
        w[o + TT_H + 1 + i] = w[b5 + TB_H + i] + m * (jx * c0 + jz * c1)
        w[o + TT_JG + 1 + i] = jx
        w[o + TT_JG + 7 + i] = jz
    jx5 = w[b5 + TB_J + 4]
    jz5 = w[b5 + TB_J + 9]
    w[om] = w[b5 + TB_M + 24] + 2.0 * m * (jx5 * a0 + jz5 * a1) + m * (a0 * a0 + a1 * a1)
    qx = c0 + w[b5 + TB_QUAD]
    qz = c1 + w[b5 + TB_QUAD + 1]
    w[o + TT_H] = w[b5 + TB_H + 4] + m * (jx5 * c0 + jz5 * c1) + m * (a0 * qx + a1 * (qz + p[P_G]))
    w[o + TT_JG] = a0 + jx5
    w[o + TT_JG + 6] = a1 + jz5
    w[o + TT_QG] = qx
    w[o + TT_QG + 1] = qz
    w[o + TT_G] = w[ak] + w[b5 + TB_F]
    w[o + TT_G + 1] = w[ak + 1] + w[b5 + TB_F + 1]


@kernel
def toe_reaction_into(p, w, o, ddq, do, out, oo):
    """The toe's ground reaction R = m d2 r_G/dt2 + m g e_z (eqs. 7-8 about the pivot) at the block
    ``w[o:]`` and ddQ = ddq[do:do + 6] into ``out[oo:oo + 2]``."""
    m = p[P_MASS]
    rx = w[o + TT_QG]
    rz = w[o + TT_QG + 1]
    for k in range(6):
        rx += w[o + TT_JG + k] * ddq[do + k]
        rz += w[o + TT_JG + 6 + k] * ddq[do + k]
    out[oo] = m * rx
    out[oo + 1] = m * rz + m * p[P_G]


@kernel
def heel_height(p, qf):
    """Height of the stance heel above the ground with the foot turned by q_f about the toe."""
    return (p[P_LMIN] + p[P_LMAX]) * np.sin(qf)


# ---- allocating wrappers (Python callers, tests) -----------------------------------------------------


@kernel
def _toe_block(p, Q, dQ):
    y = np.empty(N_Y, dtype=p.dtype)
    for i in range(6):
        y[i] = Q[i]
        y[6 + i] = dQ[i]
    w = np.zeros(TT_SIZE, dtype=p.dtype)
    toe_terms(p, y, 0, w, 0)
    return w


@kernel
def toe_dynamics_terms(p, Q, dQ):
    """M_6 (6, 6), h_6 (6,), CoM from the toe (2,), its Jacobian (2, 6) and dQ^T d2r_G dQ (2,)."""
    w = _toe_block(p, Q, dQ)
    M = np.empty((6, 6), dtype=p.dtype)
    jac = np.empty((2, 6), dtype=p.dtype)
    for i in range(6):
        for k in range(6):
            M[i, k] = w[TT_M + 6 * i + k]
        jac[0, i] = w[TT_JG + i]
        jac[1, i] = w[TT_JG + 6 + i]
    return M, w[TT_H : TT_H + 6].copy(), w[TT_G : TT_G + 2].copy(), jac, w[TT_QG : TT_QG + 2].copy()


@kernel
def toe_forward_dynamics(p, Q, dQ, torque):
    """ddQ of the pivoting robot: M_6 ddQ = (0, Gamma) - h_6 (the foot unactuated)."""
    w = _toe_block(p, Q, dQ)
    b = np.empty(6, dtype=p.dtype)
    b[0] = -w[TT_H]
    for i in range(5):
        b[1 + i] = torque[i] - w[TT_H + 1 + i]
    ddq = np.empty(6, dtype=p.dtype)
    L = np.zeros(36, dtype=p.dtype)
    spd_solve_into(6, w, TT_M, b, 0, ddq, 0, L, 0)
    return ddq


@kernel
def toe_reaction(p, Q, dQ, ddQ):
    """The toe's ground reaction (R_x, R_z) at a state and acceleration."""
    w = _toe_block(p, Q, dQ)
    out = np.empty(2, dtype=p.dtype)
    toe_reaction_into(p, w, 0, ddQ, 0, out, 0)
    return out
