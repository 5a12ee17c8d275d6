"""Law 1's basin on one recorded step: the bounds on zeta(0) that zeta(s) > 0 and R_z(s) > 0 set,
each refined over continuous s (:func:`law1_zeta0_bounds`); and the interval of zeta(0) that the
table's interval ends allow, without a step (:func:`table_zeta0_interval`).

Law 1's step is affine in zeta(0): zeta(s) = A(s) zeta(0) + B(s) with A = d zeta / d zeta(0) (the
variational column of the recorded step), and R_z(s) is affine in zeta(s). So every s bounds zeta(0)
on one side, at zeta(0) - value / (d value / d zeta(0)). The tightest bound is found on the recorded
points, then refined on the three intervals around it by Brent's bounded minimisation, on the step's
Hermite interpolants (zeta and its tangent, through the interval ends with their slopes in s) and R_z
from the model at s (one table row).

This is the arithmetic of :meth:`copwalk.problem.edges._Curve.binding` (Python, also complex),
operation for operation, the minimiser scipy's ``minimize_scalar(method="bounded")`` (Brent's
fminbound, scipy 1.17) transcribed: the Python version pays ~10 us of interpreter and dispatch per
evaluation, this one ~0.5 us (one table row; a basin 0.1 ms, not 2.5 ms), and the results are the same bits
(tests/problem/test_law1_fast_search.py).
"""

from __future__ import annotations

import math

import numpy as np

from copwalk.core.biped import TB_SIZE
from copwalk.core.jit import kernel
from copwalk.core.path import PT_SIZE
from copwalk.core.laws import LAW_TRACK, NATURAL
from copwalk.core.zd_table import (C_A0, C_AL, C_D0, C_DL, C_G0, C_GL, C_LD, C_S, N_COLS, ROW0, _dsdd, _sddot,
                                   table_row)
from copwalk.core.zero_dynamics import RC_DRZ, RC_DSDD, RC_DZETA, RC_RZ, RC_S, RC_SDDOT, RC_SDOT

Q_ZETA = 0  # the condition zeta(s) > 0 (else the robot falls back)
Q_RZ = 1  # R_z(s) > 0 (else the foot takes off)
XATOL = 1e-12  # absolute tolerance in s of the refinement
MAXFUN = 500  # scipy's default
SQRT_EPS = math.sqrt(2.2e-16)  # scipy's constants of fminbound
GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))


@kernel
def _hermite(za, zb, dza, dzb, u):
    u2 = u * u
    u3 = u2 * u
    return (2 * u3 - 3 * u2 + 1) * za + (u3 - 2 * u2 + u) * dza + (-2 * u3 + 3 * u2) * zb + (u3 - u2) * dzb


@kernel
def _zeta(rec, r):
    return 0.5 * (rec[r, RC_SDOT] * rec[r, RC_SDOT])


@kernel
def _dtangent(rec, r):
    return rec[r, RC_DSDD] * rec[r, RC_DZETA]


@kernel
def _value(rec, quantity, s, p, coeffs, cop, lp, l_min, l_max, pt, w, row):
    """(value, d value / d zeta(0)) of the quantity at s on the interpolants."""
    n_int = rec.shape[0] // 3
    i = 0  # numpy's searchsorted (left) of s in the interval ends, by bisection
    top = n_int
    while i < top:
        mid = (i + top) // 2
        if rec[3 * mid + 2, RC_S] < s:
            i = mid + 1
        else:
            top = mid
    i = min(max(i, 0), n_int - 1)
    a = 3 * i
    b = a + 2
    h = rec[b, RC_S] - rec[a, RC_S]
    u = (s - rec[a, RC_S]) / h
    z = _hermite(_zeta(rec, a), _zeta(rec, b), rec[a, RC_SDDOT] * h, rec[b, RC_SDDOT] * h, u)
    dz = _hermite(rec[a, RC_DZETA], rec[b, RC_DZETA], _dtangent(rec, a) * h, _dtangent(rec, b) * h, u)
    if quantity == Q_ZETA:
        return z, dz
    # zd_table.sddot_at_row and dsddot_at_row, on a one-row table kept across calls (they copy the row
    # into a new one: an allocation each, a fifth of the time here)
    table_row(p, coeffs, cop, lp, s, 0, pt, w, row[0])
    # law 1's row kernels, chosen at compile time (the law's code a literal: copwalk.core.zd_laws); this
    # module serves only laws whose step is affine in zeta(0)
    _, _, rz, _, natural, _ = _sddot(row, ROW0, z, lp, LAW_TRACK, l_min, l_max, NATURAL)
    drz = (row[0, C_DL] * _dsdd(row, ROW0, z, lp, LAW_TRACK, l_min, l_max, NATURAL, natural)
           + 2.0 * row[0, C_AL]) * dz
    return rz, drz


