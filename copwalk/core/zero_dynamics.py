"""Zero dynamics (25)-(26) and law 2's monitored CoP (27)-(31) in the path coordinate s.

Everything on the path that depends on s only is tabulated once per path
(:mod:`copwalk.core.zd_table`); a step is then a fixed-step RK4 in s on zeta = sdot^2 / 2
(d zeta / ds = sddot) that touches no 5x5 algebra, law 2's switches of branch located inside each
interval, the variational equation d zeta / d zeta(0) carried through the same stages. A recorded
step has the columns ``RC_*`` (reduced curve).
"""

from __future__ import annotations

import numpy as np
from numba.extending import overload

from copwalk.core import status
from copwalk.core.biped import TB_SIZE
from copwalk.core.jit import inline_kernel, kernel, nrt_free_jit
from copwalk.core.cop import RIGHT
from copwalk.core.laws import (COMPILED, LF_BRANCHES, LF_READS_SPEED, MODE_FREE, MODE_HEEL, MODE_NATURAL,
                               MODE_TOE, NATURAL)
from copwalk.core.path import PT_SIZE  # noqa: F401 (zero_dynamics.PT_SIZE: the tests' scratch)
from copwalk.core.interpolants import hermite, quadratic_at, quadratic_min, quadratic_root
from copwalk.core.zd_rk4 import HALVE, RZ_SAFE, _rk4, _rk4_inline
from copwalk.core.zd_table import (C_GL, C_PHASE, C_S, N_COLS, ROW0, ROW1, ROW2, _natural_mode, _row_value, _sddot,
                                   _speed, has_branches, kernels_of, phased, tracks_cop)
from copwalk.core.zd_cheb_table import path_scratch, row_at
# the recorded step's columns and rows (copwalk.core.zd_record; its columns are read as zero_dynamics.RC_*)
from copwalk.core.zd_record import (N_RC, N_RC_CURVE, RC_COP, RC_DRZ, RC_DSDD, RC_DZETA, RC_RX,  # noqa: F401
                                    RC_RZ, RC_S, RC_SDDOT, RC_SDOT, RC_TIME, _record_rows)

# The step's inner functions allocate nothing and take arrays: compiled without numba's reference
# counting (see copwalk.core.closed_loop), a call costs no atomic increments and decrements per array.
_kernel = nrt_free_jit

# law 2's switches of branch inside an interval (located on the interpolant of the trial RK4 step)
NO_ROW = np.int64(-1)  # _sub_rows: no table row to copy (a runtime value, not a literal: one compile)
SWITCH_MAXITER = 100
SWITCH_STOL = 1e-14  # in s
SWITCH_PROBE = 1e-7  # in s: where the branch after a switch is read
MAX_SUBSTEPS = 64  # sub-steps of one interval (switches and shortenings)


@_kernel
def _rz_refined(rz_min, u_min, samples_min, s_a, h, z, zb, k0, k3, lp, law, l_min, l_max, mode, p, coeffs, cop,
                row, pt, w, mg):
    """Near take-off, the smallest R_z of a step from the model's coefficients computed at the
    parabola's vertex (zeta there from the step's interpolant), not from the parabola, so that the
    outcome's boundary is the continuous one's; far from it (R_z above RZ_SAFE m g) the parabola's
    vertex. ``samples_min``: the smallest of the three samples."""
    if rz_min >= RZ_SAFE * mg or not 0.0 < u_min < 1.0:
        return rz_min
    row_at(p, coeffs, cop, lp, s_a + u_min * h, RIGHT, pt, w, row[0])
    zv = hermite(z, zb, k0, k3, h, u_min)
    return min(samples_min, _sddot(row, ROW0, zv, lp, law, l_min, l_max, mode)[2].real)


