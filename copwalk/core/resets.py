"""What happens at the discontinuities of the hybrid system, to the state and to its tangents.

* The impact (12): the plant's impact map, relabelled, s restarts at 0 and sdot is either the
  least-squares projection of dq+ on q'(0) (``restart = 0``) or the paper's sdot-/alpha
  (``restart = alpha``). With perfect tracking both give sdot_k(1) / alpha (eq. 15).
  Tangents: the saltation matrix of the guard g = swing height - impact height, followed by the
  Jacobian of that reset, dq+ = E Delta(q) dq- differentiated in q by complex steps (exact).
* A switch of law 2's branch of (31): S = I + (f+ - f-) grad(g)^T / (grad(g) . f-), the identity
  wherever sddot is continuous across the switch (every switch but the one at the middle of the
  gap when the pole of (29) lies inside the foot).
* A push: an impulse iota on the hip or the torso's centre of mass, dq+ = dq- + M^-1 J^T iota with
  the stance foot held by an impulsive ground reaction I_R = m J_g (dq+ - dq-) - iota (which must
  press on the ground, with its centre of pressure on the foot).

Tangent columns are the (N_V x ncol) block of :mod:`copwalk.core.variational`.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel

from copwalk.core.biped import P_COM, P_HP, P_LEN, P_LMAX, P_LMIN, P_MASS, dynamics_terms, link_angles, swing_ankle
from copwalk.core.closed_loop import N_X, X_DQ, X_Q, X_S, X_SD, X_W
from copwalk.core.impact import impact_jacobian, impact_report, relabel
from copwalk.core.linalg import cholesky_solve
from copwalk.core.variational import N_V, V_DQ, V_Q, V_S, V_SD

PUSH_HIP = 0
PUSH_TORSO = 1


@kernel
def impact_restart(pp, coeffs, x, restart):
    """The plant's impact (12) at state x, relabelled, with s = 0 and sdot by the ``restart`` rule.

    Returns (x+ (N_X,), impulse I_R2 (2,), velocity of the leaving ankle (2,), kinetic energy lost,
    swing-ankle position before the impact (2,) = the new stance ankle relative to the old).
    """
    q_plus, dq_plus, impulse, v_old, loss, ankle = impact_report(pp, x[X_Q : X_Q + 5].copy(),
                                                                 x[X_DQ : X_DQ + 5].copy())
    out = np.zeros(N_X)
    for i in range(5):  # by element: a slice assignment compiles numba's shape-mismatch message (CPU s cold)
        out[X_Q + i] = q_plus[i]
        out[X_DQ + i] = dq_plus[i]
    out[X_S] = 0.0
    if restart > 0.0:
        out[X_SD] = x[X_SD] / restart
    else:
        num = 0.0
        den = 0.0
        for i in range(5):
            d = coeffs[i, 1]  # q'(0)
            num += d * dq_plus[i]
            den += d * d
        out[X_SD] = num / den  # least-squares sdot
    out[X_W] = 0.0
    return out, impulse, v_old, loss, ankle


@kernel
def impact_tangents(pp, coeffs, x, f, y, ncol, restart, lin, gcol):
    """Carry the tangent columns of y (at the pre-impact state x, dx/dt = f) through the impact.

    Each column first moves with the impact time (the saltation of the guard), then through the
    reset's Jacobian; written back in place. ``lin`` (3, ncol + 1) receives, per column and for a
    unit rise of the ground (the last column), the first-order changes of the impact time, of
    sdot_k(1) and of the step length; ``gcol`` (N_V,) the post-impact tangent of that rise.
    """
    q = x[X_Q : X_Q + 5].copy()
    dq = x[X_DQ : X_DQ + 5].copy()
    _, vel, jac, _ = swing_ankle(pp, q, dq)
    vz = vel[1]  # d(swing height)/dt = grad(g) . f, the impact guard's crossing speed
    Dq, Delta = impact_jacobian(pp, q, dq)
    d1d1 = 0.0
    for i in range(5):
        d1d1 += coeffs[i, 1] * coeffs[i, 1]  # |q'(0)|^2
    dx = np.empty(N_V)
    for j in range(ncol + 1):
        if j < ncol:
            o = N_X + N_V * j
            for i in range(N_V):
                dx[i] = y[o + i]
            dt = 0.0
            for i in range(5):
                dt -= jac[1, i] * dx[V_Q + i]
            dt /= vz
        else:  # the ground a unit higher: the same guard reached dt = 1 / vz earlier
            for i in range(N_V):
                dx[i] = 0.0
            dt = 1.0 / vz
        for i in range(5):
            dx[V_Q + i] += f[X_Q + i] * dt
            dx[V_DQ + i] += f[X_DQ + i] * dt
        dx[V_S] += f[X_S] * dt
        dx[V_SD] += f[X_SD] * dt
        lin[0, j] = dt
        lin[1, j] = dx[V_SD]
        length = 0.0
        for i in range(5):
            length += jac[0, i] * dx[V_Q + i]
        lin[2, j] = length
        # the reset: q+ = E q, dq+ = E Delta(q) dq-, s+ = 0, sdot+ by the restart rule
        ddq = np.zeros(5)
        for i in range(5):
            for k in range(5):
                ddq[i] += Dq[i, k] * dx[V_Q + k] + Delta[i, k] * dx[V_DQ + k]
        dq_new = relabel(ddq)
        q_new = relabel(dx[V_Q : V_Q + 5].copy())
        if restart > 0.0:
            sd_new = dx[V_SD] / restart
        else:
            sd_new = 0.0
            for i in range(5):
                sd_new += coeffs[i, 1] * dq_new[i] / d1d1
        if j < ncol:
            o = N_X + N_V * j
            for i in range(5):
                y[o + V_Q + i] = q_new[i]
                y[o + V_DQ + i] = dq_new[i]
            y[o + V_S] = 0.0
            y[o + V_SD] = sd_new
        else:
            for i in range(5):
                gcol[V_Q + i] = q_new[i]
                gcol[V_DQ + i] = dq_new[i]
            gcol[V_S] = 0.0
            gcol[V_SD] = sd_new


@kernel
def switch_saltation(y, f_minus, f_plus, grads, ncol, g_extra):
    """S = I + (f+ - f-) grad(g)^T / (grad(g) . f-) on the tangent columns, for a switch of law 2's
    branch; a no-op where sddot is continuous (f+ = f-). The only discontinuous switch is at the
    middle of the gap (pole of (29) inside the foot), g = sddot^d - (u1 + u2) / 2, whose gradient
    comes from ``grads`` (target, u1, u2; copwalk.core.closed_loop_jacobian.rhs_jacobian).
    ``g_extra`` (ncol,): the guard's change along each column through what is not in the state but
    moves with it (the post-impact correction's coefficients,
    copwalk.core.correction_tangents.switch_guard_tangents), added to grad(g) . dx."""
    jump = 0.0
    scale = 1.0
    for i in range(N_V):
        k = i if i < 10 else (X_S if i == V_S else X_SD)
        jump = max(jump, abs(f_plus[k] - f_minus[k]))
        scale = max(scale, abs(f_minus[k]))
    if jump <= 1e-12 * scale or ncol == 0:
        return
    grad = np.empty(N_V)
    for c in range(N_V):
        grad[c] = grads[0, c] - 0.5 * (grads[1, c] + grads[2, c])
    den = 0.0
    for c in range(N_V):
        k = c if c < 10 else (X_S if c == V_S else X_SD)
        den += grad[c] * f_minus[k]
    if den == 0.0:
        return
    for j in range(ncol):
        o = N_X + N_V * j
        dot = 0.0
        for c in range(N_V):
            dot += grad[c] * y[o + c]
        dot += g_extra[j]
        for i in range(N_V):
            k = i if i < 10 else (X_S if i == V_S else X_SD)
            y[o + i] += (f_plus[k] - f_minus[k]) * dot / den


@kernel
def push_jacobian(p, q, point):
    """(2, 5) Jacobian d(point)/dq of the hip (PUSH_HIP) or the torso's centre of mass (PUSH_TORSO)."""
    b = link_angles(q)
    jb = np.zeros((2, 5))
    for j in range(2):
        jb[0, j] = p[P_LEN + j] * np.cos(b[j])
        jb[1, j] = -p[P_LEN + j] * np.sin(b[j])
    if point == PUSH_TORSO:
        jb[0, 2] = p[P_COM + 2] * np.cos(b[2])
        jb[1, 2] = -p[P_COM + 2] * np.sin(b[2])
    jac = np.zeros((2, 5))
    for r in range(2):  # J = Jb T (T of copwalk.core.biped)
        jac[r, 4] = jb[r, 0] + jb[r, 1] + jb[r, 2] + jb[r, 3] + jb[r, 4]
        jac[r, 3] = jb[r, 3] + jb[r, 4]
        jac[r, 2] = jb[r, 4]
        jac[r, 1] = -(jb[r, 2] + jb[r, 3] + jb[r, 4])
        jac[r, 0] = jac[r, 1] - jb[r, 1]
    return jac


