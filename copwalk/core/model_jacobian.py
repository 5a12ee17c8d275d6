"""Exact derivatives of the closed-form model terms (copwalk.core.biped) with respect to q and dq.

In absolute link angles b = T q + c, db = T dq (copwalk.core.biped), with t_jk = C_jk sin(b_j - b_k)
(antisymmetric) and Mb_jk = C_jk cos(b_j - b_k):

    (Mb u)_j = sum_k Mb_jk u_k          d/db_m = t_jm u_m (m != j),  -sum_k t_jk u_k (m = j)
    hb_j = -g mu_j sin b_j + sum_k t_jk db_k^2
                                        d/db_m = -Mb_jm db_m^2 (m != j),
                                                 -g mu_j cos b_j + sum_k Mb_jk db_k^2 (m = j)
                                        d/d db_m = 2 t_jm db_m

and, since M u = T^T Mb T u + rotor u and h = T^T hb, every joint-space derivative is T^T (.) T of
these (T^T (.) for a gradient); the rotor inertias are constant and drop out. The CoP coefficients of
eq. (11) are N0 = row 4 of M + m h_p df_x/dq, Nl = m df_z/dq, h0 = h_4 + m h_p quad_x,
hl = m quad_z + m g; row 4 of T^T is all ones, so their gradients are column sums in b.

Each kernel reads a model block ``w[o:o + TB_SIZE]`` left by :func:`copwalk.core.biped.model_terms`
(sines, cosines, db and Mb of its scratch part) and writes into a flat buffer at an offset; nothing
allocates, and :func:`model_jacobian` is the allocating wrapper for tests.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.biped import (P_C, P_G, P_HP, P_MU, TB_CB, TB_DB, TB_MB, TB_SB, TB_SIZE, link_rates_into,
                                model_terms, transpose_t_into)
from copwalk.core.jit import inline_kernel, kernel, nrt_free_jit



# ---- cop_gradients_into output: six q-space gradients (5 each) -------------------------------------
CG_D0 = 0  # d(N0 . u)/dq
CG_DL = 5  # d(Nl . u)/dq
CG_E0Q = 10  # d(N0 . v + h0)/dq
CG_ELQ = 15  # d(Nl . v + hl)/dq
CG_E0D = 20  # d h0 / d dq
CG_ELD = 25  # d hl / d dq
CG_SIZE = 30


@inline_kernel
def _tt_inplace(a, o):
    """a[o:o + 5] = T^T a[o:o + 5]."""
    v0 = a[o]
    v1 = a[o + 1]
    v2 = a[o + 2]
    v3 = a[o + 3]
    v4 = a[o + 4]
    a[o] = -(v1 + v2 + v3 + v4)
    a[o + 1] = -(v2 + v3 + v4)
    a[o + 2] = v4
    a[o + 3] = v3 + v4
    a[o + 4] = v0 + v1 + v2 + v3 + v4


@nrt_free_jit
def cop_gradients_into(p, w, o, u, uo, v, vo, out, oo, tmp, to):
    """Gradients of the scalars of eq. (11) along fixed joint-space vectors u = u[uo:uo + 5] (q', for
    N0 q' and Nl q') and v = v[vo:vo + 5] (v of eq. 20, for N0 v + h0 and Nl v + hl), with the model
    block ``w[o:]`` of parameters ``p``, into ``out[oo:oo + CG_SIZE]`` (``CG_*``); ``tmp[to:to + 10]``
    is scratch."""
    sb = o + TB_SB
    cb = o + TB_CB
    db = o + TB_DB
    mb = o + TB_MB
    ub = to
    vb = to + 5
    link_rates_into(u, uo, tmp, ub)  # T u
    link_rates_into(v, vo, tmp, vb)
    hp = p[P_HP]
    g = p[P_G]
    for m in range(5):
        out[oo + CG_D0 + m] = 0.0  # accumulates -sum_k t_mk (ub_m + ub_k)
        out[oo + CG_E0Q + m] = 0.0  # -sum_k t_mk (vb_m + vb_k) + sum_k Mb_mk (db_k^2 - db_m^2)
        out[oo + CG_E0D + m] = 0.0  # -sum_k t_mk
    for j in range(5):
        sj = w[sb + j]
        cj = w[cb + j]
        dj2 = w[db + j] * w[db + j]
        for k in range(j + 1, 5):
            t = p[P_C + 5 * j + k] * (sj * w[cb + k] - cj * w[sb + k])
            mjk = w[mb + 5 * j + k]
            dk2 = w[db + k] * w[db + k]
            su = tmp[ub + j] + tmp[ub + k]
            sv = tmp[vb + j] + tmp[vb + k]
            out[oo + CG_D0 + j] -= t * su
            out[oo + CG_D0 + k] += t * su
            out[oo + CG_E0Q + j] += mjk * (dk2 - dj2) - t * sv
            out[oo + CG_E0Q + k] += mjk * (dj2 - dk2) + t * sv
            out[oo + CG_E0D + j] -= t
            out[oo + CG_E0D + k] += t
    for m in range(5):
        mu = p[P_MU + m]
        sm = w[sb + m]
        cm = w[cb + m]
        dbm = w[db + m]
        musm = mu * sm
        mucm = mu * cm
        out[oo + CG_D0 + m] -= hp * musm * tmp[ub + m]
        out[oo + CG_DL + m] = -mucm * tmp[ub + m]
        out[oo + CG_E0Q + m] -= hp * musm * tmp[vb + m] + g * mucm + hp * mucm * dbm * dbm
        out[oo + CG_ELQ + m] = -mucm * tmp[vb + m] + musm * dbm * dbm
        out[oo + CG_E0D + m] = 2.0 * dbm * (out[oo + CG_E0D + m] - hp * musm)
        out[oo + CG_ELD + m] = -2.0 * mucm * dbm
    for r in range(6):
        _tt_inplace(out, oo + 5 * r)


@nrt_free_jit
def gamma_jacobian_b_into(p, w, o, u, uo, scale, X, xo, XD, xdo):
    """Accumulate ``scale`` d(Mb u + hb)/db into X[xo:xo + 25] and ``scale`` d hb/d db into
    XD[xdo:xdo + 25] (b-space, row major), for a fixed b-space vector u = u[uo:uo + 5] (T ddq), with
    the model block ``w[o:]`` of parameters ``p``. Joint space: d(M ddq + h)/dq = T^T X T (rotors are
    constant), dh/d dq = T^T XD T (:func:`t_congruence_into`)."""
    sb = o + TB_SB
    cb = o + TB_CB
    db = o + TB_DB
    mb = o + TB_MB
    g = p[P_G]
    for j in range(5):
        sj = w[sb + j]
        cj = w[cb + j]
        dbj = w[db + j]
        dj2 = dbj * dbj
        dsum = 0.0
        for k in range(j + 1, 5):
            t = p[P_C + 5 * j + k] * (sj * w[cb + k] - cj * w[sb + k])
            mjk = w[mb + 5 * j + k]
            dbk = w[db + k]
            dk2 = dbk * dbk
            X[xo + 5 * j + k] += scale * (t * u[uo + k] - mjk * dk2)
            X[xo + 5 * k + j] -= scale * (t * u[uo + j] + mjk * dj2)
            dsum += mjk * dk2 - t * u[uo + k]
            X[xo + 6 * k] += scale * (mjk * dj2 + t * u[uo + j])
            XD[xdo + 5 * j + k] += scale * 2.0 * t * dbk
            XD[xdo + 5 * k + j] -= scale * 2.0 * t * dbj
        X[xo + 6 * j] += scale * (dsum - g * p[P_MU + j] * cj)


@nrt_free_jit
def gamma_difference_b_into(pc, w, oc, uc, pp, op, up, X, xo, XD, xdo):
    """:func:`gamma_jacobian_b_into` of the controller's model (parameters pc, block w[oc:], b-space
    vector w[uc:uc + 5]) minus that of the plant (pp, w[op:], w[up:up + 5]) in one pass, written (not
    accumulated) into X[xo:xo + 25] and XD[xdo:xdo + 25]: d(Gamma - M_p ddq - h_p)/db with
    Gamma = M_c ddq_cmd + h_c, and d(h_c - h_p)/d db (both blocks hold the same b and db)."""
    sb = oc + TB_SB
    cb = oc + TB_CB
    db = oc + TB_DB
    mc = oc + TB_MB
    mp = op + TB_MB
    g = pc[P_G]
    for j in range(5):
        X[xo + 6 * j] = -g * (pc[P_MU + j] - pp[P_MU + j]) * w[cb + j]
        XD[xdo + 6 * j] = 0.0
    for j in range(5):
        sj = w[sb + j]
        cj = w[cb + j]
        dbj = w[db + j]
        dj2 = dbj * dbj
        ucj = w[uc + j]
        upj = w[up + j]
        dsum = 0.0
        for k in range(j + 1, 5):
            sin_jk = sj * w[cb + k] - cj * w[sb + k]
            tc = pc[P_C + 5 * j + k] * sin_jk
            tp = pp[P_C + 5 * j + k] * sin_jk
            dm = w[mc + 5 * j + k] - w[mp + 5 * j + k]
            dbk = w[db + k]
            dk2 = dbk * dbk
            guk = tc * w[uc + k] - tp * w[up + k]
            guj = tc * ucj - tp * upj
            X[xo + 5 * j + k] = guk - dm * dk2
            X[xo + 5 * k + j] = -guj - dm * dj2
            dsum += dm * dk2 - guk
            X[xo + 6 * k] += dm * dj2 + guj
            dt2 = 2.0 * (tc - tp)
            XD[xdo + 5 * j + k] = dt2 * dbk
            XD[xdo + 5 * k + j] = -dt2 * dbj
        X[xo + 6 * j] += dsum


@nrt_free_jit
def t_congruence_into(X, xo, tmp, to, out, oo, stride):
    """out = T^T X T for the b-space 5 x 5 X[xo:xo + 25] (row major), row i of the result at
    out[oo + stride * i:oo + stride * i + 5]; tmp[to:to + 25] is scratch (X T)."""
    for i in range(5):  # row i of X T is T^T (row i of X)
        transpose_t_into(X, xo + 5 * i, tmp, to + 5 * i, 1.0)
    for k in range(5):  # column k of T^T (X T)
        c0 = tmp[to + k]
        c1 = tmp[to + 5 + k]
        c2 = tmp[to + 10 + k]
        c3 = tmp[to + 15 + k]
        c4 = tmp[to + 20 + k]
        out[oo + 4 * stride + k] = c0 + c1 + c2 + c3 + c4
        out[oo + 3 * stride + k] = c3 + c4
        out[oo + 2 * stride + k] = c4
        r1 = -(c2 + c3 + c4)
        out[oo + stride + k] = r1
        out[oo + k] = r1 - c1


@kernel
def model_jacobian(p, q, dq, ddq, u, v):
    """Allocating wrapper, for tests: (d(M ddq + h)/dq, dh/d dq, the CoP gradients (6, 5) of
    :func:`cop_gradients_into`) at (q, dq), each joint-space (rows: the output component)."""
    x = np.empty(10)
    for i in range(5):
        x[i] = q[i]
        x[5 + i] = dq[i]
    w = np.empty(TB_SIZE)
    model_terms(p, x, 0, w, 0)
    tmp = np.empty(35)
    link_rates_into(ddq, 0, tmp, 0)
    X = np.zeros(25)
    XD = np.zeros(25)
    gamma_jacobian_b_into(p, w, np.int64(0), tmp, np.int64(0), 1.0, X, np.int64(0), XD, np.int64(0))
    dq_jac = np.empty(25)
    ddq_jac = np.empty(25)
    t_congruence_into(X, 0, tmp, 10, dq_jac, 0, 5)
    t_congruence_into(XD, 0, tmp, 10, ddq_jac, 0, 5)
    cg = np.empty(CG_SIZE)
    cop_gradients_into(p, w, np.int64(0), u, np.int64(0), v, np.int64(0), cg, np.int64(0), tmp, np.int64(0))
    return dq_jac.reshape(5, 5), ddq_jac.reshape(5, 5), cg.reshape(6, 5)