@_kernel
def _heel_minus_toe(R, r, zeta, lp, law, l_min, l_max):
    """sddot on the heel minus on the toe (30) at row r: smooth in s, zero where the two swap order,
    which is where law 2's switch value jumps (held clamped outside both, the clamp changes side)."""
    sd = _speed(zeta, law)
    return (_row_value(R, r, zeta, sd, lp, law, l_min, l_max, MODE_HEEL)[0]
            - _row_value(R, r, zeta, sd, lp, law, l_min, l_max, MODE_TOE)[0]).real


@_kernel
def _ab_scale(fc, f_old):
    """Anderson and Bjorck's factor for the end kept twice: 1 - f(c) / f(replaced end), or 1/2 (Illinois)
    where that is not positive."""
    m = 1.0 - fc / f_old if f_old != 0.0 else 0.5
    return m if m > 0.0 else 0.5


@_kernel
def _switch_point(R, zeta, zb, zm, k0, k3, lp, law, l_min, l_max, mode, p, coeffs, cop, row, pt, w):
    """Where ``mode`` stops being the natural branch on the trial step R[0] -> R[2] (its interpolant):
    the first root of the switch value, by the Anderson-Bjorck method (Illinois with a better factor for
    the end kept twice) on rows computed at each s, from a first iterate by inverse quadratic
    interpolation through the three rows; returns
    (s, whether ``row`` holds the row there).

    The bracket is always the switch value's sign change; where the switch value jumps instead of
    crossing zero (heel and toe swap order, :func:`_heel_minus_toe` changes sign in the bracket) its
    secant would only halve the bracket (~40 rows), so the iterates then follow that smooth
    difference's Illinois step instead, with a bisection after any such step that did not halve it."""
    sa = R[0, C_S].real
    h = (R[2, C_S] - R[0, C_S]).real
    a = 0.0
    fa = _sddot(R, ROW0, zeta, lp, law, l_min, l_max, mode)[5]
    g_mid = _sddot(R, ROW1, zm, lp, law, l_min, l_max, mode)[5]
    da = _heel_minus_toe(R, ROW0, zeta, lp, law, l_min, l_max)
    d_mid = _heel_minus_toe(R, ROW1, zm, lp, law, l_min, l_max)
    g_end = _sddot(R, ROW2, zb, lp, law, l_min, l_max, mode)[5]
    d_end = _heel_minus_toe(R, ROW2, zb, lp, law, l_min, l_max)
    jump0 = (da > 0.0) != (d_end > 0.0)
    # the first iterate: inverse quadratic interpolation through the three rows (of the jump's smooth
    # difference or of the switch value), O(h^3) from the root where the function is smooth
    c0 = quadratic_root(da, d_mid, d_end) if jump0 else quadratic_root(fa, g_mid, g_end)
    if g_mid <= 0.0:  # the first switch is in the first half
        b, fb, db = 0.5, g_mid, d_mid
    else:
        a, fa, da = 0.5, g_mid, d_mid
        b, fb, db = 1.0, g_end, d_end
    side = 0
    at_b = False
    bisect = False
    for it in range(SWITCH_MAXITER):
        if (b - a) * h <= SWITCH_STOL or fb == 0.0:
            break
        jump = (da > 0.0) != (db > 0.0) and da != db
        if it == 0 and a < c0 < b:
            c = c0
        elif bisect:
            c = 0.5 * (a + b)
        elif jump:
            c = (a * db - b * da) / (db - da)
        else:
            c = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        width = b - a
        row_at(p, coeffs, cop, lp, sa + c * h, RIGHT, pt, w, row[0])
        zc = hermite(zeta, zb, k0, k3, h, c)
        fc = _row_value(row, ROW0, zc, _speed(zc, law), lp, law, l_min, l_max, mode)[3]
        dc = _heel_minus_toe(row, ROW0, zc, lp, law, l_min, l_max)
        if fc > 0.0:
            if side == 1:  # the same end again: the other one's value scaled (Anderson-Bjorck)
                fb *= _ab_scale(fc, fa)
                db *= _ab_scale(dc, da)
            a, fa, da = c, fc, dc
            side = 1
            at_b = False
        else:
            if side == -1:
                fa *= _ab_scale(fc, fb)
                da *= _ab_scale(dc, db)
            b, fb, db = c, fc, dc
            side = -1
            at_b = True
        bisect = jump and not bisect and b - a > 0.5 * width
    return sa + b * h, at_b


