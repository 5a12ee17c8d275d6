"""The post-impact correction (:mod:`copwalk.core.correction`) in the hybrid loop and its tangents.

A run works on its own copy of the control vector (:func:`run_ctrl`): a step's coefficients b are
written into it when the step starts (:func:`start`), and, for tangent column j, their first-order
change db_j = (db/dx0) dx0_j at ``K_SIZE + N_B j`` (the coefficients are constant states of the step,
so their tangents are too). The variational field then gains (df/db) db_j on each column
(:func:`add_field_tangents`): the monodromy and the gait sensitivity carry the correction's dependence
on the post-impact state, which zeroes the transverse errors at every impact.

(df/db) db is exact: b enters the closed loop only through the reference point r, r', r'' (the basis
of :func:`copwalk.core.correction.basis_into` times db), and

    dv_i   = sdot^2 dr''_i - (dpsi/de_i / eps^2) dr_i - (dpsi/dz_i / eps) sdot dr'_i     (v of eq. 20)
    dd0 = N0 . dr',  ddl = Nl . dr',  de0 = N0 . dv,  del = Nl . dv                     (eq. 11)
    dsddot = the law's d sddot / d(d0, dl, e0, el) (copwalk.core.cl_laws.law_gradient: the law's cl_gradient hook) applied to them
    d ddq_cmd = dr' sddot + r' dsddot + dv,  M_p d ddq = S M_c d ddq_cmd                 (eq. 23, 2)

S the unsaturated joints; the factors dpsi/de, dpsi/dz are those rhs_jacobian left at JS_DVQ, JS_DVD.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.biped import P_LMAX, P_LMIN, TB_M
from copwalk.core.closed_loop import (A_MODE, A_SAT, A_SDD, JS_DVD, JS_DVQ, JS_G, JS_GR, JS_R, JS_SDD, K_CORR,
                                      K_NOMINAL, K_SIZE, LW_D0, LW_DL, LW_E0, LW_EL, LW_LD, N_X, W_C, W_CB, W_JS,
                                      W_LAW, W_N, W_P, W_QD, X_DQ, X_Q, X_S, X_SD)
from copwalk.core.correction import C_BLEND, C_ON, N_B, N_BERN, set_coefficients
from copwalk.core.jit import inline_kernel, kernel
from copwalk.core.cl_laws import law_gradient
from copwalk.core.laws import MODE_NATURAL
from copwalk.core.linalg import spd_solve_into
from copwalk.core.path import PT_D1, PT_SIZE, path_into

# the tangent columns' layout of copwalk.core.variational (which calls this module, so cannot be imported
# here; tests/core/test_correction.py checks they agree)
N_V = 12
V_Q = 0
V_DQ = 5
V_SD = 11

# scratch of add_field_tangents inside rhs_jacobian's (free once it has returned; JS_DVQ, JS_DVD are read)
_DR = W_JS + JS_R  # dr, dr', dr'' (15)
_DV = _DR + 15  # dv (5)
_DC = _DV + 5  # d ddq_cmd (5)
_RB = _DC + 5  # right-hand side of the plant's solve (5)
_DX = _RB + 5  # d ddq (5)
_L = _DX + 5  # Cholesky scratch (25)


@kernel
def run_ctrl(ctrl, ncol):
    """The run's control vector: a copy, with room for the coefficients' tangents of ``ncol`` columns."""
    out = np.zeros(K_SIZE + N_B * ncol)
    for i in range(K_SIZE):
        out[i] = ctrl[i]
    return out


@kernel
def start(ctrl, coeffs, y, ncol):
    """A step starts at y: its correction from y if it starts at s = 0 (b and, per tangent column, db),
    none if it starts mid-step (a run begun on a mid-step section). A no-op without the correction."""
    if ctrl[K_CORR + C_ON] == 0.0:
        return
    kb = K_CORR
    on_section = y[X_S] == 0.0
    if not on_section:
        for k in range(N_B):
            ctrl[kb + 2 + k] = 0.0
        for k in range(N_B * ncol):
            ctrl[K_SIZE + k] = 0.0
        return
    pt = np.empty(PT_SIZE)
    path_into(coeffs, 0.0, pt, 0)
    sd = y[X_SD]
    set_coefficients(ctrl, kb, y[X_Q:X_Q + 5], y[X_DQ:X_DQ + 5], sd, pt[0:5], pt[PT_D1:PT_D1 + 5])
    sc = ctrl[kb + C_BLEND]
    for j in range(ncol):
        o = N_X + N_V * j
        dsd = y[o + V_SD]
        for i in range(5):
            de0 = y[o + V_Q + i]
            de1 = y[o + V_DQ + i] / sd - y[X_DQ + i] * dsd / (sd * sd)
            t = K_SIZE + N_B * j + N_BERN * i
            ctrl[t] = de0
            ctrl[t + 1] = de0 + 0.25 * sc * de1
            for k in range(2, N_BERN):
                ctrl[t + k] = 0.0


@kernel
def clear_columns(ctrl, first, count, ncol):
    """Columns ``first`` .. ``first + count - 1`` restart mid-step (a push's unit responses): no db."""
    if ctrl[K_CORR + C_ON] == 0.0:
        return
    for j in range(first, min(first + count, ncol)):
        for k in range(N_B):
            ctrl[K_SIZE + N_B * j + k] = 0.0


@inline_kernel
def _law_sensitivities(aux, pc, lp, w, mode, sd, law):
    """The law's d sddot / d(d0, dl, e0, el) at the state of the last rhs (its d0, dl, e0, el in w): unit
    rows of d0, dl, e0, el on columns 0..3 into the law's gradient hook; a law with branches leaves its
    target's, u1's and u2's on the same columns at w[W_JS + JS_GR:+ 36] (rows of 12). Returns (ok,
    d sddot / d(d0, dl, e0, el))."""
    g = W_JS + JS_G
    gs = W_JS + JS_SDD
    gr = W_JS + JS_GR
    for k in range(48):
        w[g + k] = 0.0
    for k in range(12):
        w[gs + k] = 0.0
    for k in range(36):
        w[gr + k] = 0.0
    w[g] = 1.0
    w[g + 13] = 1.0
    w[g + 26] = 1.0
    w[g + 39] = 1.0
    m = int(aux[A_MODE]) if mode == MODE_NATURAL else mode
    ok = law_gradient(lp, law, sd, w[W_LAW + LW_D0], w[W_LAW + LW_DL], w[W_LAW + LW_E0],
                      w[W_LAW + LW_EL], w[W_LAW + LW_LD], 0.0, 0.0, 0.0, pc[P_LMIN], pc[P_LMAX], m, w, g, gs, gr)
    return ok, w[gs], w[gs + 1], w[gs + 2], w[gs + 3]


@inline_kernel
def _reference_change(ctrl, t, w, sd):
    """Column db at ctrl[t:t + N_B]: dr, dr', dr'' into w[_DR:+15], dv into w[_DV:+5]; returns (dd0, ddl,
    de0, del) (module docstring)."""
    for d in range(3):
        for i in range(5):
            acc = 0.0
            for k in range(N_BERN):
                acc += ctrl[t + N_BERN * i + k] * w[W_CB + N_BERN * d + k]
            w[_DR + 5 * d + i] = acc
    dd0 = 0.0
    ddl = 0.0
    de0 = 0.0
    del_ = 0.0
    for i in range(5):
        dv = (sd * sd * w[_DR + 10 + i] - w[W_JS + JS_DVQ + i] * w[_DR + i]
              - w[W_JS + JS_DVD + i] * sd * w[_DR + 5 + i])
        w[_DV + i] = dv
        n0 = w[W_N + i]
        nl = w[W_N + 5 + i]
        dd0 += n0 * w[_DR + 5 + i]
        ddl += nl * w[_DR + 5 + i]
        de0 += n0 * dv
        del_ += nl * dv
    return dd0, ddl, de0, del_


@inline_kernel
def _has_db(ctrl, t):
    for k in range(N_B):
        if ctrl[t + k] != 0.0:
            return True
    return False


@kernel
def add_field_tangents(y, dy, aux, pc, lp, ctrl, w, mode, ncol, law):
    """dy of each tangent column += (df/db) db_j, right after rhs and rhs_jacobian at y (module docstring).
    Returns False where the law's gradient is singular."""
    if ctrl[K_CORR + C_ON] == 0.0 or ncol == 0:
        return True
    if y[X_S] >= ctrl[K_CORR + C_BLEND]:
        return True
    sd = y[X_SD]
    sdd = aux[A_SDD]
    ok, s_d0, s_dl, s_e0, s_el = _law_sensitivities(aux, pc, lp, w, mode, sd, law)
    sat = int(aux[A_SAT])
    plant = not (ctrl[K_NOMINAL] == 1.0 and sat == 0)
    for j in range(ncol):
        t = K_SIZE + N_B * j
        if not _has_db(ctrl, t):
            continue
        dd0, ddl, de0, del_ = _reference_change(ctrl, t, w, sd)
        dsdd = s_d0 * dd0 + s_dl * ddl + s_e0 * de0 + s_el * del_
        for i in range(5):
            w[_DC + i] = w[_DR + 5 + i] * sdd + w[W_QD + PT_D1 + i] * dsdd + w[_DV + i]
        o = N_X + N_V * j
        if plant:
            for i in range(5):
                acc = 0.0
                if not (sat >> i) & 1:
                    for k in range(5):
                        acc += w[W_C + TB_M + 5 * i + k] * w[_DC + k]
                w[_RB + i] = acc
            spd_solve_into(5, w, W_P + TB_M, w, np.int64(_RB), w, np.int64(_DX), w, np.int64(_L))
            for i in range(5):
                dy[o + V_DQ + i] += w[_DX + i]
        else:
            for i in range(5):
                dy[o + V_DQ + i] += w[_DC + i]
        dy[o + V_SD] += dsdd
    return ok


@kernel
def switch_guard_tangents(y, aux, pc, lp, ctrl, w, mode, ncol, law, out):
    """out[j] = (dg/db) db_j, the correction's part of the change of law 2's switch guard
    g = sddot^d - (u1 + u2) / 2 (copwalk.core.resets.switch_saltation) along tangent column j, right after
    the field at the switch y (its scratch in w): the saltation's grad(g) . dx_j leaves out that b, a
    constant state of the step, moves the guard too. The target (28) depends on s and sdot only; u1, u2
    (30) on d0, dl, e0, el, whose change with db is :func:`_reference_change`'s. Zeros without the
    correction, past s_c, or on a column without db."""
    for j in range(ncol):
        out[j] = 0.0
    if ctrl[K_CORR + C_ON] == 0.0 or ncol == 0 or y[X_S] >= ctrl[K_CORR + C_BLEND]:
        return
    sd = y[X_SD]
    ok, _, _, _, _ = _law_sensitivities(aux, pc, lp, w, mode, sd, law)
    if not ok:
        return
    gr = W_JS + JS_GR
    for j in range(ncol):
        t = K_SIZE + N_B * j
        if not _has_db(ctrl, t):
            continue
        dd0, ddl, de0, del_ = _reference_change(ctrl, t, w, sd)
        out[j] = ((w[gr] - 0.5 * (w[gr + 12] + w[gr + 24])) * dd0
                  + (w[gr + 1] - 0.5 * (w[gr + 13] + w[gr + 25])) * ddl
                  + (w[gr + 2] - 0.5 * (w[gr + 14] + w[gr + 26])) * de0
                  + (w[gr + 3] - 0.5 * (w[gr + 15] + w[gr + 27])) * del_)
