"""The reduced rough-ground map's landing as one compiled call per foothold height (copwalk.problem.rough).

What a height h fixes whatever sdot, from the swing sole's contact guard on the nominal path to the
corrected path's coefficients: the guard's first armed crossing from above on the post-section knots
and its root (:func:`brent`, scipy's ``brentq`` in the same arithmetic: the same iterates, the same
root, bit for bit, ``tests/problem/test_rough_batch.py``), what the touch-down is, the impact at sdot- = 1
(everything after it is linear in sdot-), its impulse's verdict, the correction's coefficients and the
swing foot's guard against the next (level) foothold on the corrected stretch and on the nominal one
after it. The zero-dynamics tables are built by the caller (:func:`copwalk.core.zd_table.build_table`).
"""

from __future__ import annotations

import numpy as np

from copwalk.core import status
from copwalk.core.biped import P_LEN, link_angles_into, link_rates_into, swing_height_at, swing_heights
from copwalk.core.closed_loop import K_IMPACT_H, K_SCUFF_S, N_AUX, N_X, X_DQ, X_Q, X_S, X_SD
from copwalk.core.footing import contact_guards, landing_at, soles_on_path, touchdown_at
from copwalk.core.jit import kernel
from copwalk.core.path import PT_D1, PT_Q, PT_SIZE, path_into
from copwalk.core.resets import impact_restart

# brent's verdicts (scipy's: converged; a NaN of the objective, a ValueError there; not converged in
# maxiter, a RuntimeError; no sign change, a ValueError)
B_CONVERGED = 0
B_NAN = 1
B_NOT_CONVERGED = 2
B_SIGN = 3

# a landing's verdict on its root (L_FLAG) beside the outcome codes
LD_CODE = 0
LD_S = 1
LD_RATIO = 2
LD_CODE2 = 3
LD_S2 = 4
LD_FLAG = 5  # brent's verdict on the last root found (B_*)
LD_FLAG_S = 6  # where it failed
LD_SIZE = 7

# m: what the swing sole's computed height may lack of the bound level_crossing proves on it (the computed
# height's own rounding, path_into's Horner sums, the cosines and the four-term sum, is below 1e-13 m)
GUARD_SLACK = 1e-9

# Bernstein B_0^4 = (1-x)^4, B_1^4 = 4 x (1-x)^3 in monomials of x (copwalk.problem.rough's)
_B0 = (1.0, -4.0, 6.0, -4.0, 1.0)
_B1 = (0.0, 4.0, -12.0, 12.0, -4.0)


@kernel
def guard_at(pc, coeffs, cop, cl_lp, ctrl, tag, x, ground, s1, aux1, g1):
    """The full-order contact guard at q^d(x) for the ground ``ground`` ahead (rough.RoughMap._guard):
    on level ground the swing height less the impact height, else the sole's guard; in the one-point
    scratch ``s1``, ``aux1``, ``g1``."""
    s1[0] = x
    if ground == 0.0:
        swing_heights(pc, coeffs, s1, g1)
        return g1[0] - ctrl[K_IMPACT_H]
    soles_on_path(pc, coeffs, s1, aux1)
    contact_guards(aux1, ctrl, ground, g1)
    return g1[0]