@_kernel
def _sub_rows(R, s_a, s_b, table, rb, p, coeffs, cop, lp, pt, w):
    """Rows of a sub-step [s_a, s_b] into R (its end from the table row ``rb`` when it is the
    interval's own end, rb < 0 otherwise)."""
    row_at(p, coeffs, cop, lp, s_a, RIGHT, pt, w, R[0])
    row_at(p, coeffs, cop, lp, 0.5 * (s_a + s_b), RIGHT, pt, w, R[1])
    if rb >= 0:
        for c in range(N_COLS):
            R[2, c] = table[rb, c]
    else:
        row_at(p, coeffs, cop, lp, s_b, RIGHT, pt, w, R[2])


@_kernel
def _sub_rows_at(R, s_a, s_b, src, at_b, p, coeffs, cop, lp, pt, w):
    """:func:`_sub_rows` of [s_a, s_b], its end copied from ``src`` (a row computed at s_b) when ``at_b``."""
    if not at_b:
        _sub_rows(R, s_a, s_b, src, NO_ROW, p, coeffs, cop, lp, pt, w)
        return
    row_at(p, coeffs, cop, lp, s_a, RIGHT, pt, w, R[0])
    row_at(p, coeffs, cop, lp, 0.5 * (s_a + s_b), RIGHT, pt, w, R[1])
    for c in range(N_COLS):
        R[2, c] = src[0, c]


