"""Exact Jacobians of the toe roll's fields and guards, by complex step (for the toe roll's monodromy).

The pivot law's right-hand side (copwalk.core.toe_loop.pivot_rhs) depends on the state through the
smooth model (the 6-DoF terms, the path, the foot-angle profile) and through the finite-time terms
psi_k(e_k, de_k) of eq. (19), whose regularisation x (x^2 + delta^2)^c turns sharp within delta of zero
error (where the cycle runs) and whose evaluation switches to a series there (no complex branch). So
the Jacobian is the chain rule

    df/dx_j = d/dh Im f(x + i h e_j, psi + i h dpsi/dx_j) / h,

dpsi/dx exact (copwalk.core.closed_loop_jacobian.dsig: the derivative of whichever evaluation sig used)
and everything else by complex step through copwalk.core.toe_loop.pivot_field_into, the one kernel of
the pivot law's equations: pivot_rhs evaluates psi and calls it, the complex step holds psi given (in
the buffers' dtype: the same kernels, toe_terms, model_terms, spd_solve_into, a finite push's force,
on complex128).
The path and the foot angle enter as their s-Taylor polynomials r + i h r' (their values and
derivatives from path_into and foot_angle_into, real), taken on the rotation's side of s_r, where
q_f^d'' jumps. Exact to round-off: no difference step.

The same field with ``late`` = 1 is the flat plant under the pivot law (copwalk.analysis.toe_contact's
``late`` mode: the pivot law's torques at q_f = dq_f = 0, the flat plant's forward dynamics); the
guards' gradients (the plant's CoP at the toe, the swing sole's height) are complex steps of their
algebraic formulas on the state and the field's exact accelerations.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.biped import P_HP, P_TOE_ANGLE, P_TOE_START, TB_SWING, cop_coefficients_into, model_terms
from copwalk.core.closed_loop import (K_C_B, K_C_NU, K_C_PHI, K_DELTA, K_EPS, K_NU, K_P_B, K_P_NU, K_P_PHI, K_SER_B,
                                      K_SER_NU, K_SER_PHI, N_X, X_DQ, X_Q, X_S, X_SD, X_W, sig)
from copwalk.core.closed_loop_jacobian import dsig
from copwalk.core.cop import RIGHT
from copwalk.core.jit import kernel
from copwalk.core.path import PT_D1, PT_D2, PT_D3, PT_Q, PT_SIZE, path_into
from copwalk.core.toe import FA_D1, FA_D2, FA_D3, FA_Q, FA_SIZE, foot_angle_into
from copwalk.core.toe_loop import (N_XT, WT_C, WT_P, WT_PSI, WT_RD, WT_SIZE, WT_Y, X_DQF, X_QF, pivot_field_into,
                                   toe_coordinates_into)
from copwalk.core.toe_model import TT_ANK, TT_B5, toe_terms

CS_H = 1e-30  # imaginary step (no subtraction: any tiny value)


@kernel
def pivot_reference_into(pc, coeffs, s, ref):
    """ref (4, 6): r, r', r'', r''' at s in the order (q_f, q) (r = (q_f^d, q^d)), on the rotation's
    side of s_r."""
    pt = np.empty(PT_SIZE)
    path_into(coeffs, s, pt, 0)
    fa = np.empty(FA_SIZE)
    foot_angle_into(pc[P_TOE_START], pc[P_TOE_ANGLE], s, RIGHT, fa, 0)
    ref[0, 0] = fa[FA_Q]
    ref[1, 0] = fa[FA_D1]
    ref[2, 0] = fa[FA_D2]
    ref[3, 0] = fa[FA_D3]
    for i in range(5):
        ref[0, 1 + i] = pt[PT_Q + i]
        ref[1, 1 + i] = pt[PT_D1 + i]
        ref[2, 1 + i] = pt[PT_D2 + i]
        ref[3, 1 + i] = pt[PT_D3 + i]


@kernel
def finite_time_into(x, ref, ctrl, psi, dpsi):
    """psi (6) of eq. (19) at the pivoting state x (N_XT) and dpsi/dx (6, N_XT), exact (toe_loop's
    _finite_time and its derivative)."""
    eps = ctrl[K_EPS]
    nu = ctrl[K_NU]
    d2 = ctrl[K_DELTA] * ctrl[K_DELTA]
    inv_d2 = 1.0 / d2
    a_b = 2.0 * ctrl[K_C_B] + 1.0
    a_phi = 2.0 * ctrl[K_C_PHI] + 1.0
    sd = x[X_SD]
    for k in range(6):
        for j in range(N_XT):
            dpsi[k, j] = 0.0
        col = X_QF if k == 0 else X_Q + k - 1
        rcol = X_DQF if k == 0 else X_DQ + k - 1
        e = x[col] - ref[0, k]
        de = x[rcol] - ref[1, k] * sd
        z = eps * de
        sig_b = sig(z, ctrl[K_C_B], d2, ctrl[K_P_B], ctrl, K_SER_B)
        phi = e + sig_b / (2.0 - nu)
        sig_nu = sig(z, ctrl[K_C_NU], d2, ctrl[K_P_NU], ctrl, K_SER_NU)
        sig_phi = sig(phi, ctrl[K_C_PHI], d2, ctrl[K_P_PHI], ctrl, K_SER_PHI)
        psi[k] = -sig_nu - sig_phi
        dsb = dsig(z, sig_b, a_b, inv_d2, ctrl[K_P_B])
        dsn = dsig(z, sig_nu, nu, inv_d2, ctrl[K_P_NU])
        dsp = dsig(phi, sig_phi, a_phi, inv_d2, ctrl[K_P_PHI])
        d_e = -dsp
        d_de = -eps * (dsn + dsp * dsb / (2.0 - nu))
        # e = x_k - r_k(s), de = dx_k - r_k'(s) sdot
        dpsi[k, col] += d_e
        dpsi[k, rcol] += d_de
        dpsi[k, X_S] += -d_e * ref[1, k] - d_de * ref[2, k] * sd
        dpsi[k, X_SD] += -d_de * ref[1, k]


@kernel
def pivot_jacobian(x, pc, pp, coeffs, ctrl, late):
    """(df/dx, f) of the pivoting loop at x (N_XT; ``late`` = 1: the flat plant under the pivot law at
    the flat state x (N_X), the foot held at q_f = dq_f = 0), with a finite push's force (ctrl's
    K_PUSH_*), exact (module docstring); the W column is zero (nothing reads W)."""
    n = N_X if late == 1 else N_XT
    xr = np.zeros(N_XT)
    for j in range(n):
        xr[j] = x[j]
    ref = np.empty((4, 6))
    pivot_reference_into(pc, coeffs, xr[X_S], ref)
    psi = np.empty(6)
    dpsi = np.empty((6, N_XT))
    finite_time_into(xr, ref, ctrl, psi, dpsi)
    xc = np.empty(N_XT, dtype=np.complex128)
    w = np.zeros(WT_SIZE, dtype=np.complex128)
    dxc = np.zeros(N_XT, dtype=np.complex128)
    jac = np.zeros((n, n))
    f = np.empty(n)
    for j in range(n):
        if j == X_W:
            continue
        for i in range(N_XT):
            xc[i] = xr[i]
        xc[j] += 1j * CS_H
        ds = CS_H if j == X_S else 0.0
        for k in range(6):
            w[WT_PSI + k] = psi[k] + 1j * CS_H * dpsi[k, j]
            for r in range(3):
                w[WT_RD + 6 * r + k] = ref[r, k] + 1j * ds * ref[r + 1, k]
        # a saturated torque is the limit, a constant (the clip reads the real part: the real run's)
        pivot_field_into(xc, pc, pp, ctrl, late, w, dxc)
        for i in range(n):
            jac[i, j] = dxc[i].imag / CS_H
            f[i] = dxc[i].real
    return jac, f


@kernel
def swing_height_gradient(pc, x, pivoting):
    """d/dx (N_XT) of the swing sole's height that the impact guard reads (the controller's model):
    pivoting, toe_loop's A_SWING (the stance ankle above the toe plus the swing ankle above it, in q and
    q_f); flat, the flat loop's (TB_SWING, in q)."""
    grad = np.zeros(N_XT)
    xc = np.zeros(N_XT, dtype=np.complex128)
    w = np.zeros(WT_SIZE, dtype=np.complex128)
    cols = 6 if pivoting == 1 else 5
    for jj in range(cols):
        j = X_QF if jj == 5 else X_Q + jj
        for i in range(N_XT):
            xc[i] = x[i] if pivoting == 1 or i < N_X else 0.0
        xc[j] += 1j * CS_H
        if pivoting == 1:
            toe_coordinates_into(xc, w, WT_Y)
            toe_terms(pc, w, WT_Y, w, WT_C)
            g = w[WT_C + TT_ANK + 1] + w[WT_C + TT_B5 + TB_SWING] - pc[P_HP]
        else:
            model_terms(pc, xc, X_Q, w, WT_P)
            g = w[WT_P + TB_SWING]
        grad[j] = g.imag / CS_H
    return grad


@kernel
def cop_guard_gradient(pp, x, ddq, dddq, lever):
    """d/dx (N_X) of the flat plant's CoP guard at the toe, lever R_z + (l R_z's moment) = (lever - l) R_z
    with lever = l_max + the CoP tolerance (the flat loop's A_TOE, toe_contact's late E_TOE), from q,
    dq, the plant's ddq and its exact Jacobian dddq (5, N_X); also the guard's value."""
    grad = np.zeros(N_X)
    xc = np.zeros(10, dtype=np.complex128)
    w = np.zeros(WT_SIZE, dtype=np.complex128)
    c = np.zeros(12, dtype=np.complex128)
    value = 0.0
    for j in range(N_X):
        if j == X_W:
            continue
        for i in range(10):
            xc[i] = x[i]
        if j < 10:
            xc[j] += 1j * CS_H
        model_terms(pp, xc, 0, w, WT_P)
        cop_coefficients_into(pp, w, WT_P, c, 0)
        num = c[10]
        den = c[11]
        for k in range(5):
            a = ddq[k] + 1j * CS_H * dddq[k, j]
            num += c[k] * a
            den += c[5 + k] * a
        g = lever * den + num
        grad[j] = g.imag / CS_H
        value = g.real
    return grad, value
