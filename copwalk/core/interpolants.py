"""The step's interpolants in s, for the zero dynamics' exact outcome checks
(:mod:`copwalk.core.zero_dynamics`): the cubic Hermite interpolant of zeta on an RK4 step, its first
zero (the fall-back point), and the parabola through three samples of R_z (its minimum, and its value
at a fraction of the step). Small pure kernels over scalars."""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import nrt_free_jit


@nrt_free_jit
def hermite_stays_positive(za, zb, dza, dzb):
    """True where the cubic Hermite interpolant (values za, zb, derivatives dza, dzb per unit u) plainly
    stays positive on [0, 1]: the value weights sum to 1 and the slope weights are at most 4/27 < 0.15 in
    size, so the cubic is above min(za, zb) - 0.15 (|dza| + |dzb|); the margin 1e-12 (za + zb) keeps the
    rounding of :func:`hermite_zero`'s own evaluations from mattering (it answers -1 there too). Small
    enough to be inlined with :func:`hermite_zero` into the step, which asks on every interval (a call
    of the whole search per interval cost 9 % of law 2's step: benchmarks/bench_ab.py)."""
    return za > 0.0 and zb > 0.0 and min(za, zb) > 0.15 * (abs(dza) + abs(dzb)) + 1e-12 * (za + zb)


@nrt_free_jit
def hermite_zero(za, zb, dza, dzb):
    """First u in [0, 1] where the cubic Hermite interpolant (values za, zb, derivatives dza, dzb per
    unit u) reaches zero, or -1 if it stays positive. Small, so that LLVM inlines it into the step; the
    search behind the bound is not (long, and rare)."""
    return -1.0 if hermite_stays_positive(za, zb, dza, dzb) else _hermite_zero_search(za, zb, dza, dzb)


@nrt_free_jit
def _hermite_zero_search(za, zb, dza, dzb):
    """:func:`hermite_zero` by search: the interpolant's minimum from the roots of its derivative, then
    bisection for the first zero before it."""
    if zb <= 0.0:
        lo, hi = 0.0, 1.0
    else:
        a = 6.0 * za + 3.0 * dza - 6.0 * zb + 3.0 * dzb
        b = -6.0 * za - 4.0 * dza + 6.0 * zb - 2.0 * dzb
        c = dza
        u_min = -1.0
        if a != 0.0:
            disc = b * b - 4.0 * a * c
            if disc >= 0.0:
                sq = np.sqrt(disc)
                for u in ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)):
                    if 0.0 < u < 1.0 and (u_min < 0.0 or hermite(za, zb, dza, dzb, 1.0, u)
                                          < hermite(za, zb, dza, dzb, 1.0, u_min)):
                        u_min = u
        elif b != 0.0 and 0.0 < -c / b < 1.0:
            u_min = -c / b
        if u_min < 0.0 or hermite(za, zb, dza, dzb, 1.0, u_min) > 0.0:
            return -1.0
        lo, hi = 0.0, u_min
    for _ in range(60):  # bisection for the first zero in [lo, hi]
        mid = 0.5 * (lo + hi)
        if hermite(za, zb, dza, dzb, 1.0, mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return hi


@nrt_free_jit
def quadratic_min(ra, rm, rb):
    """(minimum, its fraction u of the step) of the parabola through (0, ra), (1/2, rm), (1, rb): the
    smallest normal reaction on the step, between its samples too."""
    best, u_best = ra, 0.0
    if rm < best:
        best, u_best = rm, 0.5
    if rb < best:
        best, u_best = rb, 1.0
    a = 2.0 * ra - 4.0 * rm + 2.0 * rb
    b = -3.0 * ra + 4.0 * rm - rb
    if a > 0.0:
        u = -b / (2.0 * a)
        if 0.0 < u < 1.0:
            v = ra + u * (b + a * u)
            if v < best:
                best, u_best = v, u
    return best, u_best


@nrt_free_jit
def quadratic_at(ra, rm, rb, u):
    """The parabola through (0, ra), (1/2, rm), (1, rb) at u."""
    return ra + u * ((-3.0 * ra + 4.0 * rm - rb) + u * (2.0 * ra - 4.0 * rm + 2.0 * rb))


@nrt_free_jit
def hermite(za, zb, k0, k3, h, u):
    """The step's cubic Hermite interpolant of zeta at the fraction u of the step."""
    u2 = u * u
    u3 = u2 * u
    return ((2 * u3 - 3 * u2 + 1) * za + (u3 - 2 * u2 + u) * h * k0 + (-2 * u3 + 3 * u2) * zb
            + (u3 - u2) * h * k3)


@nrt_free_jit
def quadratic_root(f0, fm, f1):
    """Inverse quadratic interpolation: where the quadratic u(f) through (f0, 0), (fm, 1/2), (f1, 1) is at
    f = 0 (NaN where two f agree)."""
    if f0 == fm or fm == f1 or f0 == f1:
        return np.nan
    return 0.5 * f0 * f1 / ((fm - f0) * (fm - f1)) + f0 * fm / ((f1 - f0) * (f1 - fm))