@_kernel
def _interval(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, code, s_ev, zm,
              ztm):
    """Interval [s_a, s_b] of the table from zeta(s_a) in law 2's branch ``mode``, once the trial RK4
    step on the table's own rows (:func:`_rk4`'s ``code``, ``s_ev``, ``zm``, ``ztm``) did not go
    through plainly; ``var``: carry the variational equation.

    By sub-steps on rows computed between the points where law 2 switches branch of (31) (located, so
    that each RK4 sub-step sees one smooth branch) or where a sub-step had to be shortened (a stage
    value past zeta = 0). Returns (code, s_event, zeta(s_b), zeta at the table's middle point,
    duration, min R_z (interpolated between samples), s of that minimum, natural branch at s_b, d zeta
    / d zeta(0) at s_b and at the middle, dR_z at the minimum), code -1 when the interval went through.
    """
    zero = 0.0 * zeta
    none = zero + np.nan  # no start values carried into _rk4
    zt_start = zt
    s_a = table[ra, C_S].real
    s_b = table[ra + 2, C_S].real
    s_mid = table[ra + 1, C_S].real
    if code != -1 and code != HALVE:
        return code, s_ev, zeta, zeta, zero, np.inf, s_a, mode, zt, zt, zero
    # sub-steps in R (row 0 start, 1 middle, 2 end)
    for c in range(N_COLS):
        R[0, c] = table[ra, c]
        R[1, c] = table[ra + 1, c]
        R[2, c] = table[ra + 2, c]
    dt = zero
    rz_min, s_rz = np.inf, s_a
    drz_min = zero
    zeta_mid = zm
    zt_mid = ztm
    z = zeta
    zt = zt_start
    s_cur = s_a
    s_end = s_b
    for _ in range(MAX_SUBSTEPS):
        (code, s_ev, zb, zm, k0, k3, rz_a, rz_m, rz_b, nat_m, nat_b, ztb, ztm, dra, drm,
         drb, sub_dt, _) = _rk4(R, ROW0, z, zt, lp, law, l_min, l_max, mode, var, none, none)
        if code == HALVE:
            if s_end - s_cur <= SWITCH_STOL:  # zeta is at 0 to round-off: the robot falls back here
                return status.FELL_BACK, s_cur, z, zeta_mid, dt, rz_min, s_rz, mode, zt, zt_mid, drz_min
            s_end = 0.5 * (s_cur + s_end)
            _sub_rows(R, s_cur, s_end, table, NO_ROW, p, coeffs, cop, lp, pt, w)
            continue
        if code != -1:
            return code, s_ev, z, zeta_mid, dt, rz_min, s_rz, mode, zt, zt_mid, drz_min
        switch = has_branches(law) and (nat_m != mode or nat_b != mode)
        if switch:
            s_star, at_b = _switch_point(R, z, zb, zm, k0, k3, lp, law, l_min, l_max, mode, p, coeffs, cop, row, pt,
                                         w)
            if s_star - s_cur <= SWITCH_STOL:  # the switch is at the start: change branch, integrate nothing
                row_at(p, coeffs, cop, lp, s_cur, RIGHT, pt, w, R[0])
                mode = _after_switch(R, z, lp, law, l_min, l_max, mode, s_cur, s_b, p, coeffs, cop, row, pt, w)
                _sub_rows(R, s_cur, s_end, table, ra + 2 if s_end == s_b else -1, p, coeffs, cop, lp, pt, w)
                continue
            s_end = s_star
            _sub_rows_at(R, s_cur, s_end, row, at_b, p, coeffs, cop, lp, pt, w)
            (code, s_ev, zb, zm, k0, k3, rz_a, rz_m, rz_b, nat_m, nat_b, ztb, ztm, dra, drm,
             drb, sub_dt, _) = _rk4(R, ROW0, z, zt, lp, law, l_min, l_max, mode, var, none, none)
            if code == HALVE:
                s_end = 0.5 * (s_cur + s_end)
                _sub_rows(R, s_cur, s_end, table, NO_ROW, p, coeffs, cop, lp, pt, w)
                continue
            if code != -1:
                return code, s_ev, z, zeta_mid, dt, rz_min, s_rz, mode, zt, zt_mid, drz_min
        h = s_end - s_cur
        sub_min, u_min = quadratic_min(rz_a.real, rz_m.real, rz_b.real)
        sub_min = _rz_refined(sub_min, u_min, min(rz_a.real, rz_m.real, rz_b.real), s_cur, h, z, zb, k0, k3, lp, law,
                              l_min, l_max, mode, p, coeffs, cop, row, pt, w, table[ra, C_GL].real)
        if sub_min < rz_min:
            rz_min, s_rz = sub_min, s_cur + u_min * h
            drz_min = quadratic_at(dra, drm, drb, u_min)
        dt += sub_dt
        if s_cur <= s_mid <= s_end:
            zeta_mid = hermite(z, zb, k0, k3, h, (s_mid - s_cur) / h)
            zt_mid = ztm if s_mid == s_cur + 0.5 * h else zt + (ztb - zt) * (s_mid - s_cur) / h  # (records only)
        z = zb
        zt = ztb
        s_cur = s_end
        if s_cur >= s_b:
            return -1, s_b, z, zeta_mid, dt, rz_min, s_rz, nat_b, zt, zt_mid, drz_min
        # on to the interval's end, in the branch that holds from here on (R[2], the row at s_cur: this
        # shortened sub-step ended there, its row computed at that s, so the start's row is a copy)
        for c in range(N_COLS):
            R[0, c] = R[2, c]
        if switch:
            mode = _after_switch(R, z, lp, law, l_min, l_max, mode, s_cur, s_b, p, coeffs, cop, row, pt, w)
        elif has_branches(law):
            mode = nat_b
        s_end = s_b
        row_at(p, coeffs, cop, lp, 0.5 * (s_cur + s_end), RIGHT, pt, w, R[1])
        for c in range(N_COLS):
            R[2, c] = table[ra + 2, c]
    return status.NOT_FINITE, s_cur, z, zeta_mid, dt, rz_min, s_rz, mode, zt, zt_mid, drz_min


