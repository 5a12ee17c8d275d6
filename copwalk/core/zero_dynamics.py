"""Zero dynamics (25)-(26) and law 2's monitored CoP (27)-(31) in the path coordinate s.

On the path q = q^d(s), dq = q' sdot, ddq = q' sddot + q'' sdot^2, every term of eq. (11) is
(function of s) x sdot^2 or (function of s) alone, so the CoP relation reads

    (D0 + l Dl) sddot + (A0 + l Al) sdot^2 + G0 + l Gl = 0,

with D0 = N_s0, Dl = N_sl of (26). Everything that depends on s only is tabulated once per path
(:func:`build_table`) at the three RK4 stage points of every interval of a grid in s; a step is then a
fixed-step RK4 in s on zeta = sdot^2 / 2 (d zeta / ds = sddot) that touches no 5x5 algebra.

Table columns are the ``C_*`` offsets below; rows come in triples (interval start, middle, end),
so a jump of l^d(s) placed on an interval boundary is integrated exactly.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from copwalk.core import biped
from copwalk.core import status
from copwalk.core.path import path_point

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
C_IH = 25  # 1 / (D0 - l_min Dl): denominator of (29)-(30) with the CoP at the heel (inf if 0)
C_IT = 26  # 1 / (D0 + l_max Dl): with the CoP at the toe
N_COLS = 27

# columns of a recorded step (one row per table point)
R_S = 0
R_SDOT = 1
R_SDDOT = 2
R_COP = 3
R_RZ = 4
R_RX = 5
R_TIME = 6
N_REC = 7

LAW_TRACK = 1  # law 1: l = l^d(s)
LAW_MONITOR = 2  # law 2: l in ]-l_min, l_max[


@njit(cache=True)
def build_table(p, coeffs, s_points, l_points):
    """Tabulate the s-only coefficients at ``s_points`` (3 per interval) with l^d = ``l_points``."""
    n = s_points.shape[0]
    table = np.zeros((n, N_COLS))
    m = p[biped.P_MASS]
    for r in range(n):
        if r > 0 and s_points[r] == s_points[r - 1] and l_points[r] == l_points[r - 1]:
            table[r] = table[r - 1]  # interval ends repeat the next start
            continue
        q, dq, ddq = path_point(coeffs, s_points[r])
        # quadratic parts from the terms at dq = q' (sdot = 1) minus those at rest
        M, h, _, jac, quad = biped.dynamics_terms(p, q, dq)
        h_rest = biped.gravity_forces(p, q)
        N0, Nl, h0, hl = biped.cop_coefficients(p, M, h, jac, quad)
        table[r, C_S] = s_points[r]
        table[r, C_LD] = l_points[r]
        table[r, C_D0] = N0 @ dq
        table[r, C_DL] = Nl @ dq
        h0_rest = h_rest[4]
        hl_rest = m * p[biped.P_G]
        table[r, C_A0] = N0 @ ddq + (h0 - h0_rest)
        table[r, C_AL] = Nl @ ddq + (hl - hl_rest)
        table[r, C_G0] = h0_rest
        table[r, C_GL] = hl_rest
        table[r, C_RX1] = m * (jac[0, :] @ dq)
        table[r, C_RX2] = m * (jac[0, :] @ ddq + quad[0])
        den_heel = table[r, C_D0] - p[biped.P_LMIN] * table[r, C_DL]
        den_toe = table[r, C_D0] + p[biped.P_LMAX] * table[r, C_DL]
        table[r, C_IH] = 1.0 / den_heel if den_heel != 0.0 else np.inf
        table[r, C_IT] = 1.0 / den_toe if den_toe != 0.0 else np.inf
        Mdq = M @ dq
        Mddq = M @ ddq
        for i in range(5):
            table[r, C_TQ1 + i] = Mdq[i]
            table[r, C_TQ2 + i] = Mddq[i] + h[i] - h_rest[i]
            table[r, C_TQ0 + i] = h_rest[i]
    return table


@njit(cache=True)
def law2_projection(target, u1, u2, pole_inside):
    """Eq. (31), corrected: project sddot^d onto the sddot reachable with l in ]-l_min, l_max[.

    u1, u2 are sddot at the heel and the toe (30). The Moebius map l -> sddot of (29) sends the foot
    onto [min(u1,u2), max(u1,u2)] when its pole lies outside the foot and onto the complement of that
    interval when the pole lies inside (then a target inside the gap goes to the nearer end, split at
    u12 = (u1 + u2) / 2; the paper's second case must read u12 < sddot^d < max(u1, u2)).
    """
    lo = min(u1, u2)
    hi = max(u1, u2)
    if not pole_inside:
        if target < lo:
            return lo
        if target > hi:
            return hi
        return target
    mid = 0.5 * (lo + hi)
    if lo < target <= mid:
        return lo
    if mid < target < hi:
        return hi
    return target


@njit(cache=True)
def law2_sddot(table, r, sdot, sdot_c, dsdot_c, kvs, l_min, l_max):
    """sddot of law 2 on the path, eqs. (28)-(31), at table row r; returns (sddot, ok).

    (29) as used here is sddot(l) = -(E0 + l El) / (D0 + l Dl) with E0 = N0 v + h0, El = Nl v + hl
    (the printed "+l(N_l v - h_l)" contradicts (22)). The denominators at the heel and the toe are
    tabulated (as inverses) for the robot's own foot, so ``l_min``, ``l_max`` must be that foot's.
    """
    inv_heel = table[r, C_IH]
    inv_toe = table[r, C_IT]
    if not (np.isfinite(inv_heel) and np.isfinite(inv_toe)):
        return 0.0, False
    sd2 = sdot * sdot
    e0 = table[r, C_A0] * sd2 + table[r, C_G0]
    el = table[r, C_AL] * sd2 + table[r, C_GL]
    u1 = -(e0 - l_min * el) * inv_heel
    u2 = -(e0 + l_max * el) * inv_toe
    target = dsdot_c * sdot + kvs * (sdot_c - sdot)  # (28)
    return law2_projection(target, u1, u2, inv_heel * inv_toe < 0.0), True


@njit(cache=True)
def _sddot(table, r, zeta, law, sdot_c, dsdot_c, kvs, l_min, l_max):
    """sddot at table row r for zeta = sdot^2/2 > 0; returns (sddot, l, R_z, ok)."""
    sd2 = 2.0 * zeta
    d0 = table[r, C_D0]
    dl = table[r, C_DL]
    if law == LAW_TRACK:
        l = table[r, C_LD]
        den = d0 + l * dl
        if den == 0.0:
            return 0.0, l, 0.0, False
        sdd = -((table[r, C_A0] + l * table[r, C_AL]) * sd2 + table[r, C_G0] + l * table[r, C_GL]) / den
        rz = dl * sdd + table[r, C_AL] * sd2 + table[r, C_GL]
        return sdd, l, rz, True
    sdd, ok = law2_sddot(table, r, np.sqrt(sd2), sdot_c[r], dsdot_c[r], kvs, l_min, l_max)
    if not ok:
        return 0.0, 0.0, 0.0, False
    rz = dl * sdd + table[r, C_AL] * sd2 + table[r, C_GL]
    l = -(d0 * sdd + table[r, C_A0] * sd2 + table[r, C_G0]) / rz if rz != 0.0 else 0.0
    return sdd, l, rz, True


@njit(cache=True)
def integrate_step(table, law, zeta0, sdot_c, dsdot_c, kvs, l_min, l_max, record):
    """One single-support step of the zero dynamics from s = 0 with zeta(0) = zeta0.

    ``sdot_c``, ``dsdot_c``: law 2's target sdot_c(s) and its s-derivative at the table points.
    Returns (status, s_event, zeta(1), duration, min R_z, max |R_x / R_z|, max |Gamma|, l min, l max)
    and, when ``record`` is true, a (rows, N_REC) array of the step at every table point reached
    (NaN-filled past the end). The metrics (friction, torque, CoP range) are evaluated only when
    ``record`` is true; the outcome checks (sdot > 0, R_z > 0, finite denominator) always are.
    """
    n_rows = table.shape[0]
    n_int = n_rows // 3
    rec = np.full((n_rows if record else 0, N_REC), np.nan)
    zeta = zeta0
    t = 0.0
    min_rz = np.inf
    max_fric = 0.0
    max_tq = 0.0
    l_lo = np.inf
    l_hi = -np.inf
    if zeta0 <= 0.0:
        return status.FELL_BACK, 0.0, zeta0, 0.0, min_rz, max_fric, max_tq, l_lo, l_hi, rec
    zp = np.empty(3)
    for i in range(n_int):
        ra = 3 * i
        h = table[ra + 2, C_S] - table[ra, C_S]
        # classical RK4 with the stage points a (start), m (middle, twice) and b (end)
        k0, _, _, ok0 = _sddot(table, ra, zeta, law, sdot_c, dsdot_c, kvs, l_min, l_max)
        z1 = zeta + 0.5 * h * k0
        if not ok0:
            return status.SINGULAR, table[ra, C_S], zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        if z1 <= 0.0:
            return status.FELL_BACK, table[ra, C_S], zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        k1, _, _, ok1 = _sddot(table, ra + 1, z1, law, sdot_c, dsdot_c, kvs, l_min, l_max)
        z2 = zeta + 0.5 * h * k1
        if z2 <= 0.0:
            return status.FELL_BACK, table[ra + 1, C_S], zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        k2, _, _, _ = _sddot(table, ra + 1, z2, law, sdot_c, dsdot_c, kvs, l_min, l_max)
        z3 = zeta + h * k2
        if z3 <= 0.0:
            return status.FELL_BACK, table[ra + 1, C_S], zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        k3, _, _, ok3 = _sddot(table, ra + 2, z3, law, sdot_c, dsdot_c, kvs, l_min, l_max)
        if not (ok1 and ok3):
            return status.SINGULAR, table[ra + 1, C_S], zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        zeta_b = zeta + h * (k0 + 2.0 * k1 + 2.0 * k2 + k3) / 6.0
        if not np.isfinite(zeta_b):
            return status.NOT_FINITE, table[ra, C_S], zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        # zeta at the middle from the cubic Hermite interpolant of the accepted step
        zeta_m = 0.5 * (zeta + zeta_b) + h * (k0 - k3) / 8.0
        if zeta_b <= 0.0 or zeta_m <= 0.0:
            s_ev = table[ra, C_S] + h * zeta / max(zeta - min(zeta_b, zeta_m), 1e-300)
            return status.FELL_BACK, min(s_ev, table[ra + 2, C_S]), zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        if record:
            zp[0] = zeta
            zp[1] = zeta_m
            zp[2] = zeta_b
            for j in range(3):
                r = ra + j
                z = zp[j]
                sdd, l, rz, _ = _sddot(table, r, z, law, sdot_c, dsdot_c, kvs, l_min, l_max)
                rx = table[r, C_RX1] * sdd + table[r, C_RX2] * 2.0 * z
                if rz < min_rz:
                    min_rz = rz
                if rz > 0.0:
                    fric = abs(rx / rz)
                    if fric > max_fric:
                        max_fric = fric
                for jj in range(5):
                    tq = abs(table[r, C_TQ1 + jj] * sdd + table[r, C_TQ2 + jj] * 2.0 * z + table[r, C_TQ0 + jj])
                    if tq > max_tq:
                        max_tq = tq
                if l < l_lo:
                    l_lo = l
                if l > l_hi:
                    l_hi = l
                rec[r, R_S] = table[r, C_S]
                rec[r, R_SDOT] = np.sqrt(2.0 * z)
                rec[r, R_SDDOT] = sdd
                rec[r, R_COP] = l
                rec[r, R_RZ] = rz
                rec[r, R_RX] = rx
        # take-off: R_z at the start (exact zeta) and the middle (first RK4 stage estimate) of every
        # interval, and at s = 1; cheap because the stage evaluations already gave it
        rz_a = table[ra, C_DL] * k0 + table[ra, C_AL] * 2.0 * zeta + table[ra, C_GL]
        rz_m = table[ra + 1, C_DL] * k1 + table[ra + 1, C_AL] * 2.0 * z1 + table[ra + 1, C_GL]
        rz_min_here = min(rz_a, rz_m)
        if i == n_int - 1:
            _, _, rz_b, _ = _sddot(table, ra + 2, zeta_b, law, sdot_c, dsdot_c, kvs, l_min, l_max)
            rz_min_here = min(rz_min_here, rz_b)
        if rz_min_here < min_rz:
            min_rz = rz_min_here
        if rz_min_here <= 0.0:
            s_ev = table[ra, C_S] if rz_a <= 0.0 else (table[ra + 1, C_S] if rz_m <= 0.0 else table[ra + 2, C_S])
            return status.TOOK_OFF, s_ev, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec
        # duration by Simpson's rule on 1/sdot
        t_a = t
        t += h / 6.0 * (1.0 / np.sqrt(2.0 * zeta) + 4.0 / np.sqrt(2.0 * zeta_m) + 1.0 / np.sqrt(2.0 * zeta_b))
        if record:
            rec[ra, R_TIME] = t_a
            # time at the middle: trapezoid on the first half (plotting only)
            rec[ra + 1, R_TIME] = t_a + 0.25 * h * (1.0 / np.sqrt(2.0 * zeta) + 1.0 / np.sqrt(2.0 * zeta_m))
            rec[ra + 2, R_TIME] = t
        zeta = zeta_b
    return status.COMPLETED, 1.0, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec


@njit(cache=True)
def run_step(table, law, zeta0, sdot_c, dsdot_c, kvs, l_min, l_max, record):
    """:func:`integrate_step` with the law passed as a literal, so each law gets its own machine code.

    A runtime ``law`` costs about 5x: the law-2 branch blocks inlining of the law-1 right-hand side.
    """
    if law == LAW_TRACK:
        return integrate_step(table, 1, zeta0, sdot_c, dsdot_c, kvs, l_min, l_max, record)
    return integrate_step(table, 2, zeta0, sdot_c, dsdot_c, kvs, l_min, l_max, record)


@njit(cache=True)
def _batch(table, law, zeta0s, sdot_c, dsdot_c, kvs, l_min, l_max, codes, s_ev, z1, dur):
    for i in range(zeta0s.shape[0]):
        code, s_event, zeta1, t, _, _, _, _, _, _ = integrate_step(
            table, law, zeta0s[i], sdot_c, dsdot_c, kvs, l_min, l_max, False
        )
        codes[i] = code
        s_ev[i] = s_event
        z1[i] = zeta1
        dur[i] = t


@njit(cache=True)
def step_batch(table, law, zeta0s, sdot_c, dsdot_c, kvs, l_min, l_max):
    """:func:`integrate_step` for many zeta(0) at once; returns (codes, s_events, zeta1s, durations)."""
    n = zeta0s.shape[0]
    codes = np.empty(n, dtype=np.int64)
    s_ev = np.empty(n)
    z1 = np.empty(n)
    dur = np.empty(n)
    if law == LAW_TRACK:
        _batch(table, 1, zeta0s, sdot_c, dsdot_c, kvs, l_min, l_max, codes, s_ev, z1, dur)
    else:
        _batch(table, 2, zeta0s, sdot_c, dsdot_c, kvs, l_min, l_max, codes, s_ev, z1, dur)
    return codes, s_ev, z1, dur
