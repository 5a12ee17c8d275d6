"""Zero dynamics (25)-(26) and law 2's monitored CoP (27)-(31) in the path coordinate s.

On the path q = q^d(s), dq = q' sdot, ddq = q' sddot + q'' sdot^2, every term of eq. (11) is
(function of s) x sdot^2 or (function of s) alone, so the CoP relation reads

    (D0 + l Dl) sddot + (A0 + l Al) sdot^2 + G0 + l Gl = 0,

with D0 = N_s0, Dl = N_sl of (26). Everything that depends on s only is tabulated once per path
(:func:`build_table`) at the three RK4 stage points of every interval of a grid in s; a step is then a
fixed-step RK4 in s on zeta = sdot^2 / 2 (d zeta / ds = sddot) that touches no 5x5 algebra. The
sddot of each law comes from :func:`copwalk.core.laws.law_sddot`, shared with the closed loop.

Table columns are the ``C_*`` offsets below; rows come in triples (interval start, middle, end),
so a jump of l^d(s) placed on an interval boundary is integrated exactly. A recorded step has the
columns ``RC_*`` (reduced curve).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from copwalk.core import status
from copwalk.core.biped import P_G, P_MASS, TB_H, TB_J, TB_M, TB_QUAD, TB_SIZE, cop_coefficients_into, model_terms
from copwalk.core.cop import cop_at
from copwalk.core.laws import LAW_MONITOR, LAW_TRACK, LP_CODE, LP_KVS, law_sddot, target_speed
from copwalk.core.path import PT_D1, PT_D2, PT_SIZE, path_into

C_S = 0  # s
C_LD = 1  # l^d(s)
C_D0 = 2  # N_s0 of (26)
C_DL = 3  # N_sl
C_A0 = 4  # sdot^2 coefficient of h_s0
C_AL = 5  # sdot^2 coefficient of h_sl
C_G0 = 6  # -m g x_g
C_GL = 7  # m g
C_RX1 = 8  # R_x = RX1 sddot + RX2 sdot^2
C_RX2 = 9
C_TQ1 = 10  # Gamma = TQ1 sddot + TQ2 sdot^2 + TQ0 (5 columns each)
C_TQ2 = 15
C_TQ0 = 20
C_SC = 25  # law 2's target sdot_c(s) (0 for law 1)
C_DSC = 26  # d sdot_c / ds
N_COLS = 27

# columns of a recorded step (one row per table point)
RC_S = 0
RC_SDOT = 1
RC_SDDOT = 2
RC_COP = 3
RC_RZ = 4
RC_RX = 5
RC_TIME = 6
N_RC = 7


@njit(cache=True)
def table_row(p, coeffs, cop, lp, s, side, pt, w, row):
    """One row of the table at s into ``row`` (``side`` picks the limit of l^d at a jump);
    ``pt`` (PT_SIZE) and ``w`` (TB_SIZE + 12) are scratch."""
    m = p[P_MASS]
    g = p[P_G]
    path_into(coeffs, s, pt, 0)
    # quadratic parts from the terms at dq = q' (sdot = 1) minus those at rest
    model_terms(p, pt, 0, w, 0)
    cop_coefficients_into(p, w, 0, w, TB_SIZE)
    n0 = TB_SIZE
    nl = TB_SIZE + 5
    zero = 0.0 * w[0]
    d0 = zero
    dl = zero
    a0 = w[TB_SIZE + 10]
    al = w[TB_SIZE + 11]
    rx1 = zero
    rx2 = w[TB_QUAD]
    for k in range(5):
        d0 += w[n0 + k] * pt[PT_D1 + k]
        dl += w[nl + k] * pt[PT_D1 + k]
        a0 += w[n0 + k] * pt[PT_D2 + k]
        al += w[nl + k] * pt[PT_D2 + k]
        rx1 += w[TB_J + k] * pt[PT_D1 + k]
        rx2 += w[TB_J + k] * pt[PT_D2 + k]
    for i in range(5):
        mdq = zero
        mddq = zero
        for k in range(5):
            mdq += w[TB_M + 5 * i + k] * pt[PT_D1 + k]
            mddq += w[TB_M + 5 * i + k] * pt[PT_D2 + k]
        row[C_TQ1 + i] = mdq
        row[C_TQ2 + i] = mddq + w[TB_H + i]  # h at dq = q' has no gravity left once TQ0 is removed
    # the gravity parts, from the same model at rest (dq = 0)
    for k in range(5):
        pt[5 + k] = zero
    model_terms(p, pt, 0, w, 0)
    for i in range(5):
        row[C_TQ0 + i] = w[TB_H + i]
        row[C_TQ2 + i] -= w[TB_H + i]
    g0 = w[TB_H + 4]
    gl = m * g
    row[C_S] = s
    row[C_LD] = cop_at(cop, s, side)[0]
    row[C_D0] = d0
    row[C_DL] = dl
    row[C_A0] = a0 - g0
    row[C_AL] = al - gl
    row[C_G0] = g0
    row[C_GL] = gl
    row[C_RX1] = m * rx1
    row[C_RX2] = m * rx2
    sc, dsc, _ = target_speed(lp, s)
    row[C_SC] = sc
    row[C_DSC] = dsc


@njit(cache=True)
def build_table(p, coeffs, cop, lp, s_points):
    """Tabulate the s-only coefficients at ``s_points`` (3 per interval: start, middle, end; an end
    takes the limit of l^d from the left, the others from the right)."""
    n = s_points.shape[0]
    table = np.zeros((n, N_COLS), dtype=p.dtype)
    pt = np.empty(PT_SIZE, dtype=coeffs.dtype)
    w = np.empty(TB_SIZE + 12, dtype=p.dtype)
    for r in range(n):
        side = 1 if r % 3 == 2 else 0
        if r > 0 and s_points[r] == s_points[r - 1] and cop_at(cop, s_points[r], side)[0] == table[r - 1, C_LD]:
            table[r] = table[r - 1]  # interval ends repeat the next start
            continue
        table_row(p, coeffs, cop, lp, s_points[r], side, pt, w, table[r])
    return table


@njit(cache=True)
def _sddot(table, r, zeta, lp, l_min, l_max):
    """sddot at table row r for zeta = sdot^2/2 > 0; returns (sddot, l, R_z, ok)."""
    sd2 = 2.0 * zeta
    code = int(lp[LP_CODE].real)
    d0 = table[r, C_D0]
    dl = table[r, C_DL]
    e0 = table[r, C_A0] * sd2 + table[r, C_G0]
    el = table[r, C_AL] * sd2 + table[r, C_GL]
    sd = np.sqrt(sd2) if code == LAW_MONITOR else 0.0 * zeta
    sdd, ok = law_sddot(code, lp[LP_KVS], table[r, C_SC], table[r, C_DSC], sd, d0, dl, e0, el,
                        table[r, C_LD], l_min, l_max)
    if not ok:
        return sdd, sdd, sdd, False
    rz = dl * sdd + el
    if code == LAW_TRACK:
        return sdd, table[r, C_LD], rz, True
    l = -(d0 * sdd + e0) / rz if rz != 0.0 else 0.0 * rz
    return sdd, l, rz, True


@njit(cache=True)
def integrate_step(table, lp, zeta0, l_min, l_max, record):
    """One single-support step of the zero dynamics from s = 0 with zeta(0) = zeta0.

    Returns (status, s_event, zeta(1), duration, min R_z, max |R_x / R_z|, max |Gamma|, l min, l max)
    and, when ``record`` is true, a (rows, N_RC) array of the step at every table point reached
    (NaN-filled past the end). The metrics (friction, torque, CoP range) are evaluated only when
    ``record`` is true; the outcome checks (sdot > 0, R_z > 0, finite denominator) always are.
    """
    n_rows = table.shape[0]
    n_int = n_rows // 3
    rec = np.full((n_rows if record else 0, N_RC), np.nan, dtype=table.dtype)
    zeta = zeta0
    t = 0.0 * zeta0
    min_rz = np.inf
    max_fric = 0.0
    max_tq = 0.0
    l_lo = np.inf
    l_hi = -np.inf
    if zeta0.real <= 0.0:
        return status.FELL_BACK, 0.0, zeta0, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
    zp = np.empty(3, dtype=table.dtype)
    for i in range(n_int):
        ra = 3 * i
        h = table[ra + 2, C_S] - table[ra, C_S]
        s_a = table[ra, C_S].real
        # classical RK4 with the stage points a (start), m (middle, twice) and b (end)
        k0, _, _, ok0 = _sddot(table, ra, zeta, lp, l_min, l_max)
        z1 = zeta + 0.5 * h * k0
        if not ok0:
            return status.SINGULAR, s_a, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        if z1.real <= 0.0:
            return status.FELL_BACK, s_a, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        k1, _, _, ok1 = _sddot(table, ra + 1, z1, lp, l_min, l_max)
        z2 = zeta + 0.5 * h * k1
        if z2.real <= 0.0:
            return status.FELL_BACK, table[ra + 1, C_S].real, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        k2, _, _, _ = _sddot(table, ra + 1, z2, lp, l_min, l_max)
        z3 = zeta + h * k2
        if z3.real <= 0.0:
            return status.FELL_BACK, table[ra + 1, C_S].real, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        k3, _, _, ok3 = _sddot(table, ra + 2, z3, lp, l_min, l_max)
        if not (ok1 and ok3):
            return status.SINGULAR, table[ra + 1, C_S].real, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        zeta_b = zeta + h * (k0 + 2.0 * k1 + 2.0 * k2 + k3) / 6.0
        if not np.isfinite(zeta_b):
            return status.NOT_FINITE, s_a, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        # zeta at the middle from the cubic Hermite interpolant of the accepted step
        zeta_m = 0.5 * (zeta + zeta_b) + h * (k0 - k3) / 8.0
        if zeta_b.real <= 0.0 or zeta_m.real <= 0.0:
            lowest = min(zeta_b.real, zeta_m.real)
            s_ev = s_a + h.real * zeta.real / max(zeta.real - lowest, 1e-300)
            return (status.FELL_BACK, min(s_ev, table[ra + 2, C_S].real), zeta, t, min_rz, max_fric, max_tq,
                    l_lo, l_hi, rec)
        if record:
            zp[0] = zeta
            zp[1] = zeta_m
            zp[2] = zeta_b
            for j in range(3):
                r = ra + j
                z = zp[j]
                sdd, l, rz, _ = _sddot(table, r, z, lp, l_min, l_max)
                rx = table[r, C_RX1] * sdd + table[r, C_RX2] * 2.0 * z
                rzr = rz.real
                if rzr < min_rz:
                    min_rz = rzr
                if rzr > 0.0:
                    fric = abs(rx.real / rzr)
                    if fric > max_fric:
                        max_fric = fric
                for jj in range(5):
                    tq = abs((table[r, C_TQ1 + jj] * sdd + table[r, C_TQ2 + jj] * 2.0 * z
                              + table[r, C_TQ0 + jj]).real)
                    if tq > max_tq:
                        max_tq = tq
                if l.real < l_lo:
                    l_lo = l.real
                if l.real > l_hi:
                    l_hi = l.real
                rec[r, RC_S] = table[r, C_S]
                rec[r, RC_SDOT] = np.sqrt(2.0 * z)
                rec[r, RC_SDDOT] = sdd
                rec[r, RC_COP] = l
                rec[r, RC_RZ] = rz
                rec[r, RC_RX] = rx
        # take-off: R_z at the start (exact zeta) and the middle (first RK4 stage estimate) of every
        # interval, and at s = 1; cheap because the stage evaluations already gave it
        rz_a = (table[ra, C_DL] * k0 + table[ra, C_AL] * 2.0 * zeta + table[ra, C_GL]).real
        rz_m = (table[ra + 1, C_DL] * k1 + table[ra + 1, C_AL] * 2.0 * z1 + table[ra + 1, C_GL]).real
        rz_min_here = min(rz_a, rz_m)
        if i == n_int - 1:
            _, _, rz_b, _ = _sddot(table, ra + 2, zeta_b, lp, l_min, l_max)
            rz_min_here = min(rz_min_here, rz_b.real)
        if rz_min_here < min_rz:
            min_rz = rz_min_here
        if rz_min_here <= 0.0:
            if rz_a <= 0.0:
                s_ev = s_a
            elif rz_m <= 0.0:
                s_ev = table[ra + 1, C_S].real
            else:
                s_ev = table[ra + 2, C_S].real
            return status.TOOK_OFF, s_ev, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        # duration by Simpson's rule on 1/sdot
        t_a = t
        t += h / 6.0 * (1.0 / np.sqrt(2.0 * zeta) + 4.0 / np.sqrt(2.0 * zeta_m) + 1.0 / np.sqrt(2.0 * zeta_b))
        if record:
            rec[ra, RC_TIME] = t_a
            # time at the middle: trapezoid on the first half (plotting only)
            rec[ra + 1, RC_TIME] = t_a + 0.25 * h * (1.0 / np.sqrt(2.0 * zeta) + 1.0 / np.sqrt(2.0 * zeta_m))
            rec[ra + 2, RC_TIME] = t
        zeta = zeta_b
    return status.COMPLETED, 1.0, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec


@njit(cache=True)
def run_step(table, lp, zeta0, l_min, l_max, record):
    """:func:`integrate_step`, one jitted entry point for every law (the law is read from ``lp``)."""
    return integrate_step(table, lp, zeta0, l_min, l_max, record)


@njit(cache=True)
def step_batch(table, lp, zeta0s, l_min, l_max):
    """:func:`integrate_step` for many zeta(0) at once; returns (codes, s_events, zeta1s, durations)."""
    n = zeta0s.shape[0]
    codes = np.empty(n, dtype=np.int64)
    s_ev = np.empty(n)
    z1 = np.empty(n, dtype=table.dtype)
    dur = np.empty(n, dtype=table.dtype)
    for i in range(n):
        code, s_event, zeta1, t, _, _, _, _, _, _ = integrate_step(table, lp, zeta0s[i], l_min, l_max, False)
        codes[i] = code
        s_ev[i] = s_event
        z1[i] = zeta1
        dur[i] = t
    return codes, s_ev, z1, dur
