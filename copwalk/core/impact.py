"""The flat-foot impact of the swing foot (paper eqs. 12-13) and the leg exchange E."""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel

from copwalk.core.biped import P_MASS, dynamics_terms, joint_positions, mechanical_energy, swing_ankle
from copwalk.core.linalg import cholesky_solve


@kernel
def moving_ankle_impact(p, q, dq_minus, v_ankle):
    """Flat-foot impact of the swing foot with take-off of the stance foot (eqs. 12-13), before E.

    The 7-DOF model adds the stance-ankle position r_A; the impulse I_R2 acts at the swing ankle (a
    massless foot transmits no impulsive moment through its ankle). With K = 1/2 dq^T M dq
    + m v_A^T Jg dq + 1/2 m |v_A|^2 the impact equations are
        M (dq+ - dq-) + m Jg^T v_A+ = J2^T I,   m Jg (dq+ - dq-) + m v_A+ = I,   J2 dq+ + v_A+ = 0.
    Eliminating v_A+ = -J2 dq+ and I leaves the inertia matrix about the landing ankle,
        [M - m Jg^T Jg + m (J2 - Jg)^T (J2 - Jg)] dq+ = (M - m J2^T Jg) dq-,
    symmetric positive definite, so a 5x5 Cholesky solve replaces a 9x9 LU (and compiles 5x faster).
    With the stance ankle moving at ``v_ankle`` (2,) before the impact (the stance foot on its toe,
    copwalk.core.toe_impact) the right-hand side gains m (Jg - J2)^T v_A- and I_R2 = m Jg (dq+ - dq-)
    + m (v_A+ - v_A-); a flat stance foot is v_A- = 0, the same bits.
    Returns dq+ (5,) in the old labels, the impulse I_R2 (2,) and the old stance ankle velocity (2,).
    """
    m = p[P_MASS]
    M, _, _, jg, _ = dynamics_terms(p, q, dq_minus)
    _, _, j2, _ = swing_ankle(p, q, dq_minus)
    A = np.empty((5, 5), dtype=p.dtype)
    rhs = np.empty(5, dtype=p.dtype)
    jg_dq = np.zeros(2, dtype=p.dtype)
    for r in range(2):
        for k in range(5):
            jg_dq[r] += jg[r, k] * dq_minus[k]
    for i in range(5):
        acc = 0.0 * M[i, 0]
        for j in range(5):
            d_i0, d_j0 = j2[0, i] - jg[0, i], j2[0, j] - jg[0, j]
            d_i1, d_j1 = j2[1, i] - jg[1, i], j2[1, j] - jg[1, j]
            A[i, j] = M[i, j] - m * (jg[0, i] * jg[0, j] + jg[1, i] * jg[1, j]) + m * (d_i0 * d_j0 + d_i1 * d_j1)
            acc += M[i, j] * dq_minus[j]
        rhs[i] = acc - m * (j2[0, i] * jg_dq[0] + j2[1, i] * jg_dq[1])
        rhs[i] += m * ((jg[0, i] - j2[0, i]) * v_ankle[0] + (jg[1, i] - j2[1, i]) * v_ankle[1])
    dq_plus = cholesky_solve(A, rhs)
    v_old = np.zeros(2, dtype=p.dtype)
    impulse = np.zeros(2, dtype=p.dtype)
    for r in range(2):
        for k in range(5):
            v_old[r] -= j2[r, k] * dq_plus[k]
            impulse[r] += m * jg[r, k] * (dq_plus[k] - dq_minus[k])
        impulse[r] += m * (v_old[r] - v_ankle[r])
    return dq_plus, impulse, v_old


@kernel
def impact_solve(p, q, dq_minus):
    """Flat-foot impact of the swing foot with take-off of the stance foot (eqs. 12-13), before E: the
    stance ankle at rest before it (:func:`moving_ankle_impact`). Returns dq+ (5,) in the old labels,
    the impulse I_R2 (2,) and the old stance ankle velocity (2,)."""
    return moving_ankle_impact(p, q, dq_minus, np.zeros(2, dtype=p.dtype))


@kernel
def impact_matrix(p, q):
    """Delta(q) of eq. (12) (old labels): dq+ = Delta dq-."""
    D = np.empty((5, 5), dtype=p.dtype)
    e = np.zeros(5, dtype=p.dtype)
    for k in range(5):
        for i in range(5):
            e[i] = 1.0 if i == k else 0.0
        dq_plus, _, _ = impact_solve(p, q, e)
        for i in range(5):
            D[i, k] = dq_plus[i]
    return D


@kernel
def relabel(q):
    """Leg exchange E of eq. (12), for positions and velocities alike: E(q) = [q3, q4, q1, q2,
    q5 - q1 - q2 + q3 + q4] (``copwalk.core.biped.E_MATRIX``)."""
    out = np.empty(5, dtype=q.dtype)
    out[0] = q[2]
    out[1] = q[3]
    out[2] = q[0]
    out[3] = q[1]
    out[4] = q[4] - q[0] - q[1] + q[2] + q[3]
    return out


@kernel
def impact_map(p, q, dq_minus):
    """q+ = E q, dq+ = E Delta(q) dq-, and the impulse I_R2 and old-stance-ankle take-off velocity."""
    dq_plus, impulse, old_ankle_velocity = impact_solve(p, q, dq_minus)
    return relabel(q), relabel(dq_plus), impulse, old_ankle_velocity


@kernel
def impact_report(p, q, dq_minus):
    """The impact with its bookkeeping: (q+, dq+ relabelled, I_R2, old-ankle velocity, kinetic energy
    lost, swing-ankle position before the impact = the new stance ankle relative to the old)."""
    k_minus, _ = mechanical_energy(p, q, dq_minus)
    q_plus, dq_plus, impulse, v_old = impact_map(p, q, dq_minus)
    k_plus, _ = mechanical_energy(p, q_plus, dq_plus)
    ankle = joint_positions(p, q)[5].copy()
    return q_plus, dq_plus, impulse, v_old, k_minus - k_plus, ankle


@kernel
def impact_jacobian(p, q, dq_minus):
    """The impact map's Jacobian before relabelling: (d dq+/d q (5, 5), Delta(q) = d dq+/d dq- (5, 5)).

    dq+ solves A(q) dq+ = B(q) dq-, analytic in q, so its q-derivative comes by complex steps through
    :func:`impact_solve` itself, exact to round-off (no subtraction, so the step can be tiny).
    """
    h = 1e-30
    pc = p.astype(np.complex128)
    qc = q.astype(np.complex128)
    dqc = dq_minus.astype(np.complex128)
    Dq = np.empty((5, 5))
    for k in range(5):
        qc[k] = q[k] + 1j * h
        dq_plus, _, _ = impact_solve(pc, qc, dqc)
        qc[k] = q[k]
        for i in range(5):
            Dq[i, k] = dq_plus[i].imag / h
    return Dq, impact_matrix(p, q)