@kernel
def _objective(rec, quantity, sign, z0, s, p, coeffs, cop, lp, l_min, l_max, pt, w, row):
    """sign x the bound on zeta(0) at s (inf where the quantity bounds the other side)."""
    v, dv = _value(rec, quantity, s, p, coeffs, cop, lp, l_min, l_max, pt, w, row)
    if dv * -sign > 0:
        return sign * (z0 - v / dv)
    return np.inf


@kernel
def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 * x  # 0, or nan


@kernel
def _fminbound(rec, quantity, sign, z0, x1, x2, p, coeffs, cop, lp, l_min, l_max, pt, w, row):
    """(x, f(x)) of the minimum of :func:`_objective` on [x1, x2]: scipy's _minimize_scalar_bounded."""
    a = x1
    b = x2
    fulc = a + GOLDEN * (b - a)
    nfc = fulc
    xf = fulc
    rat = 0.0
    e = 0.0
    x = xf
    fx = _objective(rec, quantity, sign, z0, x, p, coeffs, cop, lp, l_min, l_max, pt, w, row)
    num = 1
    ffulc = fx
    fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = SQRT_EPS * np.abs(xf) + XATOL / 3.0
    tol2 = 2.0 * tol1
    while np.abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if np.abs(e) > tol1:  # a parabolic fit
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            pp = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                pp = -pp
            q = np.abs(q)
            r = e
            e = rat
            if (np.abs(pp) < np.abs(0.5 * q * r)) and (pp > q * (a - xf)) and (pp < q * (b - xf)):
                rat = (pp + 0.0) / q
                x = xf + rat
                if ((x - a) < tol2) or ((b - x) < tol2):
                    si = _sign(xm - xf) + (1.0 if (xm - xf) == 0 else 0.0)
                    rat = tol1 * si
            else:
                golden = True
        if golden:
            if xf >= xm:
                e = a - xf
            else:
                e = b - xf
            rat = GOLDEN * e
        si = _sign(rat) + (1.0 if rat == 0 else 0.0)
        m = np.abs(rat)
        x = xf + si * (m if (m >= tol1 or m != m) else tol1)  # np.maximum: a nan propagates
        fu = _objective(rec, quantity, sign, z0, x, p, coeffs, cop, lp, l_min, l_max, pt, w, row)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc = nfc
            ffulc = fnfc
            nfc = xf
            fnfc = fx
            xf = x
            fx = fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if (fu <= fnfc) or (nfc == xf):
                fulc = nfc
                ffulc = fnfc
                nfc = x
                fnfc = fu
            elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                fulc = x
                ffulc = fu
        xm = 0.5 * (a + b)
        tol1 = SQRT_EPS * np.abs(xf) + XATOL / 3.0
        tol2 = 2.0 * tol1
        if num >= MAXFUN:
            break
    return xf, fx


