"""The toe-rotation sub-phase of single support (docs/toe-rotation.md), in closed form.

On [s_r, 1] the stance foot rotates about its toe T by the prescribed angle q_f^d(s) (heel up,
forward positive as every angle of docs/model.md). The foot is massless, so rotating it at fixed
joints rotates the robot rigidly about T: the model is the five-link one in absolute angles
q = (q1..q4, q5 = the stance shank's angle from the vertical), its stance ankle carried on the foot
vector A - T = (a_x, a_z) = R(q_f) (-l_max, h_p), a sixth, massless link. The unactuated equation is
the moment balance about the toe (the sum of the six absolute-angle rows of Lagrange's equations), and
with the foot flat (q_f = q_f' = 0) it is eq. (11) with l = l_max, term by term: so a row of the
zero-dynamics table in rotation is the flat row at q^d(s) corrected by the foot's terms, written with
l^d = l_max (:func:`toe_row_into`), and every law's sddot there is the CoP-at-the-toe one.

The profile: q_f^d = 0 on [0, s_r], q_f^d = angle x^2 (3 - 2x) on [s_r, 1], x = (s - s_r) / (1 - s_r):
zero slope at s_r (no velocity jump) and at s = 1 (the stance ankle at rest when the swing foot lands,
so the impact is the flat-foot one, eqs. 12-13, at the rotated pose).
"""

from __future__ import annotations

import numpy as np

from copwalk.core.biped import P_G, P_HP, P_LMAX, P_MASS, P_MU, P_TOE_ANGLE, P_TOE_START, TB_CB, TB_F, TB_SB
from copwalk.core.jit import inline_kernel, kernel

FA_Q = 0  # q_f^d(s), rad
FA_D1 = 1  # d q_f^d / ds
FA_D2 = 2
FA_D3 = 3
FA_SIZE = 4

PHASE_FLAT = 0.0  # the table's phase column: the foot flat, the law places the CoP
PHASE_TOE = 1.0  # rotating about the toe, the CoP at the toe


@inline_kernel
def foot_angle_into(start, angle, s, side, w, o):
    """q_f^d(s) and its first three s-derivatives into ``w[o:o + FA_SIZE]``: zeros on [0, s_r) and at s_r
    from the left (``side`` 1), the right limits at s_r from the right (``side`` 0: q_f'' jumps there)."""
    zero = 0.0 * w[o]
    if s.real < start.real or (s.real == start.real and side != 0) or angle.real == 0.0:
        w[o + FA_Q] = zero
        w[o + FA_D1] = zero
        w[o + FA_D2] = zero
        w[o + FA_D3] = zero
        return
    d = 1.0 / (1.0 - start)
    x = (s - start) * d
    w[o + FA_Q] = angle * x * x * (3.0 - 2.0 * x)
    w[o + FA_D1] = angle * 6.0 * x * (1.0 - x) * d
    w[o + FA_D2] = angle * (6.0 - 12.0 * x) * d * d
    w[o + FA_D3] = -12.0 * angle * d * d * d


@kernel
def foot_angle(p, s, side):
    """(q_f^d, dq_f^d/ds, d2q_f^d/ds2, d3q_f^d/ds3) at s for the robot ``p``'s toe roll (``side`` at s_r:
    0 the right limit, 1 the left one)."""
    w = np.zeros(FA_SIZE, dtype=p.dtype)
    foot_angle_into(p[P_TOE_START], p[P_TOE_ANGLE], s, side, w, 0)
    return w[FA_Q], w[FA_D1], w[FA_D2], w[FA_D3]


@inline_kernel
def in_toe_roll(p, s, side):
    """Whether s (``side`` 0: the right limit, 1: the left one at s_r) is in the toe-rotation sub-phase."""
    start = p[P_TOE_START].real
    return p[P_TOE_ANGLE].real != 0.0 and (s.real > start or (s.real == start and side == 0))


@inline_kernel
def foot_vector(p, qf):
    """A - T = R(q_f) (-l_max, h_p): the stance ankle from the toe."""
    lmax = p[P_LMAX]
    hp = p[P_HP]
    c = np.cos(qf)
    sn = np.sin(qf)
    return -lmax * c + hp * sn, lmax * sn + hp * c