@kernel
def brent(pc, coeffs, cop, cl_lp, ctrl, tag, ground, xa, xb, xtol, rtol, maxiter):
    """The root of :func:`guard_at` in [xa, xb] by scipy's brentq (scipy/optimize/Zeros/brentq.c, its
    operations in its order): (root, verdict B_*)."""
    s1 = np.empty(1)
    aux1 = np.empty((1, N_AUX))
    g1 = np.empty(1)
    xpre = xa
    xcur = xb
    xblk = 0.0
    fblk = 0.0
    spre = 0.0
    scur = 0.0
    fpre = guard_at(pc, coeffs, cop, cl_lp, ctrl, tag, xpre, ground, s1, aux1, g1)
    if np.isnan(fpre):
        return xpre, B_NAN
    fcur = guard_at(pc, coeffs, cop, cl_lp, ctrl, tag, xcur, ground, s1, aux1, g1)
    if np.isnan(fcur):
        return xcur, B_NAN
    if fpre == 0.0:
        return xpre, B_CONVERGED
    if fcur == 0.0:
        return xcur, B_CONVERGED
    if np.signbit(fpre) == np.signbit(fcur):
        return 0.0, B_SIGN
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and np.signbit(fpre) != np.signbit(fcur):
            xblk = xpre
            fblk = fpre
            spre = xcur - xpre
            scur = spre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur, B_CONVERGED
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            lim = 3.0 * abs(sbis) - delta
            if 2.0 * abs(stry) < (abs(spre) if abs(spre) < lim else lim):  # a good short step
                spre = scur
                scur = stry
            else:  # bisect
                spre = sbis
                scur = sbis
        else:  # bisect
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        fcur = guard_at(pc, coeffs, cop, cl_lp, ctrl, tag, xcur, ground, s1, aux1, g1)
        if np.isnan(fcur):
            return xcur, B_NAN
    return xcur, B_NOT_CONVERGED


@kernel
def crossing(pc, coeffs, cop, cl_lp, ctrl, tag, s, g, ground, armed, xtol, rtol):
    """The first s where the guard values ``g`` at ``s`` cross from > 0 to <= 0 after having been > 0
    (``armed``: an earlier piece was above): (found, s there, armed after the piece, brent's verdict);
    on a sample when it is the piece's first or the guard is 0 there, else brent's root between two."""
    for i in range(s.shape[0]):
        above = g[i] > 0.0
        if armed and not above:
            if i == 0 or g[i] == 0.0:
                return True, s[i], armed, B_CONVERGED
            x, flag = brent(pc, coeffs, cop, cl_lp, ctrl, tag, ground, s[i - 1], s[i], xtol, rtol, 100)
            return True, x, armed, flag
        if above:
            armed = True
    return False, 0.0, armed, B_CONVERGED


@kernel
def poly_bound(a, s0, s1):
    """An upper bound of |sum_k a_k s^k| over [s0, s1]: the largest modulus of its Bernstein coefficients
    there (the polynomial is their convex combination)."""
    d = a.shape[0] - 1
    c = a.copy()
    for i in range(d):  # Taylor shift to s0 (repeated synthetic division)
        for k in range(d - 1, i - 1, -1):
            c[k] += s0 * c[k + 1]
    scale = 1.0
    for k in range(d + 1):  # to x = (s - s0) / (s1 - s0) in [0, 1]
        c[k] *= scale
        scale *= s1 - s0
    best = 0.0
    for i in range(d + 1):  # beta_i = sum_k C(i, k) / C(d, k) c_k
        beta = 0.0
        c_ik = 1.0
        c_dk = 1.0
        for k in range(i + 1):
            beta += c_ik / c_dk * c[k]
            c_ik = c_ik * (i - k) / (k + 1)
            c_dk = c_dk * (d - k) / (k + 1)
        best = max(best, abs(beta))
    return best


