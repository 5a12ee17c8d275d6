"""The exact Jacobian of the full-order closed loop (:func:`copwalk.core.closed_loop.rhs`).

:func:`rhs_jacobian`, called right after rhs at the same state, differentiates it exactly (d ddq and d sddot
with respect to q, dq, s, sdot) from what rhs left in ``w`` (``W_PHI``, ``W_SIG``, ``W_LAW``, the model
blocks, the path point, v, the plant's Cholesky factor) and in ``aux``; the model terms' derivatives are in
:mod:`copwalk.core.model_jacobian`; its scratch is ``w[W_JS:]`` (layout ``JS_*`` in closed_loop, since it is
part of the workspace rhs owns).
"""

from __future__ import annotations

import numpy as np

from copwalk.core import status
from copwalk.core.biped import P_LMAX, P_LMIN, TB_M, link_rates_into
from copwalk.core.cl_laws import law_gradient, tag_of
from copwalk.core.laws import MODE_NATURAL
from copwalk.core.model_jacobian import (CG_D0, CG_DL, CG_E0D, CG_E0Q, CG_ELD, CG_ELQ, cop_gradients_into,
                                         gamma_difference_b_into, gamma_jacobian_b_into, t_congruence_into)
from copwalk.core.path import PT_D1, PT_D2, PT_D3
from copwalk.core.closed_loop import (RHS_FULL, A_DDQ, A_MODE, A_SAT, A_SDD, JS_CG, JS_SD, JS_SQ, JS_SR, JS_DVD, JS_DVQ, JS_DVS, JS_DVSD, JS_G, JS_GR, JS_R,
                                      JS_SDD, JS_TMP, JS_UB, JS_XD, JS_XQ, K_DELTA, K_EPS, K_NOMINAL, K_NU, K_P_B,
                                      K_P_NU, K_P_PHI, LW_D0, LW_D2SC, LW_DL, LW_DLD, LW_DSC, LW_E0, LW_EL, LW_LD,
                                      N_AUX, N_X, W_C, W_DDQ, W_JS, W_L, W_LAW, W_N, W_P, W_PHI, W_QD, W_SIG, W_SIZE,
                                      W_V, W_Z, X_SD, rhs)
from copwalk.core.jit import inline_kernel, kernel, nrt_free_jit


@inline_kernel
def dsig(x, sval, a, inv_d2, dpow):
    """d sig(x)/dx from sval = sig(x) = x (x^2 + delta^2)^c, c = (a - 1) / 2, without pow() or the
    series: sig' = (x^2 + delta^2)^c (1 + a u) / (1 + u) = sval (1 + a u) / (x (1 + u)), u = x^2 / delta^2
    (the derivative of whichever evaluation sig used, to round-off); delta^(a - 1) = dpow at u < 1e-17,
    where (1 + u)^c and (1 + a u) / (1 + u) are 1 to round-off (and x may be 0)."""
    u = x * x * inv_d2
    if u < 1e-17:
        return dpow
    return sval * (1.0 + a * u) / (x * (1.0 + u))


