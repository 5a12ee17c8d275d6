"""One RK4 step of the zero dynamics over an interval of the table, in a fixed branch of law 2
(:mod:`copwalk.core.zero_dynamics` strings the steps together and handles what happens inside an
interval: law 2's switches of branch, a step that must be shortened).

The step carries the variational equation d zeta / d zeta(0) through the same stages, and returns the
values the step's outcome checks need: R_z at its start, middle and end, and the natural branch of
law 2 there."""

from __future__ import annotations

import numpy as np

from copwalk.core import status
from copwalk.core.interpolants import hermite_zero
from copwalk.core.jit import inline_kernel, nrt_free_jit
from copwalk.core.laws import MODE_FREE
from copwalk.core.zd_table import C_AL, C_DL, C_GL, C_S, _dsdd, _row_rz, _speed, _stage, has_branches, reads_speed

HALVE = -3  # _rk4: a stage value left zeta > 0 in law 2's free branch; shorten the step
RZ_SAFE = 0.05  # R_z above this fraction of m g: the stages' estimates of R_z suffice

# allocation-free: compiled without numba's reference counting (copwalk.core.jit)
_kernel = nrt_free_jit


@_kernel
def _halted(code, s_ev, zeta, k0, zt, mode):
    """:func:`_rk4`'s answer for a step that did not go through."""
    zero = 0.0 * zeta
    return code, s_ev, zeta, zeta, k0, k0, zero, zero, zero, mode, mode, zt, zt, zero, zero, zero, zero, zero + np.nan


def _rk4_stages(R, r0, zeta, sd_a, lp, law, l_min, l_max, mode, k0_in, rz_in):
    """The four stages of :func:`_rk4_step` from row R[r0] (``sd_a`` = sqrt(2 zeta)): (code, s_event, k0,
    R_z at the start, z1, k1, z2, k2, z3, k3, zeta_b), code -1 where the stages went through, else the
    first of what stops them in :func:`_rk4_step`'s order (a singular start, a stage value left zeta > 0
    in the free branch: HALVE, a singular middle or end). Every stage is computed (the values after a
    stop are not read), so that the batch's first pass (:func:`copwalk.core.zd_batch._lockstep`)
    is a short loop body without early exits."""
    h = R[r0 + 2, C_S] - R[r0, C_S]
    s_a = R[r0, C_S].real
    free = reads_speed(law) and mode == MODE_FREE
    if np.isnan(k0_in):
        k0, rz_a, ok0 = _stage(R, r0, zeta, sd_a, lp, law, l_min, l_max, mode)
    else:
        k0, rz_a, ok0 = k0_in, rz_in, True
    z1 = zeta + 0.5 * h * k0
    k1, _, ok1 = _stage(R, r0 + 1, z1, _speed(z1, law), lp, law, l_min, l_max, mode)
    z2 = zeta + 0.5 * h * k1
    k2, _, _ = _stage(R, r0 + 1, z2, _speed(z2, law), lp, law, l_min, l_max, mode)
    z3 = zeta + h * k2
    k3, _, ok3 = _stage(R, r0 + 2, z3, _speed(z3, law), lp, law, l_min, l_max, mode)
    zeta_b = zeta + h * (k0 + 2.0 * k1 + 2.0 * k2 + k3) / 6.0
    code = -1
    s_ev = s_a
    if not ok0:
        code = status.SINGULAR
    elif free and (z1.real <= 0.0 or z2.real <= 0.0 or z3.real <= 0.0):
        code = HALVE
    elif not (ok1 and ok3):
        code = status.SINGULAR
        s_ev = R[r0 + 1, C_S].real
    return code, s_ev, k0, rz_a, z1, k1, z2, k2, z3, k3, zeta_b


