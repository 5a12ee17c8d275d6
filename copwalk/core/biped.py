"""Planar 5-link biped with massless feet (paper Sect. 2), in closed form.

Convention (docs/model.md): absolute link directions b are measured from the upward vertical towards
+x; direction b is the unit vector u(b) = (sin b, cos b). Links, in this order everywhere:
0 stance shank (ankle->knee), 1 stance thigh (knee->hip), 2 torso (hip->head),
3 swing thigh (hip->knee), 4 swing shank (knee->ankle). The absolute angles are affine in q:
b = T q + c with c = (0, 0, pi, pi, pi).

Because every centre of mass is a constant combination of the u(b_j), the kinetic energy is
K = 1/2 sum_jk C_jk cos(b_j - b_k) db_j db_k (+ rotor terms), which gives M, h and every CoM term in a
few dozen flops with no symbolic algebra. Positive rotation is forward (clockwise in the x-z plane).

One kernel, :func:`model_terms`, evaluates every single-support term into a block of a flat buffer
(layout ``TB_*``); everything else here is a thin allocating wrapper around it, or kinematics.
Kernels are dtype-generic (float64, or complex128 for complex-step derivatives).

Robot parameters are one flat vector; its offsets are the ``P_*`` constants below and it is
built by :func:`copwalk.problem.model.pack_robot`.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import inline_kernel, kernel

from copwalk.core.linalg import cholesky_solve
from copwalk.core.path import PT_SIZE, path_into

# ---- layout of the robot parameter vector --------------------------------------------------------
P_G = 0  # gravity, m/s^2
P_MASS = 1  # total mass m, kg
P_HP = 2  # h_p: ankle height above the sole, m
P_LMIN = 3  # heel length l_min (heel at x = -l_min), m
P_LMAX = 4  # toe length l_max, m
P_ROTOR = 5  # rotor inertia of the hip and knee motors, kg m^2
P_LEN = 6  # 5 link lengths
P_LINK_MASS = 11  # 5 link masses
P_COM = 16  # 5 distances joint -> centre of mass (from knee for shanks, hip for thighs and torso)
P_INERTIA = 21  # 5 inertias about that joint axis
P_C = 26  # 5x5 kinetic-energy coefficients C_jk (row major)
P_MU = 51  # 5 mass moments mu_j: m * f(q) = sum_j mu_j u(b_j)
P_A = 56  # 5x5 a_ij: centre of mass of link i = sum_j a_ij u(b_j)
# the toe-rotation sub-phase (copwalk.core.toe; set from path.toe_roll by copwalk.problem.phases, zero = the
# foot flat all step, so that a robot packed without them is today's)
P_TOE_START = 81  # s_r
P_TOE_ANGLE = 82  # q_f^d(1), rad
P_SIZE = 83

N_LINKS = 5

# ---- one block of model terms (model_terms writes w[o:o + TB_SIZE]) --------------------------------
TB_M = 0  # M (25, row major)
TB_H = 25  # h (5)
TB_F = 30  # centre of mass f (2)
TB_J = 32  # df/dq (2 x 5, row major)
TB_QUAD = 42  # dq^T d2f/dq2 dq (2)
TB_SWING = 44  # swing-foot height above the stance sole
TB_SB = 45  # scratch: sin b, cos b, db, Mb, Mb T, hb, jb
TB_CB = 50
TB_DB = 55
TB_MB = 60
TB_A = 85
TB_HB = 110
TB_JB = 115
TB_SIZE = 125

# b = T q + c
T_MATRIX = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0, 0.0, 1.0],
        [-1.0, -1.0, 0.0, 0.0, 1.0],
        [-1.0, -1.0, 0.0, 1.0, 1.0],
        [-1.0, -1.0, 1.0, 1.0, 1.0],
    ]
)
T_OFFSET = np.array([0.0, 0.0, np.pi, np.pi, np.pi])

# Leg exchange E (eq. 12): E(q) = [q3, q4, q1, q2, q5 - q1 - q2 + q3 + q4]; linear, an involution.
E_MATRIX = np.array(
    [
        [0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [-1.0, -1.0, 1.0, 1.0, 1.0],
    ]
)


def derived_parameters(raw: np.ndarray) -> np.ndarray:
    """Fill C, mu and a of a parameter vector whose raw entries (up to P_C) are set. Plain numpy,
    dtype-generic (a complex vector gives complex derived entries)."""
    p = raw.copy()
    L = p[P_LEN : P_LEN + 5]
    m = p[P_LINK_MASS : P_LINK_MASS + 5]
    d = p[P_COM : P_COM + 5]
    inertia_joint = p[P_INERTIA : P_INERTIA + 5]
    a = np.zeros((5, 5), dtype=p.dtype)
    a[0, 0] = L[0] - d[0]  # stance shank: CoM d from the knee, the far end from the ankle
    a[1, 0], a[1, 1] = L[0], L[1] - d[1]
    a[2, 0], a[2, 1], a[2, 2] = L[0], L[1], d[2]
    a[3, 0], a[3, 1], a[3, 3] = L[0], L[1], d[3]
    a[4, 0], a[4, 1], a[4, 3], a[4, 4] = L[0], L[1], L[3], d[4]
    inertia_com = inertia_joint - m * d * d
    C = (a * m[:, None]).T @ a + np.diag(inertia_com)
    p[P_MASS] = m.sum()
    p[P_C : P_C + 25] = C.ravel()
    p[P_MU : P_MU + 5] = m @ a
    p[P_A : P_A + 25] = a.ravel()
    return p


# ---------------------------------------------------------------------------------------------------
# kinematics


@inline_kernel
def link_angles_into(src, so, b, bo):
    """Absolute link directions b = T q + c of q = src[so:so + 5] into b[bo:bo + 5] (radians)."""
    b[bo] = src[so + 4]
    b[bo + 1] = src[so + 4] - src[so]
    b[bo + 2] = b[bo + 1] - src[so + 1] + np.pi
    b[bo + 3] = b[bo + 2] + src[so + 3]
    b[bo + 4] = b[bo + 3] + src[so + 2]


@inline_kernel
def sole_x_of_sines(p, sn, o):
    """The swing ankle's x ahead of the stance ankle from the links' sin b_j in sn[o:o + 5] (the torso's, j = 2,
    unused): the one formula of the closed loop's swing sole (copwalk.core.closed_loop.rhs, A_SOLE_HEEL and
    A_SOLE_TOE) and of :func:`copwalk.core.footing.soles_on_path`."""
    L = P_LEN
    return p[L] * sn[o] + p[L + 1] * sn[o + 1] + p[L + 3] * sn[o + 3] + p[L + 4] * sn[o + 4]


@inline_kernel
def swing_of_cosines(p, c, o):
    """The swing sole's height above the stance sole from the links' cos b_j in c[o:o + 5] (the torso's,
    j = 2, unused): the one formula of :func:`model_terms` and :func:`swing_heights`."""
    L = P_LEN
    return p[L] * c[o] + p[L + 1] * c[o + 1] + p[L + 3] * c[o + 3] + p[L + 4] * c[o + 4]


@inline_kernel
def link_rates_into(src, so, db, dbo):
    """Absolute link angular velocities db = T dq of dq = src[so:so + 5] into db[dbo:dbo + 5]."""
    db[dbo] = src[so + 4]
    db[dbo + 1] = src[so + 4] - src[so]
    db[dbo + 2] = db[dbo + 1] - src[so + 1]
    db[dbo + 3] = db[dbo + 2] + src[so + 3]
    db[dbo + 4] = db[dbo + 3] + src[so + 2]


@inline_kernel
def transpose_t_into(v, vo, out, oo, scale):
    """out[oo:oo + 5] = scale * T^T v[vo:vo + 5]: absolute-angle forces to joint-space forces."""
    out[oo] = -(v[vo + 1] + v[vo + 2] + v[vo + 3] + v[vo + 4]) * scale
    out[oo + 1] = -(v[vo + 2] + v[vo + 3] + v[vo + 4]) * scale
    out[oo + 2] = v[vo + 4] * scale
    out[oo + 3] = (v[vo + 3] + v[vo + 4]) * scale
    out[oo + 4] = (v[vo] + v[vo + 1] + v[vo + 2] + v[vo + 3] + v[vo + 4]) * scale


@kernel
def link_angles(q):
    """Absolute link directions b = T q + c (radians)."""
    b = np.empty(5, dtype=q.dtype)
    link_angles_into(q, 0, b, 0)
    return b


@kernel
def link_rates(dq):
    """Absolute link angular velocities db = T dq."""
    db = np.empty(5, dtype=dq.dtype)
    link_rates_into(dq, 0, db, 0)
    return db


@kernel
def joint_positions(p, q):
    """(6, 2) array: stance ankle, stance knee, hip, head, swing knee, swing ankle (x, z)."""
    b = link_angles(q)
    L = p[P_LEN : P_LEN + 5]
    out = np.zeros((6, 2), dtype=p.dtype)
    out[1, 0] = L[0] * np.sin(b[0])
    out[1, 1] = L[0] * np.cos(b[0])
    out[2, 0] = out[1, 0] + L[1] * np.sin(b[1])
    out[2, 1] = out[1, 1] + L[1] * np.cos(b[1])
    out[3, 0] = out[2, 0] + L[2] * np.sin(b[2])
    out[3, 1] = out[2, 1] + L[2] * np.cos(b[2])
    out[4, 0] = out[2, 0] + L[3] * np.sin(b[3])
    out[4, 1] = out[2, 1] + L[3] * np.cos(b[3])
    out[5, 0] = out[4, 0] + L[4] * np.sin(b[4])
    out[5, 1] = out[4, 1] + L[4] * np.cos(b[4])
    return out


@kernel
def swing_ankle(p, q, dq):
    """Swing ankle position (2,), velocity (2,), Jacobian (2, 5) and dJ/dt dq (2,)."""
    b = link_angles(q)
    db = link_rates(dq)
    pos = np.zeros(2, dtype=p.dtype)
    vel = np.zeros(2, dtype=p.dtype)
    acc = np.zeros(2, dtype=p.dtype)
    jb = np.zeros((2, 5), dtype=p.dtype)  # Jacobian with respect to b
    for j in (0, 1, 3, 4):
        L = p[P_LEN + j]
        s = np.sin(b[j])
        c = np.cos(b[j])
        pos[0] += L * s
        pos[1] += L * c
        jb[0, j] = L * c
        jb[1, j] = -L * s
        vel[0] += L * c * db[j]
        vel[1] -= L * s * db[j]
        acc[0] -= L * s * db[j] * db[j]
        acc[1] -= L * c * db[j] * db[j]
    jac = np.empty((2, 5), dtype=p.dtype)
    for r in range(2):
        transpose_t_into(jb[r], 0, jac[r], 0, 1.0)
    return pos, vel, jac, acc


# ---------------------------------------------------------------------------------------------------
# the single-support terms


@kernel
def model_terms(p, src, so, w, o):
    """M (eq. 2), h, f (eq. 6), df/dq, dq^T d2f dq (eq. 8) and the swing-foot height at
    q = src[so:so + 5], dq = src[so + 5:so + 10], into the block ``w[o:o + TB_SIZE]`` (``TB_*``).

    M = T^T (C o cos(b_j - b_k)) T + rotor inertias, applied through T's column sums; the Coriolis
    part of h vanishes in absolute angles, leaving centrifugal and gravity terms.
    """
    sb = o + TB_SB
    cb = o + TB_CB
    db = o + TB_DB
    mb = o + TB_MB
    am = o + TB_A
    hb = o + TB_HB
    jb = o + TB_JB
    link_angles_into(src, so, w, sb)  # b, then replaced by its sines
    for j in range(5):
        bj = w[sb + j]
        w[sb + j] = np.sin(bj)
        w[cb + j] = np.cos(bj)
    link_rates_into(src, so + 5, w, db)
    g = p[P_G]
    m = p[P_MASS]
    px = 0.0 * w[sb]  # zeros of the buffer's dtype
    pz = px
    qx = px
    qz = px
    for j in range(5):
        w[hb + j] = px
    for j in range(5):
        mu = p[P_MU + j]
        sj = w[sb + j]
        cj = w[cb + j]
        dbj2 = w[db + j] * w[db + j]
        w[mb + 6 * j] = p[P_C + 6 * j]  # cos(0) = 1, sin(0) = 0
        # C is symmetric: each pair j < k once (cos(bj - bk) symmetric, sin(bj - bk) antisymmetric)
        for k in range(j + 1, 5):
            cjk = p[P_C + 5 * j + k]
            sk = w[sb + k]
            ck = w[cb + k]
            m_jk = cjk * (cj * ck + sj * sk)
            w[mb + 5 * j + k] = m_jk
            w[mb + 5 * k + j] = m_jk
            t_jk = cjk * (sj * ck - cj * sk)
            w[hb + j] += t_jk * w[db + k] * w[db + k]
            w[hb + k] -= t_jk * dbj2
        w[hb + j] -= g * mu * sj
        px += mu * sj
        pz += mu * cj
        w[jb + j] = mu * cj
        w[jb + 5 + j] = -mu * sj
        qx -= mu * sj * dbj2
        qz -= mu * cj * dbj2
    # A = Mb T: row i of A is T^T (row i of Mb)
    for i in range(5):
        transpose_t_into(w, mb + 5 * i, w, am + 5 * i, 1.0)
    # M = T^T A: column k of M is T^T (column k of A)
    om = o + TB_M
    for k in range(5):
        c0 = w[am + k]
        c1 = w[am + 5 + k]
        c2 = w[am + 10 + k]
        c3 = w[am + 15 + k]
        c4 = w[am + 20 + k]
        w[om + 20 + k] = c0 + c1 + c2 + c3 + c4
        w[om + 15 + k] = c3 + c4
        w[om + 10 + k] = c4
        w[om + 5 + k] = -(c2 + c3 + c4)
        w[om + k] = w[om + 5 + k] - c1
    rotor = p[P_ROTOR]
    for i in range(4):
        w[om + 6 * i] += rotor
    transpose_t_into(w, hb, w, o + TB_H, 1.0)
    inv_m = 1.0 / m
    w[o + TB_F] = px * inv_m
    w[o + TB_F + 1] = pz * inv_m
    transpose_t_into(w, jb, w, o + TB_J, inv_m)
    transpose_t_into(w, jb + 5, w, o + TB_J + 5, inv_m)
    w[o + TB_QUAD] = qx * inv_m
    w[o + TB_QUAD + 1] = qz * inv_m
    w[o + TB_SWING] = swing_of_cosines(p, w, cb)


@inline_kernel
def cop_coefficients_into(p, w, o, out, oo):
    """N0 (5), Nl (5), h0, hl of eq. (11) from the model block ``w[o:]`` into ``out[oo:oo + 12]``."""
    m = p[P_MASS]
    hp = p[P_HP]
    for k in range(5):
        out[oo + k] = w[o + TB_M + 20 + k] + m * hp * w[o + TB_J + k]
        out[oo + 5 + k] = m * w[o + TB_J + 5 + k]
    out[oo + 10] = w[o + TB_H + 4] + m * hp * w[o + TB_QUAD]  # h[4] = dN/dt dq - m g x_g
    out[oo + 11] = m * w[o + TB_QUAD + 1] + m * p[P_G]


@kernel
def _terms_block(p, q, dq):
    x = np.empty(10, dtype=p.dtype)
    for i in range(5):
        x[i] = q[i]
        x[5 + i] = dq[i]
    w = np.empty(TB_SIZE, dtype=p.dtype)
    model_terms(p, x, 0, w, 0)
    return w


@kernel
def dynamics_terms(p, q, dq):
    """All single-support terms at once: M (5, 5), h (5,), com f (2,), df/dq (2, 5), dq^T d2f dq (2,)."""
    w = _terms_block(p, q, dq)
    M = np.empty((5, 5), dtype=p.dtype)
    jac = np.empty((2, 5), dtype=p.dtype)
    for i in range(5):
        for k in range(5):
            M[i, k] = w[TB_M + 5 * i + k]
        jac[0, i] = w[TB_J + i]
        jac[1, i] = w[TB_J + 5 + i]
    return M, w[TB_H : TB_H + 5].copy(), w[TB_F : TB_F + 2].copy(), jac, w[TB_QUAD : TB_QUAD + 2].copy()


@kernel
def mass_matrix(p, q):
    """M(q_c) of eq. (2)."""
    return dynamics_terms(p, q, np.zeros(5, dtype=p.dtype))[0]


@kernel
def bias_forces(p, q, dq):
    """h(q, dq) of eq. (2): centrifugal and gravity forces."""
    return dynamics_terms(p, q, dq)[1]


@kernel
def gravity_forces(p, q):
    """dP/dq: the part of h(q, dq) that remains at rest."""
    return dynamics_terms(p, q, np.zeros(5, dtype=p.dtype))[1]


@kernel
def com_position(p, q):
    """Centre of mass f(q) of eq. (6), relative to the stance ankle."""
    return dynamics_terms(p, q, np.zeros(5, dtype=p.dtype))[2]


@kernel
def com_terms(p, q, dq):
    """CoM position f (2,), Jacobian df/dq (2, 5) and dq^T (d2f/dq2) dq (2,) of eq. (8)."""
    _, _, f, jac, quad = dynamics_terms(p, q, dq)
    return f, jac, quad


@kernel
def swing_foot_height(p, q):
    """Height of the swing sole above the ground (the sole is h_p below the ankle, like the stance one)."""
    return _terms_block(p, q, np.zeros(5, dtype=p.dtype))[TB_SWING]


@kernel
def swing_heights(p, coeffs, s_values, heights):
    """Swing-foot height at q^d(s) for each s of ``s_values`` into ``heights`` (path admissibility; the
    rough-ground landing's guard): :func:`model_terms`' TB_SWING by its own two steps (the link directions,
    :func:`swing_of_cosines`) without the rest of the model's terms, bit for bit
    (tests/core/test_swing_heights.py), about twice as fast."""
    pt = np.empty(PT_SIZE, dtype=coeffs.dtype)
    c = np.empty(5, dtype=p.dtype)
    for i in range(s_values.shape[0]):
        heights[i] = swing_height_at(p, coeffs, s_values[i], pt, c)


@inline_kernel
def swing_height_at(p, coeffs, s, pt, c):
    """:func:`swing_heights` at one s, in the scratch ``pt`` (PT_SIZE) and ``c`` (5)."""
    path_into(coeffs, s, pt, 0)
    link_angles_into(pt, 0, c, 0)
    for j in range(5):
        c[j] = np.cos(c[j])
    return swing_of_cosines(p, c, 0)


@kernel
def cop_coefficients(p, M, h, jac, quad):
    """N0, Nl (5,) and h0, hl of eq. (11) from the terms of :func:`dynamics_terms`."""
    w = np.zeros(TB_SIZE, dtype=p.dtype)
    for i in range(5):
        w[TB_H + i] = h[i]
        for k in range(5):
            w[TB_M + 5 * i + k] = M[i, k]
            if i < 2:
                w[TB_J + 5 * i + k] = jac[i, k]
    w[TB_QUAD] = quad[0]
    w[TB_QUAD + 1] = quad[1]
    out = np.empty(12, dtype=p.dtype)
    cop_coefficients_into(p, w, 0, out, 0)
    return out[0:5].copy(), out[5:10].copy(), out[10], out[11]


@kernel
def forward_dynamics(p, q, dq, torque):
    """ddq = M^-1 (Gamma - h) of eq. (2)."""
    M, h, _, _, _ = dynamics_terms(p, q, dq)
    return cholesky_solve(M, torque - h)


@kernel
def ground_reaction(p, jac, quad, ddq):
    """R of eqs. (7)-(8): m (d2 f/dt2) + m g e_z."""
    m = p[P_MASS]
    R = np.empty(2, dtype=p.dtype)
    for r in range(2):
        acc = quad[r]
        for k in range(5):
            acc += jac[r, k] * ddq[k]
        R[r] = m * acc
    R[1] += m * p[P_G]
    return R


@kernel
def cop_from_foot_balance(p, ankle_torque, R):
    """Horizontal CoP l from the moment balance (9) of the massless stance foot."""
    if R[1] == 0.0:  # no normal force: no CoP (guarded so JIT and pure Python agree)
        return np.nan
    return -(ankle_torque + p[P_HP] * R[0]) / R[1]


@kernel
def cop_position(p, q, dq, ddq):
    """Horizontal CoP l given by the dynamics through eq. (11); returns (l, denominator Nl ddq + hl)."""
    w = _terms_block(p, q, dq)
    c = np.empty(12, dtype=p.dtype)
    cop_coefficients_into(p, w, 0, c, 0)
    num = c[10]
    den = c[11]  # Nl ddq + hl = R_z: zero only when the foot is about to take off
    for k in range(5):
        num += c[k] * ddq[k]
        den += c[5 + k] * ddq[k]
    if den == 0.0:
        return np.nan, den
    return -num / den, den


@kernel
def mechanical_energy(p, q, dq):
    """Kinetic (including rotors) and potential energy; the potential is m g z_g."""
    w = _terms_block(p, q, dq)
    kinetic = 0.0 * w[0]
    for i in range(5):
        for k in range(5):
            kinetic += 0.5 * dq[i] * w[TB_M + 5 * i + k] * dq[k]
    potential = p[P_G] * p[P_MASS] * w[TB_F + 1]
    return kinetic, potential