@kernel
def swing_bounds(pc, coeffs, s0, s1):
    """Upper bounds of |d/ds| and |d2/ds2| of the swing sole's height sum_j L_j cos b_j
    (:func:`copwalk.core.biped.swing_of_cosines`) on the path ``coeffs`` over [s0, s1]: sum_j L_j B1_j and
    sum_j L_j (B1_j^2 + B2_j), B1_j and B2_j the :func:`poly_bound` of the link direction's b_j' and b_j''
    (b = T q + c, :func:`copwalk.core.biped.link_angles_into`: polynomials in s)."""
    n = coeffs.shape[1]
    if n < 2:
        return 0.0, 0.0
    d = np.empty((5, n - 1))
    for i in range(5):
        for k in range(1, n):
            d[i, k - 1] = k * coeffs[i, k]
    db = np.empty(n - 1)
    ddb = np.empty(max(n - 2, 1))
    ddb[0] = 0.0
    rate = 0.0
    curv = 0.0
    for j in (0, 1, 3, 4):  # b_0 = q_4, b_1 = b_0 - q_0, b_3 = b_1 - q_1 + q_3, b_4 = b_3 + q_2 (+ constants)
        for k in range(n - 1):
            x = d[4, k]
            if j >= 1:
                x = x - d[0, k]
            if j >= 3:
                x = x - d[1, k] + d[3, k]
            if j == 4:
                x = x + d[2, k]
            db[k] = x
        for k in range(1, n - 1):
            ddb[k - 1] = k * db[k]
        b1 = poly_bound(db, s0, s1)
        length = abs(pc[P_LEN + j])
        rate += length * b1
        curv += length * (b1 * b1 + poly_bound(ddb, s0, s1))
    return rate, curv


@kernel
def level_crossing(pc, coeffs, cop, cl_lp, ctrl, tag, s, armed, rate, curv, xtol, rtol):
    """:func:`crossing` of the guard against level ground (the swing height less the impact height,
    :func:`guard_at` at ground 0) at the ascending samples ``s``, the guard evaluated only where its
    sign matters and is not proven: from a sample where the guard is g with slope g', the samples closer
    than t, where |g'| t + ``curv`` t^2 / 2 = |g| - GUARD_SLACK (Taylor's, with :func:`swing_bounds` over
    the samples; or |g| - GUARD_SLACK = ``rate`` t), have its sign, so after one above none of them is the
    first crossing (each would only arm), and before the guard is armed, after one at or below 0, none arms
    it. The same (found, s, armed, verdict) as :func:`crossing` on all the samples' values
    (tests/problem/test_rough_guard.py); GUARD_SLACK covers the computed heights' and slopes' rounding."""
    pt = np.empty(PT_SIZE)
    c = np.empty(5)
    b = np.empty(5)
    db = np.empty(5)
    n = s.shape[0]
    i = 0
    while i < n:
        g = swing_height_at(pc, coeffs, s[i], pt, c) - ctrl[K_IMPACT_H]
        above = g > 0.0
        if armed and not above:
            if i == 0 or g == 0.0:
                return True, s[i], armed, B_CONVERGED
            x, flag = brent(pc, coeffs, cop, cl_lp, ctrl, tag, 0.0, s[i - 1], s[i], xtol, rtol, 100)
            return True, x, armed, flag
        armed = armed or above
        r = abs(g) - GUARD_SLACK
        reach = r / rate
        if r > 0.0:
            link_angles_into(pt, PT_Q, b, 0)
            link_rates_into(pt, PT_D1, db, 0)
            slope = 0.0
            for j in (0, 1, 3, 4):  # |d/ds sum_j L_j cos b_j| <= sum_j L_j |sin b_j b_j'|
                slope += abs(pc[P_LEN + j]) * abs(np.sin(b[j]) * db[j])
            reach = max(reach, 2.0 * r / (slope + np.sqrt(slope * slope + 2.0 * curv * r)))
        s_e = s[i]
        i += 1
        while i < n and s[i] - s_e < reach:
            i += 1
    return False, 0.0, armed, B_CONVERGED