def _rk4_close(R, r0, zeta, zt, lp, law, l_min, l_max, mode, var, sd_a, code, s_ev, k0, rz_a, z1, k1, z2, k2, z3,
               k3, zeta_b):
    """:func:`_rk4_step` after its stages (:func:`_rk4_stages`' values): the variational equation, the
    checks, the middle and end values."""
    if code != -1:
        return _halted(code, s_ev, zeta, k0, zt, mode)
    h = R[r0 + 2, C_S] - R[r0, C_S]
    s_a = R[r0, C_S].real
    zero = 0.0 * zeta
    j0 = zero
    kt0 = zero
    kt3 = zero
    zt_b = zt
    if var:  # the stages' d sddot / d zeta (mode is held: no natural branch to read)
        j0 = _dsdd(R, r0, zeta, lp, law, l_min, l_max, mode, mode)
        t1 = zt + 0.5 * h * j0 * zt
        j1 = _dsdd(R, r0 + 1, z1, lp, law, l_min, l_max, mode, mode)
        t2 = zt + 0.5 * h * j1 * t1
        j2 = _dsdd(R, r0 + 1, z2, lp, law, l_min, l_max, mode, mode)
        t3 = zt + h * j2 * t2
        j3 = _dsdd(R, r0 + 2, z3, lp, law, l_min, l_max, mode, mode)
        kt0 = j0 * zt
        kt3 = j3 * t3
        zt_b = zt + h * (kt0 + 2.0 * j1 * t1 + 2.0 * j2 * t2 + kt3) / 6.0
    if not np.isfinite(zeta_b):
        return _halted(status.NOT_FINITE, s_a, zeta, k0, zt, mode)
    u_zero = hermite_zero(zeta.real, zeta_b.real, (h * k0).real, (h * k3).real)
    if u_zero >= 0.0:
        return _halted(status.FELL_BACK, s_a + u_zero * h.real, zeta, k0, zt, mode)
    zeta_m = 0.5 * (zeta + zeta_b) + h * (k0 - k3) / 8.0
    zt_m = 0.5 * (zt + zt_b) + h * (kt0 - kt3) / 8.0
    sd_m = np.sqrt(2.0 * zeta_m)
    sd_b = np.sqrt(2.0 * zeta_b)
    # R_z at the middle and the end: the stages' estimates (O(h^2) off) while the foot presses well on
    # the ground, the accepted values near take-off (law 2 needs them anyway: the branch there)
    rz_m = R[r0 + 1, C_DL] * k1 + R[r0 + 1, C_AL] * 2.0 * z1 + R[r0 + 1, C_GL]
    rz_b = R[r0 + 2, C_DL] * k3 + R[r0 + 2, C_AL] * 2.0 * z3 + R[r0 + 2, C_GL]
    nat_m = mode
    nat_b = mode
    sdd_b = np.nan + zero
    if has_branches(law) or min(rz_a.real, rz_m.real, rz_b.real) < RZ_SAFE * R[r0, C_GL].real:
        _, rz_m, _, nat_m, _ = _row_rz(R, r0 + 1, zeta_m, sd_m, lp, law, l_min, l_max, mode)
        sdd_b, rz_b, _, nat_b, _ = _row_rz(R, r0 + 2, zeta_b, sd_b, lp, law, l_min, l_max, mode)
    # dR_z / d zeta(0) = (Dl d sddot / d zeta + 2 Al) d zeta / d zeta(0)
    drz_a = zero
    drz_m = zero
    drz_b = zero
    if var:
        drz_a = (R[r0, C_DL] * j0 + 2.0 * R[r0, C_AL]) * zt
        drz_m = (R[r0 + 1, C_DL] * _dsdd(R, r0 + 1, zeta_m, lp, law, l_min, l_max, mode, nat_m)
                 + 2.0 * R[r0 + 1, C_AL]) * zt_m
        drz_b = (R[r0 + 2, C_DL] * _dsdd(R, r0 + 2, zeta_b, lp, law, l_min, l_max, mode, nat_b)
                 + 2.0 * R[r0 + 2, C_AL]) * zt_b
    dt = h / 6.0 * (1.0 / sd_a + 4.0 / sd_m + 1.0 / sd_b)
    return (-1, s_a, zeta_b, zeta_m, k0, k3, rz_a, rz_m, rz_b, nat_m, nat_b, zt_b, zt_m, drz_a, drz_m, drz_b, dt,
            sdd_b)


def _rk4_step(R, r0, zeta, zt, lp, law, l_min, l_max, mode, var, k0_in, rz_in):
    """Classical RK4 from row R[r0] to R[r0 + 2] (middle R[r0 + 1]) in a fixed mode.

    ``zt`` is d zeta / d zeta(0) at the start, carried through the same stages when ``var`` is true
    (the variational equation, so the result is the exact derivative of the step; otherwise zt and the
    dR_z come back as zt and 0). Returns (code, s_event, zeta_b, zeta_m, k0, k3, R_z at the start,
    middle and end, natural branch at the middle and the end, zt_b, zt_m, dR_z at the start, middle and
    end, duration by Simpson's rule on 1/sdot), code -1 when the step went through and HALVE when a
    stage value left zeta > 0 in the free branch of a law that reads sdot (law 2's aim (28) needs
    sqrt(2 zeta)):
    the step must be shortened, not failed, since RK4's stage values are not the solution. (On the
    heel or the toe law 2's sddot is affine in zeta, as law 1's, and a stage value past zeta = 0 is
    harmless: halving there would close in on the fall-back point geometrically, never reaching it.)
    zeta_m is the cubic Hermite interpolant's value at the middle. The step falls back where that
    interpolant (4th-order accurate) reaches zero.

    ``k0_in``, ``rz_in``: sddot and R_z at the start when the previous step's end already gave them in
    ``mode`` (law 2's accepted end values, the same numbers to the bit), NaN otherwise. Also returns
    sddot at the end (NaN where it was not computed).
    """
    sd_a = np.sqrt(2.0 * zeta)
    code, s_ev, k0, rz_a, z1, k1, z2, k2, z3, k3, zeta_b = _rk4_stages(R, r0, zeta, sd_a, lp, law, l_min, l_max, mode,
                                                                       k0_in, rz_in)
    return _rk4_close(R, r0, zeta, zt, lp, law, l_min, l_max, mode, var, sd_a, code, s_ev, k0, rz_a, z1, k1, z2, k2,
                      z3, k3, zeta_b)


# one formula, compiled twice: inlined into the step's loop (its hot path: 12 % of law 2's step), called
# from the sub-steps of an interval (rare; inlining it there too would only add compile time); its two
# halves inlined into the two passes of the batch's loop
_rk4_stages = inline_kernel(_rk4_stages)
_rk4_close = inline_kernel(_rk4_close)
_rk4 = _kernel(_rk4_step)
_rk4_inline = inline_kernel(_rk4_step)
