"""The closed loop with its variational equations: the state-transition matrix integrated alongside.

The augmented state is ``y = (x, Phi)``: x the closed loop's state (``copwalk.core.closed_loop.X_*``,
N_X = 13) and Phi a (N_V x ncol) block of tangent columns, stored column after column from
``y[N_X]`` (``y[N_X + N_V * j + i] = Phi[i, j]``), N_V = 12 for (q, dq, s, sdot) (the work W is left
out). Each column obeys dPhi/dt = J(x) Phi, with J the Jacobian of the closed loop in the branch of
law 2 in use; the first ``ncol - npar`` columns are plain tangents, the last ``npar`` are parameter
columns forced by df/dp (the disturbances of the gait sensitivity norm, ``P_*`` below).

J has six non-trivial rows (ddq and sddot); the others are dq/dt = dq and ds/dt = sdot
(:func:`copwalk.core.closed_loop.rhs_jacobian` gives the six rows).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from copwalk.core.closed_loop import N_AUX, N_X, W_SIZE, X_DQ, X_S, X_SD, nrt_free_jit, rhs

N_V = 12  # tangent coordinates: q (5), dq (5), s, sdot
V_Q = 0
V_DQ = 5
V_S = 10
V_SD = 11
N_JAC = 6 * N_V  # the non-trivial rows: d ddq (5 x 12), d sddot (1 x 12)
N_GRAD = 3 * N_V  # gradients of law 2's target, u1 and u2


@njit(cache=True)
def augmented_size(ncol):
    return N_X + N_V * ncol


@njit(cache=True)  # nrt_free_jit once rhs_jacobian allocates nothing
def field(y, dy, aux, pc, pp, coeffs, cop, lp, ctrl, w, full, mode, ncol, jac, grads):
    """dy/dt of the augmented state: the closed loop (copwalk.core.closed_loop.rhs) and, for ncol > 0,
    J Phi column by column. Returns rhs's status code."""
    code = rhs(y, dy, aux, pc, pp, coeffs, cop, lp, ctrl, w, full, mode)
    if ncol == 0:
        return code
    rhs_jacobian(y, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads)
    for j in range(ncol):
        o = N_X + N_V * j
        for i in range(5):
            dy[o + V_Q + i] = y[o + V_DQ + i]
        dy[o + V_S] = y[o + V_SD]
        for r in range(6):
            acc = 0.0
            for c in range(N_V):
                acc += jac[N_V * r + c] * y[o + c]
            if r < 5:
                dy[o + V_DQ + r] = acc
            else:
                dy[o + V_SD] = acc
    return code


# ---- development stand-in: central differences of rhs (replaced by the analytic Jacobian) --------

@njit(cache=True)
def _fd_column(x, k, h, pc, pp, coeffs, cop, lp, ctrl, mode, col):
    xp = x[:N_X].copy()
    xm = x[:N_X].copy()
    fp = np.empty(N_X)
    fm = np.empty(N_X)
    ap = np.empty(N_AUX)
    ww = np.zeros(W_SIZE)
    xp[k] += h
    xm[k] -= h
    rhs(xp, fp, ap, pc, pp, coeffs, cop, lp, ctrl, ww, False, mode)
    rhs(xm, fm, ap, pc, pp, coeffs, cop, lp, ctrl, ww, False, mode)
    for r in range(5):
        col[r] = (fp[X_DQ + r] - fm[X_DQ + r]) / (2 * h)
    col[5] = (fp[X_SD] - fm[X_SD]) / (2 * h)


@njit(cache=True)
def rhs_jacobian(x, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads):
    c1 = np.empty(6)
    c2 = np.empty(6)
    for c in range(N_V):
        k = c if c < 10 else (X_S if c == 10 else X_SD)
        h = 1e-7 * max(1.0, abs(x[k]))
        _fd_column(x, k, h, pc, pp, coeffs, cop, lp, ctrl, mode, c1)
        _fd_column(x, k, 0.5 * h, pc, pp, coeffs, cop, lp, ctrl, mode, c2)
        for r in range(6):
            jac[N_V * r + c] = (4.0 * c2[r] - c1[r]) / 3.0
    for i in range(N_GRAD):
        grads[i] = 0.0