@kernel
def _binding(rec, quantity, lower, z0, p, coeffs, cop, lp, l_min, l_max, pt, w, row):
    """The bound on zeta(0) that ``quantity`` > 0 sets, tightest on the ``lower`` (or upper) side; nan
    if it sets none there."""
    n = rec.shape[0]
    r0 = -1
    key0 = 0.0
    for r in range(n):
        d = rec[r, RC_DZETA] if quantity == Q_ZETA else rec[r, RC_DRZ]
        v = _zeta(rec, r) if quantity == Q_ZETA else rec[r, RC_RZ]
        if (d > 0.0) if lower else (d < 0.0):
            key = z0 - v / d
        else:
            key = -np.inf if lower else np.inf
        if key != key:  # numpy's nanargmax / nanargmin: the first extreme, nans skipped
            continue
        if r0 < 0 or ((key > key0) if lower else (key < key0)):
            r0 = r
            key0 = key
    any_side = False
    for r in range(n):
        d = rec[r, RC_DZETA] if quantity == Q_ZETA else rec[r, RC_DRZ]
        if (d > 0.0) if lower else (d < 0.0):
            any_side = True
            break
    if not any_side or r0 < 0:
        return np.nan
    d0 = rec[r0, RC_DZETA] if quantity == Q_ZETA else rec[r0, RC_DRZ]
    v0 = _zeta(rec, r0) if quantity == Q_ZETA else rec[r0, RC_RZ]
    best = z0 - v0 / d0 if d0 != 0.0 else np.nan
    sign = -1.0 if lower else 1.0
    n_int = n // 3
    previous = -1
    for k in range(-1, 2):
        i = min(max(r0 // 3 + k, 0), n_int - 1)
        if i == previous:
            continue
        previous = i
        _, fx = _fminbound(rec, quantity, sign, z0, rec[3 * i, RC_S], rec[3 * i + 2, RC_S], p, coeffs, cop, lp,
                           l_min, l_max, pt, w, row)
        candidate = sign * fx
        if (candidate > best) if lower else (candidate < best):
            best = candidate
    return best


@kernel
def law1_zeta0_bounds(rec, z0, p, coeffs, cop, lp, l_min, l_max):
    """(lo, hi): the zeta(0) whose law-1 step completes, from the recorded completing step ``rec``
    (rows in triples, columns ``zero_dynamics.RC_*``) that started at ``z0``; hi is inf if nothing
    bounds zeta(0) from above. Real arrays only."""
    pt = np.empty(PT_SIZE, dtype=coeffs.dtype)
    w = np.empty(TB_SIZE + 12, dtype=p.dtype)
    row = np.zeros((1, N_COLS), dtype=p.dtype)
    lo = 0.0
    hi = np.inf
    for quantity in (Q_ZETA, Q_RZ):
        for lower in (True, False):
            bound = _binding(rec, quantity, lower, z0, p, coeffs, cop, lp, l_min, l_max, pt, w, row)
            if np.isfinite(bound):
                if lower:
                    lo = bound if bound > lo else lo
                else:
                    hi = bound if bound < hi else hi
    return lo, hi


@kernel
def _law1_pq(table, r):
    """P, Q of law 1's d zeta / ds = P zeta + Q at row r."""
    l = table[r, C_LD]  # noqa: E741
    den = table[r, C_D0] + l * table[r, C_DL]
    return -2.0 * (table[r, C_A0] + l * table[r, C_AL]) / den, -(table[r, C_G0] + l * table[r, C_GL]) / den


@kernel
def _bound_row(table, r, a, b, lo, hi):
    """lo, hi narrowed by zeta = a zeta(0) + b > 0 and R_z > 0 at row r."""
    p, q = _law1_pq(table, r)
    k = table[r, C_DL] * p + 2.0 * table[r, C_AL]  # R_z = k zeta + c on the path
    c = table[r, C_DL] * q + table[r, C_GL]
    for a_, b_ in ((a, b), (k * a, k * b + c)):  # a_ zeta(0) + b_ > 0
        if a_ > 0.0:
            lo = max(lo, -b_ / a_)
        elif a_ < 0.0:
            hi = min(hi, -b_ / a_)
    return lo, hi


@kernel
def table_zeta0_interval(table):
    """(lo, hi): the zeta(0) for which law 1's step keeps zeta > 0 and R_z > 0 at every interval end of
    the table (real), its RK4 step zeta_b = M zeta_a + N composed along s; lo >= hi if none."""
    lo = 0.0
    hi = np.inf
    a = 1.0  # zeta = a zeta(0) + b at the current interval's start
    b = 0.0
    for i in range(table.shape[0] // 3):
        ra = 3 * i
        lo, hi = _bound_row(table, ra, a, b, lo, hi)
        h = table[ra + 2, C_S] - table[ra, C_S]
        pa, qa = _law1_pq(table, ra)
        pm, qm = _law1_pq(table, ra + 1)
        pb, qb = _law1_pq(table, ra + 2)
        # the kernel's stages (copwalk.core.zd_rk4), on the homogeneous part (a) and on b with the forcing
        ka0, kb0 = pa * a, pa * b + qa
        ka1, kb1 = pm * (a + 0.5 * h * ka0), pm * (b + 0.5 * h * kb0) + qm
        ka2, kb2 = pm * (a + 0.5 * h * ka1), pm * (b + 0.5 * h * kb1) + qm
        ka3, kb3 = pb * (a + h * ka2), pb * (b + h * kb2) + qb
        a = a + h * (ka0 + 2.0 * ka1 + 2.0 * ka2 + ka3) / 6.0
        b = b + h * (kb0 + 2.0 * kb1 + 2.0 * kb2 + kb3) / 6.0
        lo, hi = _bound_row(table, ra + 2, a, b, lo, hi)
    return lo, hi
