"""The tangents of the pivoting closed loop (copwalk.core.toe_loop) for the toe roll's monodromy.

The pivot law's right-hand side f(x) (15 states) depends on x through the smooth model (the 6-DoF
terms, the path, the foot-angle profile) and through the finite-time terms psi_k(e_k, de_k) of
eq. (19), whose regularisation x (x^2 + delta^2)^c turns sharp within delta (1e-4) of zero error:
exactly where the cycle runs. So the Jacobian is taken in two parts,

    df/dx = (df/dx at psi fixed) + (df/dpsi) (dpsi/dx),

dpsi/dx exact (copwalk.core.closed_loop_jacobian.dsig, the derivative of whichever evaluation sig
used; e_k = x_k - r_k(s), de_k = dx_k - r_k'(s) sdot), df/dpsi exact to round-off by a central
difference (f is affine in psi while no torque saturates), and df/dx at psi fixed by Richardson's
fourth-order central differences of the smooth rest (h = 1e-3 max(1, |x_j|): truncation ~h^4, round-off
~1e-13 |f| / h; measured against h = 5e-4 in tests/analysis/test_toe_monodromy.py). That rest is
:func:`pivot_field`, the kernel pivot_rhs's equations in Python with psi an argument (the kernel's
dx to round-off, tested). Not the exact Jacobian of the kernel (its model terms have no derivative
code yet): the error of this one is the differences' on smooth functions, about 1e-11 of |J|.
"""

from __future__ import annotations

import numpy as np

from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.core.biped import P_TOE_ANGLE, P_TOE_START
from copwalk.core.closed_loop_jacobian import dsig
from copwalk.core.cop import RIGHT
from copwalk.core.path import PT_D1, PT_D2, PT_Q, PT_SIZE, path_into
from copwalk.core.toe import FA_D1, FA_D2, FA_Q, FA_SIZE, foot_angle_into
from copwalk.core.toe_model import N_Y, TT_H, TT_M, TT_SIZE, Y_DQ, Y_DQF, Y_Q, Y_QF, toe_terms

FD_H = 1e-3  # Richardson step, relative to max(1, |x_j|)
PSI_H = 1e-2  # df/dpsi: f is affine in psi (no saturation), any step is exact to round-off


def _reference(pc, coeffs, s):
    """r, r', r'', r''' (6 each, order (q_f, q)) at s, on the rotation's side of s_r."""
    pt = np.zeros(PT_SIZE)
    path_into(coeffs, s, pt, 0)
    fa = np.zeros(FA_SIZE)
    foot_angle_into(pc[P_TOE_START], pc[P_TOE_ANGLE], s, RIGHT, fa, 0)
    r = np.concatenate([[fa[FA_Q]], pt[PT_Q:PT_Q + 5]])
    r1 = np.concatenate([[fa[FA_D1]], pt[PT_D1:PT_D1 + 5]])
    r2 = np.concatenate([[fa[FA_D2]], pt[PT_D2:PT_D2 + 5]])
    return r, r1, r2


def _coords(x):
    """(positions, rates) of the six outputs (q_f, q) in the state's own coordinates."""
    return (np.concatenate([[x[tl.X_QF]], x[cl.X_Q:cl.X_Q + 5]]),
            np.concatenate([[x[tl.X_DQF]], x[cl.X_DQ:cl.X_DQ + 5]]))


def finite_time_terms(x, pc, coeffs, ctrl):
    """psi (6) of eq. (19) at x and dpsi/dx (6, N_XT), exact."""
    r, r1, r2 = _reference(pc, coeffs, x[cl.X_S])
    pos, rate = _coords(x)
    sd = x[cl.X_SD]
    eps, nu = ctrl[cl.K_EPS], ctrl[cl.K_NU]
    inv_d2 = 1.0 / (ctrl[cl.K_DELTA] * ctrl[cl.K_DELTA])
    a_b, a_phi = 2.0 * ctrl[cl.K_C_B] + 1.0, 2.0 * ctrl[cl.K_C_PHI] + 1.0
    d2 = ctrl[cl.K_DELTA] ** 2
    psi = np.empty(6)
    dpsi = np.zeros((6, tl.N_XT))
    cols = [tl.X_QF] + list(range(cl.X_Q, cl.X_Q + 5))
    rate_cols = [tl.X_DQF] + list(range(cl.X_DQ, cl.X_DQ + 5))
    for k in range(6):
        e = pos[k] - r[k]
        de = rate[k] - r1[k] * sd
        z = eps * de
        sig_b = cl.sig(z, ctrl[cl.K_C_B], d2, ctrl[cl.K_P_B], ctrl, cl.K_SER_B)
        phi = e + sig_b / (2.0 - nu)
        sig_nu = cl.sig(z, ctrl[cl.K_C_NU], d2, ctrl[cl.K_P_NU], ctrl, cl.K_SER_NU)
        sig_phi = cl.sig(phi, ctrl[cl.K_C_PHI], d2, ctrl[cl.K_P_PHI], ctrl, cl.K_SER_PHI)
        psi[k] = -sig_nu - sig_phi
        dsb = dsig(z, sig_b, a_b, inv_d2, ctrl[cl.K_P_B])
        dsn = dsig(z, sig_nu, nu, inv_d2, ctrl[cl.K_P_NU])
        dsp = dsig(phi, sig_phi, a_phi, inv_d2, ctrl[cl.K_P_PHI])
        d_e = -dsp
        d_de = -eps * (dsn + dsp * dsb / (2.0 - nu))
        # e = x_k - r_k(s), de = dx_k - r_k'(s) sdot
        dpsi[k, cols[k]] += d_e
        dpsi[k, rate_cols[k]] += d_de
        dpsi[k, cl.X_S] += -d_e * r1[k] - d_de * r2[k] * sd
        dpsi[k, cl.X_SD] += -d_de * r1[k]
    return psi, dpsi