@_kernel
def _after_switch(R, z, lp, law, l_min, l_max, mode, s_star, s_b, p, coeffs, cop, row, pt, w):
    """The branch just past a switch at s_star (R[0] is its row): the natural one a little further on
    (the branches' fields agree at the switch, so zeta there is z + probe x the old branch's slope)."""
    slope = _sddot(R, ROW0, z, lp, law, l_min, l_max, mode)[0]
    probe = min(SWITCH_PROBE, 0.5 * (s_b - s_star))
    row_at(p, coeffs, cop, lp, s_star + probe, RIGHT, pt, w, row[0])
    zp = z + probe * slope
    return _row_value(row, ROW0, zp, _speed(zp, law), lp, law, l_min, l_max, NATURAL)[2]


@_kernel
def _failed_trial(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, code, s_ev,
                  zm, ztm):
    """:func:`_interval`'s answer to a trial step that failed, all a law with one branch that does not read
    sdot needs (law 1: never switched, never shortened)."""
    zero = 0.0 * zeta
    return code, s_ev, zeta, zeta, zero, np.inf, table[ra, C_S].real, mode, zt, zt, zero


def _needs_sub_steps(code: int) -> bool:
    """Whether a law's interval can need sub-steps: switches of branch, or a step shortened where its
    sddot reads sdot (LF_BRANCHES, LF_READS_SPEED)."""
    return bool(COMPILED[abs(code)].flags & (LF_BRANCHES | LF_READS_SPEED))


def _law_sub_steps(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, code,
                   s_ev, zm, ztm):
    """:func:`_interval`, or for a law that needs no sub-steps (:func:`_needs_sub_steps`; law 1)
    :func:`_failed_trial`. In jitted code the choice is made when a step is compiled for its literal law
    (numba prunes no branch on a literal int), so law 1's step compiles neither _interval nor law 2's
    switch location: 5-7 CPU s of a cold law-1 analysis."""
    f = _interval if _needs_sub_steps(law) else _failed_trial
    return f(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, code, s_ev, zm, ztm)


def _law_start_mode(table, ra, zeta, lp, law, l_min, l_max, mode):
    """The branch an interval starts in: a law with branches starts in its natural one where ``mode`` is
    MODE_NATURAL, a law without keeps its one mode (and compiles no :func:`_natural_mode`); chosen
    likewise, and inlined (a step's hot loop)."""
    if not COMPILED[abs(law)].flags & LF_BRANCHES or mode != MODE_NATURAL:
        return mode
    return _natural_mode(table, ra, zeta, lp, law, l_min, l_max)


_OVERLOAD_FLAGS = {"error_model": "numpy"}  # the kernels' flags (copwalk.core.jit)


def kernels_code(law) -> int:
    """The literal compile key of a law's numba type, once its kernels are known to be registered."""
    kernels_of(law)
    return law.literal_value


@overload(_law_sub_steps, prefer_literal=True, jit_options=_OVERLOAD_FLAGS)
def _ol_law_sub_steps(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, code,
                      s_ev, zm, ztm):
    f = _interval if _needs_sub_steps(kernels_code(law)) else _failed_trial

    def impl(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, code, s_ev, zm,
             ztm):
        return f(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, code, s_ev, zm,
                 ztm)
    return impl


@overload(_law_start_mode, prefer_literal=True, inline="always", jit_options=_OVERLOAD_FLAGS)
def _ol_law_start_mode(table, ra, zeta, lp, law, l_min, l_max, mode):
    if not kernels_of(law).flags & LF_BRANCHES:
        return lambda table, ra, zeta, lp, law, l_min, l_max, mode: mode

    def start_mode(table, ra, zeta, lp, law, l_min, l_max, mode):
        if mode == MODE_NATURAL:
            return _natural_mode(table, ra, zeta, lp, law, l_min, l_max)
        return mode
    return start_mode