@nrt_free_jit
def rhs_jacobian(x, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads, law):
    """Exact Jacobian of the closed loop at x, to be called right after ``rhs(x, ..., w, full, mode)`` at
    the same x, ``mode`` and arrays (it reads what rhs left in ``w`` and ``aux``); returns a status code
    (SINGULAR on a zero denominator of the law, else COMPLETED).

    jac (6 x 12): rows 0-4 d ddq / d(q, dq, s, sdot), row 5 d sddot / d(q, dq, s, sdot) (the other
    rows of the state's Jacobian are [0 I 0 0] and [0 0 0 1]; W is left out). grads (3 x 12): law 2's
    gradients of its target sddot^d (28), u1 and u2 (30), whatever the mode (zeros for law 1). The
    row of sddot is the formula of the branch in use: law 1's (22), law 2's target, u1 or u2 for
    MODE_FREE, MODE_HEEL, MODE_TOE, and for MODE_NATURAL the branch aux[A_MODE] reports.

    d ddq_cmd = q' d sddot + dv (+ q'' sddot ds); nominal plant: d ddq = d ddq_cmd; else
    d ddq = M_p^-1 (M_c d ddq_cmd + d(M_c) ddq_cmd + d h_c - d(M_p) ddq - d h_p), with the Cholesky
    factor of M_p that rhs left in w. A torque saturated at the actuator limit (aux[A_SAT]) is constant:
    its row of d Gamma is zero, so d ddq = M_p^-1 (S d Gamma - d(M_p) ddq - d h_p), S the unsaturated
    joints (exact away from the onset of saturation, where the field is continuous but not smooth).
    """
    sd = x[X_SD]
    eps = ctrl[K_EPS]
    d2 = ctrl[K_DELTA] * ctrl[K_DELTA]
    inv_eps = 1.0 / eps
    inv_eps2 = inv_eps * inv_eps
    nu = ctrl[K_NU]
    inv_2mnu = 1.0 / (2.0 - nu)
    inv_d2 = 1.0 / d2
    a_b = 2.0 - nu  # the exponents of the three powers
    a_phi = nu * inv_2mnu
    js = W_JS
    # v of (20), joint by joint: psi_i depends on e_i and z_i = eps (dq_i - q'_i sdot) only
    for i in range(5):
        z = w[W_Z + i]
        dsb = dsig(z, w[W_SIG + i], a_b, inv_d2, ctrl[K_P_B])
        dsn = dsig(z, w[W_SIG + 5 + i], nu, inv_d2, ctrl[K_P_NU])
        dsp = dsig(w[W_PHI + i], w[W_SIG + 10 + i], a_phi, inv_d2, ctrl[K_P_PHI])
        pe = -dsp  # d psi / d e
        pz = -dsn - dsp * dsb * inv_2mnu  # d psi / d z
        q1 = w[W_QD + PT_D1 + i]
        q2 = w[W_QD + PT_D2 + i]
        w[js + JS_DVQ + i] = pe * inv_eps2
        w[js + JS_DVD + i] = pz * inv_eps
        w[js + JS_DVS + i] = w[W_QD + PT_D3 + i] * sd * sd - (pe * q1 + pz * eps * q2 * sd) * inv_eps2
        w[js + JS_DVSD + i] = 2.0 * q2 * sd - pz * q1 * inv_eps
    # gradients of d0 = N0 q', dl = Nl q', e0 = N0 v + h0, el = Nl v + hl (rows of 12)
    cop_gradients_into(pc, w, np.int64(W_C), w, W_QD + PT_D1, w, np.int64(W_V), w, js + JS_CG, w, js + JS_TMP)
    g = js + JS_G
    cg = js + JS_CG
    n0q2 = 0.0
    nlq2 = 0.0
    e0s = 0.0
    e0sd = 0.0
    els = 0.0
    elsd = 0.0
    for k in range(5):
        n0 = w[W_N + k]
        nl = w[W_N + 5 + k]
        q2 = w[W_QD + PT_D2 + k]
        dvq = w[js + JS_DVQ + k]
        dvd = w[js + JS_DVD + k]
        w[g + k] = w[cg + CG_D0 + k]
        w[g + 5 + k] = 0.0
        w[g + 12 + k] = w[cg + CG_DL + k]
        w[g + 17 + k] = 0.0
        w[g + 24 + k] = w[cg + CG_E0Q + k] + n0 * dvq
        w[g + 29 + k] = w[cg + CG_E0D + k] + n0 * dvd
        w[g + 36 + k] = w[cg + CG_ELQ + k] + nl * dvq
        w[g + 41 + k] = w[cg + CG_ELD + k] + nl * dvd
        n0q2 += n0 * q2
        nlq2 += nl * q2
        e0s += n0 * w[js + JS_DVS + k]
        e0sd += n0 * w[js + JS_DVSD + k]
        els += nl * w[js + JS_DVS + k]
        elsd += nl * w[js + JS_DVSD + k]
    w[g + 10] = n0q2
    w[g + 11] = 0.0
    w[g + 22] = nlq2
    w[g + 23] = 0.0
    w[g + 34] = e0s
    w[g + 35] = e0sd
    w[g + 46] = els
    w[g + 47] = elsd
    # the law
    code = status.COMPLETED
    d0 = w[W_LAW + LW_D0]
    dl = w[W_LAW + LW_DL]
    e0 = w[W_LAW + LW_E0]
    el = w[W_LAW + LW_EL]
    gs = js + JS_SDD
    gr = js + JS_GR
    for k in range(36):
        w[gr + k] = 0.0
    for k in range(12):
        w[gs + k] = 0.0
    m = int(aux[A_MODE]) if mode == MODE_NATURAL else mode
    if not law_gradient(lp, law, sd, d0, dl, e0, el, w[W_LAW + LW_LD], w[W_LAW + LW_DLD],
                        w[W_LAW + LW_DSC], w[W_LAW + LW_D2SC], pc[P_LMIN], pc[P_LMAX], m, w, g, gs, gr):
        code = status.SINGULAR
    for row in range(3):
        for k in range(12):
            grads[row, k] = w[gr + 12 * row + k]
    sdd = aux[A_SDD]
    for k in range(12):
        jac[5, k] = w[gs + k]
    sat = int(aux[A_SAT])
    if ctrl[K_NOMINAL] == 1.0 and sat == 0:  # ddq = the commanded q' sddot + v
        for i in range(5):
            q1 = w[W_QD + PT_D1 + i]
            for k in range(12):
                jac[i, k] = q1 * w[gs + k]
            jac[i, i] += w[js + JS_DVQ + i]
            jac[i, 5 + i] += w[js + JS_DVD + i]
            jac[i, 10] += w[js + JS_DVS + i] + w[W_QD + PT_D2 + i] * sdd
            jac[i, 11] += w[js + JS_DVSD + i]
        return code
    # the plant: M_p d ddq = M_c d ddq_cmd + d(M_c ddq_cmd + h_c - M_p ddq - h_p)
    ub = js + JS_UB
    link_rates_into(w, W_DDQ, w, ub)
    link_rates_into(aux, A_DDQ, w, ub + 5)
    gamma_difference_b_into(pc, w, W_C, ub, pp, W_P, ub + 5, w, js + JS_XQ, w, js + JS_XD)
    r = js + JS_R
    t_congruence_into(w, js + JS_XQ, w, js + JS_TMP, w, r, 12)
    t_congruence_into(w, js + JS_XD, w, js + JS_TMP, w, r + 5, 12)
    # M_c d ddq_cmd = (M_c q') (d sddot)^T + M_c (the sparse part of dv, and q'' sddot ds)
    if sat != 0:  # the saturated rows lose d Gamma = d(M_c ddq_cmd + h_c) (the M_c d ddq_cmd part below)
        for k in range(25):
            w[js + JS_SQ + k] = 0.0
            w[js + JS_SD + k] = 0.0
        gamma_jacobian_b_into(pc, w, np.int64(W_C), w, ub, 1.0, w, js + JS_SQ, w, js + JS_SD)
        t_congruence_into(w, js + JS_SQ, w, js + JS_TMP, w, js + JS_SR, 12)
        t_congruence_into(w, js + JS_SD, w, js + JS_TMP, w, js + JS_SR + 5, 12)
    mc = W_C + TB_M
    for i in range(5):
        if (sat >> i) & 1:
            for j in range(10):
                w[r + 12 * i + j] -= w[js + JS_SR + 12 * i + j]
            w[r + 12 * i + 10] = 0.0
            w[r + 12 * i + 11] = 0.0
            continue
        mq = 0.0
        ms = 0.0
        msd = 0.0
        for k in range(5):
            mik = w[mc + 5 * i + k]
            mq += mik * w[W_QD + PT_D1 + k]
            ms += mik * (w[js + JS_DVS + k] + w[W_QD + PT_D2 + k] * sdd)
            msd += mik * w[js + JS_DVSD + k]
            w[r + 12 * i + k] += mik * w[js + JS_DVQ + k]
            w[r + 12 * i + 5 + k] += mik * w[js + JS_DVD + k]
        w[r + 12 * i + 10] = ms
        w[r + 12 * i + 11] = msd
        for j in range(12):
            w[r + 12 * i + j] += mq * w[gs + j]
    # M_p = L L^T (the factor rhs left at W_L), column by column in registers
    lo = W_L
    i0 = 1.0 / w[lo]
    i1 = 1.0 / w[lo + 6]
    i2 = 1.0 / w[lo + 12]
    i3 = 1.0 / w[lo + 18]
    i4 = 1.0 / w[lo + 24]
    l10 = w[lo + 5]
    l20 = w[lo + 10]
    l21 = w[lo + 11]
    l30 = w[lo + 15]
    l31 = w[lo + 16]
    l32 = w[lo + 17]
    l40 = w[lo + 20]
    l41 = w[lo + 21]
    l42 = w[lo + 22]
    l43 = w[lo + 23]
    for j in range(12):
        y0 = w[r + j] * i0
        y1 = (w[r + 12 + j] - l10 * y0) * i1
        y2 = (w[r + 24 + j] - l20 * y0 - l21 * y1) * i2
        y3 = (w[r + 36 + j] - l30 * y0 - l31 * y1 - l32 * y2) * i3
        y4 = (w[r + 48 + j] - l40 * y0 - l41 * y1 - l42 * y2 - l43 * y3) * i4
        y4 = y4 * i4
        y3 = (y3 - l43 * y4) * i3
        y2 = (y2 - l32 * y3 - l42 * y4) * i2
        y1 = (y1 - l21 * y2 - l31 * y3 - l41 * y4) * i1
        jac[0, j] = (y0 - l10 * y1 - l20 * y2 - l30 * y3 - l40 * y4) * i0
        jac[1, j] = y1
        jac[2, j] = y2
        jac[3, j] = y3
        jac[4, j] = y4
    return code


def closed_loop_jacobian(x, pc, pp, coeffs, cop, lp, ctrl, mode):
    """(jac (6, 12), grads (3, 12), code) of :func:`rhs_jacobian` at one state, allocating: for tests
    and Python callers."""
    return _closed_loop_jacobian(x, pc, pp, coeffs, cop, lp, ctrl, mode, tag_of(lp))


@kernel
def _closed_loop_jacobian(x, pc, pp, coeffs, cop, lp, ctrl, mode, law):
    dx = np.empty(N_X)
    aux = np.empty(N_AUX)
    w = np.zeros(W_SIZE)
    jac = np.empty((6, 12))
    grads = np.empty((3, 12))
    code = rhs(x, dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, law)
    c2 = rhs_jacobian(x, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads, law)
    return jac, grads, code if code != status.COMPLETED else c2