def pivot_field(x, psi, pc, pp, coeffs, ctrl):
    """dx/dt (N_XT) of the pivoting loop with the finite-time terms ``psi`` given: pivot_rhs's
    equations (copwalk.core.toe_loop) in Python."""
    y = np.empty(N_Y)
    y[Y_QF], y[Y_DQF] = x[tl.X_QF], x[tl.X_DQF]
    y[Y_Q:Y_Q + 5], y[Y_DQ:Y_DQ + 5] = x[cl.X_Q:cl.X_Q + 5], x[cl.X_DQ:cl.X_DQ + 5]
    y[Y_Q + 4] -= x[tl.X_QF]
    y[Y_DQ + 4] -= x[tl.X_DQF]
    wc = np.zeros(TT_SIZE)
    toe_terms(pc, y, 0, wc, 0)
    _, r1, r2 = _reference(pc, coeffs, x[cl.X_S])
    sd = x[cl.X_SD]
    V = r2 * sd * sd + psi / (ctrl[cl.K_EPS] ** 2)
    V[5] -= V[0]  # to Q: the ankle from the foot's normal
    rq = r1.copy()
    rq[5] -= rq[0]
    M = wc[TT_M:TT_M + 36].reshape(6, 6)
    H = wc[TT_H:TT_H + 6]
    sdd = -(M[0] @ V + H[0]) / (M[0] @ rq)
    ddQd = rq * sdd + V
    tq = M[1:] @ ddQd + H[1:]
    tq[4] += ctrl[cl.K_ANKLE_BIAS]
    lim = ctrl[cl.K_TQ_LIMIT]
    sat = bool(np.any(np.abs(tq) > lim))
    tq = np.clip(tq, -lim, lim)
    if ctrl[cl.K_NOMINAL] == 1.0 and not sat:
        ddQ = ddQd
    else:
        wp = np.zeros(TT_SIZE)
        toe_terms(pp, y, 0, wp, 0)
        Hp = wp[TT_H:TT_H + 6]
        ddQ = np.linalg.solve(wp[TT_M:TT_M + 36].reshape(6, 6), np.concatenate([[-Hp[0]], tq - Hp[1:]]))
    dx = np.empty(tl.N_XT)
    dx[cl.X_Q:cl.X_Q + 5] = x[cl.X_DQ:cl.X_DQ + 5]
    dx[cl.X_DQ:cl.X_DQ + 5] = ddQ[1:]
    dx[cl.X_DQ + 4] += ddQ[0]  # back to the shank's absolute angle
    dx[cl.X_S] = sd
    dx[cl.X_SD] = sdd
    dx[cl.X_W] = tq @ y[Y_DQ:Y_DQ + 5]
    dx[tl.X_QF] = x[tl.X_DQF]
    dx[tl.X_DQF] = ddQ[0]
    return dx


def richardson(fun, x, h, forward=()):
    """d fun / dx (m, n) by fourth-order central differences, step h * max(1, |x_j|); the columns in
    ``forward`` by the fourth-order forward stencil (x_j only increased: a kink behind x)."""
    cols = []
    for j in range(len(x)):
        hj = h * max(1.0, abs(x[j]))

        def at(t, j=j):
            xx = x.copy()
            xx[j] += t
            return np.asarray(fun(xx), dtype=float)
        if j in forward:
            f = [at(k * hj) for k in range(5)]
            cols.append((-25.0 * f[0] + 48.0 * f[1] - 36.0 * f[2] + 16.0 * f[3] - 3.0 * f[4]) / (12.0 * hj))
        else:
            cols.append((8.0 * (at(hj) - at(-hj)) - (at(2 * hj) - at(-2 * hj))) / (12.0 * hj))
    return np.array(cols).T


def pivot_jacobian(x, pc, pp, coeffs, ctrl, h: float = FD_H):
    """df/dx (N_XT, N_XT) of the pivoting loop at x (module docstring)."""
    psi, dpsi = finite_time_terms(x, pc, coeffs, ctrl)
    # q_f^d'' jumps at s_r (the rotation's knot): no difference in s may reach behind it
    forward = (cl.X_S,) if x[cl.X_S] - 2.0 * h * max(1.0, abs(x[cl.X_S])) < pc[P_TOE_START] else ()
    j_rest = richardson(lambda xx: pivot_field(xx, psi, pc, pp, coeffs, ctrl), x, h, forward)
    j_psi = np.empty((tl.N_XT, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = PSI_H
        j_psi[:, k] = (pivot_field(x, psi + e, pc, pp, coeffs, ctrl)
                       - pivot_field(x, psi - e, pc, pp, coeffs, ctrl)) / (2.0 * PSI_H)
    return j_rest + j_psi @ dpsi