@kernel
def integrate_step(table, lp, law, zeta0, l_min, l_max, record, var, p, coeffs, cop):
    """One single-support step of the zero dynamics from s = 0 with zeta(0) = zeta0.

    ``p``, ``coeffs``, ``cop`` (the robot, path and CoP profile the table was built from) give the
    rows between table points where law 2 switches branch. Returns (status, s_event, zeta(1), duration,
    min R_z, max |R_x / R_z|, max |Gamma|, l min, l max) and, when ``record`` is true, a (rows, N_RC)
    array of the step at every table point reached (NaN-filled past the end). The metrics (friction,
    torque, CoP range) are evaluated only when ``record`` is true; the outcome checks (sdot > 0,
    R_z > 0, finite denominator) always are. With ``var`` false the variational equation is not
    carried (d zeta(1) / d zeta(0) and dR_z come back meaningless; the batch needs neither). Dtype-generic: a complex zeta0 or table carries the
    complex-step derivative of the whole step (branches decided on the real parts).
    """
    wide = 0.0 * zeta0 * table[0, C_S]  # zero of the widest dtype of zeta0 and the table
    rec = np.full((table.shape[0] if record else 0, N_RC), np.nan + wide)
    R, row, pt, w, zp, zt_p = _scratch(table, p, coeffs, wide)
    (code, s_ev, zeta1, t, min_rz, max_fric, max_tq, l_lo, l_hi, zt,
     drz) = _step(table, lp, law, zeta0, l_min, l_max, record, var, p, coeffs, cop, rec, R, row, pt, w, zp, zt_p)
    return code, s_ev, zeta1, t, min_rz, max_fric, max_tq, l_lo, l_hi, rec, zt, drz


@kernel
def _scratch(table, p, coeffs, wide):
    """The step's work arrays: rows of a sub-step (3) and of a probe (1), the path point and the model's
    terms behind a row, the recorded stage values."""
    return (np.empty((3, N_COLS), dtype=table.dtype), np.empty((1, N_COLS), dtype=table.dtype),
            path_scratch(coeffs), np.empty(TB_SIZE + 12, dtype=p.dtype), np.full(3, wide),
            np.full(3, wide))


@inline_kernel
def _advance(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, none, rk):
    """One interval of the step from its RK4 trial ``rk`` (:func:`_rk4`'s values) in ``mode``: the trial
    accepted where nothing happens inside the interval, else its sub-steps (:func:`_interval`). Returns
    (code, s_event, zeta_b, zeta_m, duration, smallest R_z and where, the branch that goes on, zt_b, zt_m,
    dR_z there, the next interval's first stage: sddot and R_z, ``none`` where not carried); code -1
    where the interval went through. The step's loop and the batch's (copwalk.core.zd_batch._lockstep) both
    end an interval here."""
    (code, s_ev, zeta_b, zeta_m, k0, k3, rz_a, rz_m, rz_b, nat_m, nat_b, zt_b, zt_m, dra, drm, drb,
     dt, sdd_b) = rk
    k0_next = none
    rz_next = none
    if code == -1 and (not has_branches(law) or (nat_m == mode and nat_b == mode)):
        s_a = table[ra, C_S].real
        h = table[ra + 2, C_S].real - s_a
        rz_here, u_min = quadratic_min(rz_a.real, rz_m.real, rz_b.real)
        if rz_here < RZ_SAFE * table[ra, C_GL].real:  # (else _rz_refined keeps it: no call on the hot path)
            rz_here = _rz_refined(rz_here, u_min, min(rz_a.real, rz_m.real, rz_b.real), s_a, h, zeta, zeta_b, k0,
                                  k3, lp, law, l_min, l_max, mode, p, coeffs, cop, row, pt, w, table[ra, C_GL].real)
        s_rz = s_a + u_min * h
        drz_here = quadratic_at(dra, drm, drb, u_min) if var else dra  # (dR_z is 0 without the variational equation)
        mode = nat_b
        # the accepted end (law 2's always, others' near take-off), in the branch that goes on: the next
        # interval's first stage (one row apart, the same coefficients for a law that does not read
        # l^d, the only column an end may differ in; checked on s, so a grid whose intervals did not
        # abut would not reuse it)
        n_rows = table.shape[0]
        if (not tracks_cop(law) and ra + 3 < n_rows and table[ra + 3, C_S] == table[ra + 2, C_S]
                and (not phased(law) or table[ra + 3, C_PHASE] == table[ra + 2, C_PHASE])):
            k0_next = sdd_b
            rz_next = rz_b
    else:
        (code, s_ev, zeta_b, zeta_m, dt, rz_here, s_rz, mode, zt_b, zt_m,
         drz_here) = _law_sub_steps(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode,
                                    var, code, s_ev, zeta_m, zt_m)
    return code, s_ev, zeta_b, zeta_m, dt, rz_here, s_rz, mode, zt_b, zt_m, drz_here, k0_next, rz_next