@kernel
def toe_row_into(p, fa, w, row, c):
    """Turn the flat table row ``row`` at q^d(s) (the model block ``w`` at rest, its sines and cosines at
    TB_SB, TB_CB) into the toe-rotation row for the foot angle ``fa`` (FA_*); ``c`` holds the column
    offsets (C_LD, C_D0, C_DL, C_A0, C_AL, C_G0, C_GL, C_RX1, C_RX2, C_TQ1, C_TQ2, C_PHASE).

    Moment about the toe: D_T sddot + A_T sdot^2 + G_T = 0 with, from the flat row (X = m x_g's,
    Z = m z_g's sddot and sdot^2 coefficients, P = m g_com) and K = a_z P_z + a_x P_x + m |A - T|^2,
    D_T = D0 - h_p X1 + a_z X1 - a_x Z1 + q_f' K,
    A_T = A0 - h_p X2 + a_z X2 - a_x Z2 + q_f'' K + q_f'^2 (a_z P_x - a_x P_z), G_T = G0 - m g a_x,
    stored as the CoP relation at l = l_max (D0 = D_T - l_max Dl, ...), Dl and Al the rotated R_z's."""
    m = p[P_MASS]
    g = p[P_G]
    hp = p[P_HP]
    lmax = p[P_LMAX]
    qf = fa[FA_Q]
    d1 = fa[FA_D1]
    d2 = fa[FA_D2]
    ax, az = foot_vector(p, qf)
    px = m * w[TB_F]
    pz = m * w[TB_F + 1]
    k = az * pz + ax * px + m * (ax * ax + az * az)
    x1 = row[c[7]]
    x2 = row[c[8]]
    z1 = row[c[2]]
    z2 = row[c[4]]
    d_t = row[c[1]] - hp * x1 + az * x1 - ax * z1 + d1 * k
    a_t = row[c[3]] - hp * x2 + az * x2 - ax * z2 + d2 * k + d1 * d1 * (az * px - ax * pz)
    g_t = row[c[5]] - m * g * ax
    dl = z1 - m * ax * d1
    al = z2 - m * (ax * d2 + az * d1 * d1)
    gl = m * g
    row[c[0]] = lmax
    row[c[2]] = dl
    row[c[4]] = al
    row[c[6]] = gl
    row[c[1]] = d_t - lmax * dl
    row[c[3]] = a_t - lmax * al
    row[c[5]] = g_t - lmax * gl
    row[c[7]] = x1 + m * az * d1
    row[c[8]] = x2 + m * (az * d2 - ax * d1 * d1)
    # the joint torques: the links' rows gain the foot column, mu_j [(a_z cos b_j + a_x sin b_j) q_f''
    # + (a_z sin b_j - a_x cos b_j) q_f'^2] per unit sdot^2 (and q_f' per unit sddot), mapped by T^T
    t1 = 0.0 * x1
    t2 = t1
    for j in range(4, -1, -1):  # T^T's rows are suffix sums over the links (copwalk.core.biped)
        sj = w[TB_SB + j]
        cj = w[TB_CB + j]
        mu = p[P_MU + j]
        t1 += mu * (az * cj + ax * sj) * d1
        t2 += mu * ((az * cj + ax * sj) * d2 + (az * sj - ax * cj) * d1 * d1)
        if j == 4:
            row[c[9] + 2] += t1  # q3 (swing knee): link 4
            row[c[10] + 2] += t2
        elif j == 3:
            row[c[9] + 3] += t1  # q4 (swing hip): links 3, 4
            row[c[10] + 3] += t2
        elif j == 2:
            row[c[9] + 1] -= t1  # q2: -(links 2..4)
            row[c[10] + 1] -= t2
        elif j == 1:
            row[c[9]] -= t1  # q1: -(links 1..4)
            row[c[10]] -= t2
        else:
            row[c[9] + 4] += t1  # q5: all links
            row[c[10] + 4] += t2
    row[c[11]] = PHASE_TOE
