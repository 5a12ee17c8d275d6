"""Planar 5-link biped with massless feet (paper Sect. 2), in closed form.

Convention (docs/model.md): absolute link directions b are measured from the upward vertical towards
+x; direction b is the unit vector u(b) = (sin b, cos b). Links, in this order everywhere:
0 stance shank (ankle->knee), 1 stance thigh (knee->hip), 2 torso (hip->head),
3 swing thigh (hip->knee), 4 swing shank (knee->ankle). The absolute angles are affine in q:
b = T q + c with c = (0, 0, pi, pi, pi).

Because every centre of mass is a constant combination of the u(b_j), the kinetic energy is
K = 1/2 sum_jk C_jk cos(b_j - b_k) db_j db_k (+ rotor terms), which gives M, h and every CoM term in a
few dozen flops with no symbolic algebra. Positive rotation is forward (clockwise in the x-z plane).

Robot parameters are one flat float64 vector; its offsets are the ``P_*`` constants below and it is
built by :func:`copwalk.model.pack_robot`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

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
P_SIZE = 81

N_LINKS = 5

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
    """Fill C, mu and a of a parameter vector whose raw entries (up to P_C) are set. Plain numpy."""
    p = raw.copy()
    L = p[P_LEN : P_LEN + 5]
    m = p[P_LINK_MASS : P_LINK_MASS + 5]
    d = p[P_COM : P_COM + 5]
    inertia_joint = p[P_INERTIA : P_INERTIA + 5]
    a = np.zeros((5, 5))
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


@njit(cache=True)
def link_angles(q):
    """Absolute link directions b = T q + c (radians)."""
    b = np.empty(5)
    b[0] = q[4]
    b[1] = q[4] - q[0]
    b[2] = b[1] - q[1] + np.pi
    b[3] = b[2] + q[3]
    b[4] = b[3] + q[2]
    return b


@njit(cache=True)
def link_rates(dq):
    """Absolute link angular velocities db = T dq."""
    db = np.empty(5)
    db[0] = dq[4]
    db[1] = dq[4] - dq[0]
    db[2] = db[1] - dq[1]
    db[3] = db[2] + dq[3]
    db[4] = db[3] + dq[2]
    return db


@njit(cache=True)
def _transpose_t(v):
    """T^T v for the fixed T above: maps absolute-angle forces to joint-space forces."""
    out = np.empty(5)
    out[0] = -v[1] - v[2] - v[3] - v[4]
    out[1] = -v[2] - v[3] - v[4]
    out[2] = v[4]
    out[3] = v[3] + v[4]
    out[4] = v[0] + v[1] + v[2] + v[3] + v[4]
    return out


@njit(cache=True)
def joint_positions(p, q):
    """(6, 2) array: stance ankle, stance knee, hip, head, swing knee, swing ankle (x, z)."""
    b = link_angles(q)
    L = p[P_LEN : P_LEN + 5]
    out = np.zeros((6, 2))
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


@njit(cache=True)
def swing_ankle(p, q, dq):
    """Swing ankle position (2,), velocity (2,), Jacobian (2, 5) and dJ/dt dq (2,)."""
    b = link_angles(q)
    db = link_rates(dq)
    pos = np.zeros(2)
    vel = np.zeros(2)
    acc = np.zeros(2)
    jb = np.zeros((2, 5))  # Jacobian with respect to b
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
    jac = jb @ T_MATRIX
    return pos, vel, jac, acc


@njit(cache=True)
def swing_foot_height(p, q):
    """Height of the swing sole above the ground (the sole is h_p below the ankle, like the stance one)."""
    b = link_angles(q)
    z = 0.0
    for j in (0, 1, 3, 4):
        z += p[P_LEN + j] * np.cos(b[j])
    return z


@njit(cache=True)
def com_position(p, q):
    """Centre of mass f(q) of eq. (6), relative to the stance ankle."""
    b = link_angles(q)
    m = p[P_MASS]
    out = np.zeros(2)
    for j in range(5):
        out[0] += p[P_MU + j] * np.sin(b[j])
        out[1] += p[P_MU + j] * np.cos(b[j])
    return out / m


@njit(cache=True)
def com_terms(p, q, dq):
    """CoM position f (2,), Jacobian df/dq (2, 5) and dq^T (d2f/dq2) dq (2,) of eq. (8)."""
    b = link_angles(q)
    db = link_rates(dq)
    m = p[P_MASS]
    pos = np.zeros(2)
    jb = np.zeros((2, 5))
    quad = np.zeros(2)
    for j in range(5):
        mu = p[P_MU + j] / m
        s = np.sin(b[j])
        c = np.cos(b[j])
        pos[0] += mu * s
        pos[1] += mu * c
        jb[0, j] = mu * c
        jb[1, j] = -mu * s
        quad[0] -= mu * s * db[j] * db[j]
        quad[1] -= mu * c * db[j] * db[j]
    return pos, jb @ T_MATRIX, quad


@njit(cache=True)
def mass_matrix(p, q):
    """M(q_c) of eq. (2): T^T (C o cos(b_j - b_k)) T plus the hip and knee rotor inertias."""
    b = link_angles(q)
    Mb = np.empty((5, 5))
    for j in range(5):
        for k in range(5):
            Mb[j, k] = p[P_C + 5 * j + k] * np.cos(b[j] - b[k])
    M = T_MATRIX.T @ Mb @ T_MATRIX
    for i in range(4):
        M[i, i] += p[P_ROTOR]
    return M


@njit(cache=True)
def bias_forces(p, q, dq):
    """h(q, dq) of eq. (2): centrifugal and gravity forces (the Coriolis part vanishes in b)."""
    b = link_angles(q)
    db = link_rates(dq)
    g = p[P_G]
    hb = np.empty(5)
    for j in range(5):
        acc = -g * p[P_MU + j] * np.sin(b[j])
        for k in range(5):
            acc += p[P_C + 5 * j + k] * np.sin(b[j] - b[k]) * db[k] * db[k]
        hb[j] = acc
    return _transpose_t(hb)


@njit(cache=True)
def gravity_forces(p, q):
    """dP/dq: the part of h(q, dq) that remains at rest."""
    b = link_angles(q)
    hb = np.empty(5)
    for j in range(5):
        hb[j] = -p[P_G] * p[P_MU + j] * np.sin(b[j])
    return _transpose_t(hb)


@njit(cache=True)
def dynamics_terms(p, q, dq):
    """All single-support terms at once, sharing the trigonometry.

    Returns M (5, 5), h (5,), com f (2,), df/dq (2, 5) and dq^T d2f dq (2,).
    """
    b = link_angles(q)
    db = link_rates(dq)
    g = p[P_G]
    m = p[P_MASS]
    sb = np.sin(b)
    cb = np.cos(b)
    Mb = np.empty((5, 5))
    hb = np.empty(5)
    pos = np.zeros(2)
    jb = np.zeros((2, 5))
    quad = np.zeros(2)
    for j in range(5):
        mu = p[P_MU + j]
        acc = -g * mu * sb[j]
        for k in range(5):
            cjk = p[P_C + 5 * j + k]
            # cos(bj - bk), sin(bj - bk) from the sines and cosines already computed
            cos_jk = cb[j] * cb[k] + sb[j] * sb[k]
            sin_jk = sb[j] * cb[k] - cb[j] * sb[k]
            Mb[j, k] = cjk * cos_jk
            acc += cjk * sin_jk * db[k] * db[k]
        hb[j] = acc
        pos[0] += mu * sb[j]
        pos[1] += mu * cb[j]
        jb[0, j] = mu * cb[j]
        jb[1, j] = -mu * sb[j]
        quad[0] -= mu * sb[j] * db[j] * db[j]
        quad[1] -= mu * cb[j] * db[j] * db[j]
    M = T_MATRIX.T @ Mb @ T_MATRIX
    for i in range(4):
        M[i, i] += p[P_ROTOR]
    return M, _transpose_t(hb), pos / m, (jb @ T_MATRIX) / m, quad / m


@njit(cache=True)
def cop_coefficients(p, M, h, jac, quad):
    """N0, Nl (5,) and h0, hl of eq. (11) from the terms of :func:`dynamics_terms`."""
    m = p[P_MASS]
    hp = p[P_HP]
    N0 = M[4, :] + m * hp * jac[0, :]
    Nl = m * jac[1, :]
    h0 = h[4] + m * hp * quad[0]  # h[4] = dN/dt dq - m g x_g, the fifth line of (2)
    hl = m * quad[1] + m * p[P_G]
    return N0, Nl, h0, hl


@njit(cache=True)
def cholesky_solve(A, rhs):
    """Solve A x = rhs for a small symmetric positive-definite A (here 5x5).

    Hand-written because LAPACK's call overhead dominates at this size (benchmarks/bench_model.py).
    """
    n = A.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            acc = A[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = np.sqrt(acc)
            else:
                L[i, j] = acc / L[j, j]
    y = np.empty(n)
    for i in range(n):
        acc = rhs[i]
        for k in range(i):
            acc -= L[i, k] * y[k]
        y[i] = acc / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        acc = y[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * x[k]
        x[i] = acc / L[i, i]
    return x


@njit(cache=True)
def forward_dynamics(p, q, dq, torque):
    """ddq = M^-1 (Gamma - h) of eq. (2)."""
    M, h, _, _, _ = dynamics_terms(p, q, dq)
    return cholesky_solve(M, torque - h)


@njit(cache=True)
def ground_reaction(p, jac, quad, ddq):
    """R of eqs. (7)-(8): m (d2 f/dt2) + m g e_z."""
    m = p[P_MASS]
    R = np.empty(2)
    R[0] = m * (jac[0, :] @ ddq + quad[0])
    R[1] = m * (jac[1, :] @ ddq + quad[1]) + m * p[P_G]
    return R


@njit(cache=True)
def cop_from_foot_balance(p, ankle_torque, R):
    """Horizontal CoP l from the moment balance (9) of the massless stance foot."""
    if R[1] == 0.0:  # no normal force: no CoP (guarded so JIT and pure Python agree)
        return np.nan
    return -(ankle_torque + p[P_HP] * R[0]) / R[1]


@njit(cache=True)
def cop_position(p, q, dq, ddq):
    """Horizontal CoP l given by the dynamics through eq. (11); returns (l, denominator Nl ddq + hl)."""
    M, h, _, jac, quad = dynamics_terms(p, q, dq)
    N0, Nl, h0, hl = cop_coefficients(p, M, h, jac, quad)
    den = Nl @ ddq + hl  # = R_z: zero only when the foot is about to take off
    if den == 0.0:
        return np.nan, den
    return -(N0 @ ddq + h0) / den, den


@njit(cache=True)
def mechanical_energy(p, q, dq):
    """Kinetic (including rotors) and potential energy; the potential is m g z_g."""
    M = mass_matrix(p, q)
    kinetic = 0.5 * dq @ (M @ dq)
    potential = p[P_G] * p[P_MASS] * com_position(p, q)[1]
    return kinetic, potential


@njit(cache=True)
def impact_solve(p, q, dq_minus):
    """Flat-foot impact of the swing foot with take-off of the stance foot (eqs. 12-13), before E.

    The 7-DOF model adds the stance-ankle position r_A; the impulse I_R2 acts at the swing ankle (a
    massless foot transmits no impulsive moment through its ankle). With K = 1/2 dq^T M dq
    + m v_A^T Jg dq + 1/2 m |v_A|^2 the impact equations are
        M (dq+ - dq-) + m Jg^T v_A+ = J2^T I,   m Jg (dq+ - dq-) + m v_A+ = I,   J2 dq+ + v_A+ = 0.
    Eliminating v_A+ = -J2 dq+ and I leaves the inertia matrix about the landing ankle,
        [M - m Jg^T Jg + m (J2 - Jg)^T (J2 - Jg)] dq+ = (M - m J2^T Jg) dq-,
    symmetric positive definite, so a 5x5 Cholesky solve replaces a 9x9 LU (and compiles 5x faster).
    Returns dq+ (5,) in the old labels, the impulse I_R2 (2,) and the old stance ankle velocity (2,).
    """
    m = p[P_MASS]
    M, _, _, jg, _ = dynamics_terms(p, q, dq_minus)
    _, _, j2, _ = swing_ankle(p, q, dq_minus)
    d = j2 - jg
    A = M - m * (jg.T @ jg) + m * (d.T @ d)
    rhs = M @ dq_minus - m * (j2.T @ (jg @ dq_minus))
    dq_plus = cholesky_solve(A, rhs)
    v_old = -(j2 @ dq_plus)
    impulse = m * (jg @ (dq_plus - dq_minus)) + m * v_old
    return dq_plus, impulse, v_old


@njit(cache=True)
def impact_matrix(p, q):
    """Delta(q) of eq. (12) (old labels): dq+ = Delta dq-."""
    D = np.empty((5, 5))
    e = np.zeros(5)
    for k in range(5):
        e[:] = 0.0
        e[k] = 1.0
        dq_plus, _, _ = impact_solve(p, q, e)
        D[:, k] = dq_plus
    return D


@njit(cache=True)
def relabel(q):
    """Leg exchange E of eq. (12), for positions and velocities alike."""
    return E_MATRIX @ q


@njit(cache=True)
def impact_map(p, q, dq_minus):
    """q+ = E q, dq+ = E Delta(q) dq-, and the impulse I_R2 and old-stance-ankle take-off velocity."""
    dq_plus, impulse, old_ankle_velocity = impact_solve(p, q, dq_minus)
    return relabel(q), relabel(dq_plus), impulse, old_ankle_velocity