@_kernel
def _step(table, lp, law, zeta0, l_min, l_max, record, var, p, coeffs, cop, rec, R, row, pt, w, zp, zt_p):
    """:func:`integrate_step` in work arrays the caller allocated (``rec``: the recorded step, zero rows
    when not recording), so that it allocates nothing and is compiled without numba's reference
    counting: a step's loop then runs no atomic increments and decrements, and a batch allocates once."""
    n_rows = table.shape[0]
    n_int = n_rows // 3
    wide = 0.0 * zeta0 * table[0, C_S]
    zeta = zeta0
    t = 0.0 * zeta0
    min_rz = np.inf
    max_fric = 0.0
    max_tq = 0.0
    l_lo = np.inf
    l_hi = -np.inf
    if zeta0.real <= 0.0:
        return status.FELL_BACK, 0.0, zeta0, t, min_rz, max_fric, max_tq, l_lo, l_hi, 1.0 + wide, wide
    mode = MODE_NATURAL if has_branches(law) else MODE_FREE  # law 2's branch: read at s = 0
    zt = 1.0 + wide  # d zeta / d zeta(0)
    none = np.nan + zeta0  # _rk4: no start values carried
    k0_next = none
    rz_next = none
    for i in range(n_int):
        ra = 3 * i
        mode = _law_start_mode(table, ra, zeta, lp, law, l_min, l_max, mode)
        # RK4 on the table's own rows; sub-steps (_interval) when something happens inside the interval
        rk = _rk4_inline(table, ra, zeta, zt, lp, law, l_min, l_max, mode, var, k0_next, rz_next)
        (code, s_ev, zeta_b, zeta_m, dt, rz_here, s_rz, mode, zt_b, zt_m, drz_here, k0_next,
         rz_next) = _advance(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var, none,
                             rk)
        if code != -1:
            return code, s_ev, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, zt, drz_here
        if record:
            zp[0] = zeta
            zp[1] = zeta_m
            zp[2] = zeta_b
            zt_p[0] = zt
            zt_p[1] = zt_m
            zt_p[2] = zt_b
            min_rz, max_fric, max_tq, l_lo, l_hi = _record_rows(table, ra, zp, zt_p, lp, law, l_min, l_max, rec,
                                                                min_rz, max_fric, max_tq, l_lo, l_hi)
        if rz_here < min_rz:
            min_rz = rz_here
        if rz_here <= 0.0:
            return status.TOOK_OFF, s_rz, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, zt, drz_here
        if record:
            rec[ra, RC_TIME] = t
            # time at the middle: trapezoid on the first half (plotting only)
            rec[ra + 1, RC_TIME] = t + 0.25 * (table[ra + 2, C_S] - table[ra, C_S]) * (
                1.0 / np.sqrt(2.0 * zeta) + 1.0 / np.sqrt(2.0 * zeta_m))
            rec[ra + 2, RC_TIME] = t + dt
        t += dt
        zeta = zeta_b
        zt = zt_b
    return status.COMPLETED, 1.0, zeta, t, min_rz, max_fric, max_tq, l_lo, l_hi, zt, 0.0 * wide