@kernel
def push_response(pp, q, point):
    """(5, 2) velocity jumps dq+ - dq- per unit impulse (x, z) at the push point, M^-1 J^T, and the
    (2, 2) impulsive ground reaction I_R per unit impulse, m J_g M^-1 J^T - I."""
    M, _, _, jg, _ = dynamics_terms(pp, q, np.zeros(5))
    J = push_jacobian(pp, q, point)
    out = np.empty((5, 2))
    reaction = np.empty((2, 2))
    m = pp[P_MASS]
    for c in range(2):
        jump = cholesky_solve(M, J[c, :].copy())
        for i in range(5):
            out[i, c] = jump[i]
        for r in range(2):
            acc = 0.0
            for i in range(5):
                acc += jg[r, i] * jump[i]
            reaction[r, c] = m * acc - (1.0 if r == c else 0.0)
    return out, reaction


@kernel
def apply_push(pp, y, impulse_x, impulse_z, point, ncol, first_col):
    """Apply the impulse to the state y (in place) and put the unit-impulse responses in the tangent
    columns from ``first_col`` on (x, then z; as many as fit before ncol). Returns (ok, I_Rz, CoP of the
    impulsive reaction): ok false when the ground would have to pull (I_Rz <= 0) or the impulsive CoP
    -h_p I_Rx / I_Rz falls off the foot (the stance foot would lift or rotate)."""
    q = y[X_Q : X_Q + 5].copy()
    jump, reaction = push_response(pp, q, point)
    irx = reaction[0, 0] * impulse_x + reaction[0, 1] * impulse_z
    irz = reaction[1, 0] * impulse_x + reaction[1, 1] * impulse_z
    for i in range(5):
        y[X_DQ + i] += jump[i, 0] * impulse_x + jump[i, 1] * impulse_z
    for c in range(2):
        j = first_col + c
        if j >= ncol:
            break
        o = N_X + N_V * j
        for i in range(N_V):
            y[o + i] = 0.0
        for i in range(5):
            y[o + V_DQ + i] = jump[i, c]
    if impulse_x == 0.0 and impulse_z == 0.0:
        return True, 0.0, 0.0
    if irz <= 0.0:
        return False, irz, np.nan
    l_imp = -pp[P_HP] * irx / irz
    return -pp[P_LMIN] <= l_imp <= pp[P_LMAX], irz, l_imp