@kernel
def landing_kernel(pc, coeffs, cop, cl_lp, ctrl, tag, h, post_knots, post_soles, corr_knots, mid_s, mid_g, q_0,
                   d1_0, sc_pow, s_c, section, restart, missed_s, xtol, rtol, cc):
    """Everything of a foothold h but its tables, in ``out`` (LD_*) and the corrected path's coefficients
    ``cc`` (5, max(n, 5)): the outcome of the landing (status.COMPLETED, GUARD_MISSED, SCUFF, STUBBED,
    IMPOSSIBLE_IMPACT) at s*, the ratio sdot+ / sdot-, the second outcome (COMPLETED, SCUFF at s_end2, or
    FELL_BACK for a ratio <= 0). ``mid_s``, ``mid_g``: the knots and swing heights of the nominal path
    from s_c to the section (no rows: the section is s_c)."""
    out = np.full(LD_SIZE, np.nan)
    out[LD_CODE2] = 0.0
    out[LD_FLAG] = B_CONVERGED
    g = np.empty(post_knots.shape[0])
    contact_guards(post_soles, ctrl, h, g)
    found, s_star, _, flag = crossing(pc, coeffs, cop, cl_lp, ctrl, tag, post_knots, g, h, False, xtol, rtol)
    if flag != B_CONVERGED:
        out[LD_FLAG] = flag
        out[LD_FLAG_S] = s_star
        return out
    if not found:
        out[LD_CODE] = status.GUARD_MISSED
        out[LD_S] = missed_s
        return out
    out[LD_S] = s_star
    s1 = np.empty(1)
    s1[0] = s_star
    aux1 = np.empty((1, N_AUX))
    soles_on_path(pc, coeffs, s1, aux1)
    code = touchdown_at(aux1[0], ctrl, h)
    if code == status.IMPACT and s_star < ctrl[K_SCUFF_S]:  # the phase rule, off by default
        code = status.SCUFF
    if code != status.IMPACT:
        out[LD_CODE] = code
        return out
    pt = np.empty(PT_SIZE)
    path_into(coeffs, s_star, pt, 0)
    x = np.zeros(N_X)
    for k in range(5):
        x[X_Q + k] = pt[PT_Q + k]
        x[X_DQ + k] = pt[PT_D1 + k]  # at sdot- = 1: everything below is linear in sdot-
    x[X_S] = s_star
    x[X_SD] = 1.0
    x_plus, impulse, _, _, _ = impact_restart(pc, coeffs, x, restart)
    code = landing_at(impulse, ctrl)
    if code != status.IMPACT:
        out[LD_CODE] = code
        return out
    ratio = x_plus[X_SD]
    out[LD_CODE] = status.COMPLETED
    out[LD_RATIO] = ratio
    if not ratio > 0.0:
        out[LD_CODE2] = status.FELL_BACK
        out[LD_S2] = 0.0
        return out
    n = coeffs.shape[1]
    quarter = 0.25 * s_c
    for i in range(5):
        e0 = x_plus[X_Q + i] - q_0[i]
        e1 = x_plus[X_DQ + i] / ratio - d1_0[i]
        b1 = e0 + quarter * e1
        for k in range(cc.shape[1]):
            cc[i, k] = 0.0
        for k in range(n):
            cc[i, k] += coeffs[i, k]
        for k in range(5):
            cc[i, k] += (e0 * _B0[k] + b1 * _B1[k]) / sc_pow[k]
    # the next foothold is level with the new stance sole (the chain's next step: ground 0)
    rate, curv = swing_bounds(pc, cc, corr_knots[0], corr_knots[-1])
    found, s_x, armed, flag = level_crossing(pc, cc, cop, cl_lp, ctrl, tag, corr_knots, False, rate, curv, xtol,
                                             rtol)
    if not found and mid_s.shape[0] > 0:
        gm = np.empty(mid_s.shape[0])
        for i in range(gm.shape[0]):
            gm[i] = mid_g[i] - ctrl[K_IMPACT_H]
        found, s_x, armed, flag = crossing(pc, coeffs, cop, cl_lp, ctrl, tag, mid_s, gm, 0.0, armed, xtol, rtol)
    if flag != B_CONVERGED:
        out[LD_FLAG] = flag
        out[LD_FLAG_S] = s_x
        return out
    if found:
        out[LD_CODE2] = status.SCUFF
        out[LD_S2] = s_x
    else:
        out[LD_CODE2] = status.COMPLETED
        out[LD_S2] = section
    return out
