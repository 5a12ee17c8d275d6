"""Law 1's zero dynamics over a stretch of path in closed form: the map zeta(s_end) = E zeta0 + F and the
interval of zeta0 that survives the stretch, per path; per zeta0 a comparison (issue 27).

With the CoP held at l^d(s) (law 1, eq. 22) the zero dynamics in zeta = sdot^2 / 2 is affine,

    zeta' = a(s) zeta + b(s),  a = -2 (A0 + l Al) / (D0 + l Dl),  b = -(G0 + l Gl) / (D0 + l Dl),

(the columns of :mod:`copwalk.core.zd_table`), so zeta(s) = e^{A(s)} (zeta0 + G(s)) with A = int_0^s a and
G = int_0^s e^{-A} b. A, G are computed by spectral (Chebyshev, first kind) quadrature on each smooth piece
of the stretch (l^d's breaks cut it; across one the interpolant would converge only algebraically), from
the table at the pieces' nodes alone. Everything the RK4 step checks (:mod:`copwalk.core.zero_dynamics`
with :func:`copwalk.problem.rough.RoughMap._seg` on top) is then affine in zeta0 at every s:

    zeta = E(s) zeta0 + F(s),  R_z = P(s) zeta0 + Q(s),  R_x = U(s) zeta0 + V(s)

(sddot = a zeta + b, R_z = Dl sddot + 2 Al zeta + Gl, R_x = RX1 sddot + 2 RX2 zeta), and E, F, P, Q, U, V
at the grid's check points come from the pieces' interpolants. Per interval of the grid (the RK4 step's
unit, 3 rows: start, middle, end) each check is a bound on zeta0:

- fell back (zeta reaches 0 inside the interval, the RK4 step's Hermite test): zeta0 <= max -F/E;
- took off (the smallest R_z over the interval, the RK4 step's parabola refined at its vertex): the
  continuous extremum of -Q/P, located by parabolas on the interpolants;
- with a friction limit mu, slipped at a row: mu R_z - |R_x| <= 0, two half-lines per row (rows only,
  as the recorded step is checked).

The verdict for a zeta0 is that of the first interval whose bounds it fails (fell back first inside an
interval, as the RK4 step tests it first; with a friction limit a take-off or a slip is SLIPPED, except
where R_z <= 0 at the stretch's first row: TOOK_OFF, RoughMap's start rule). Prefix extrema of the
intervals' bounds make it a binary search; inside the global interval it is one comparison.

A path's record is a flat float64 vector (offsets ``H_*``; the intervals' arrays after them). The
quadrature's error is estimated from the Chebyshev coefficients' tail of a and e^{-A} b (plus a rounding
term): ``H_ERR_A`` bounds the absolute error of A(s_end) (the relative error of E), ``H_ERR_G`` that of
G(s_end); zeta(s_end) is then off by at most zeta (H_ERR_A + H_ERR_G / (zeta0 + G)) relative
(:func:`zeta_error`); ``H_ERR_T`` estimates the interpolants' relative error at the check points (their
tails), so the bounds'. ``H_OK`` is 0 where the closed form does not apply (a denominator D0 + l Dl that
vanishes or changes sign at the nodes, a toe-roll row, or an estimate above ERR_TOL): use the RK4 step.

The bounds are the continuous ones: RK4 on 500 intervals per unit puts its thresholds within 6e-10
(relative) of them, on 4000 within 1.1e-12 (tests/core/test_zd_affine.py). Entry points:
:func:`affine_grid` (Python, once per grid), :func:`path_record` (per path), :func:`verdict` (per zeta0);
:class:`copwalk.problem.rough_affine.AffineStretch` is the adapter from a RoughMap's landing.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from copwalk.core import status
from copwalk.core.biped import TB_SIZE
from copwalk.core.jit import kernel
from copwalk.core.path import PT_SIZE
from copwalk.core.toe import PHASE_TOE
from copwalk.core.zd_table import (C_A0, C_AL, C_D0, C_DL, C_G0, C_GL, C_LD, C_PHASE, C_RX1, C_RX2, N_COLS,
                                   table_row)

N_NODES = 32  # Chebyshev nodes per smooth piece (24 leave the take-off bound 1.6e-9 off at h = 12.7 mm)
ERR_TOL = 1e-12  # H_OK: the estimated errors of A and G (relative to int |e^-A b|) below this
ALIAS = 8.0  # the quadrature error's factor on tail / N^2 (path_record)
REFINE = 1.0 / 64.0  # the second parabola's half-width, in units of the interval
# the record's header
H_OK = 0
H_E = 1  # zeta(s_end) = E zeta0 + F
H_F = 2
H_LO = 3  # zeta0 in (LO, HI): every check passes
H_HI = 4
H_ERR_A = 5
H_ERR_G = 6
H_G = 7  # G(s_end) (F = E G)
H_MU = 8  # the friction limit (inf: none)
H_P0 = 9  # R_z at the first row: P0 zeta0 + Q0 (the start rule)
H_Q0 = 10
H_N = 11  # intervals
H_ERR_T = 12  # the interpolants' relative error at the check points (the bounds' accuracy): their tails
H_SIZE = 13
# the intervals' arrays, each n long, from H_SIZE: fell-back bound, the others' bounds, prefix extrema
A_FB = 0
A_LO = 1
A_HI = 2
A_CLO = 3
A_CHI = 4
N_ARR = 5
# functions interpolated at the check points (rows of a per-piece buffer)
F_E = 0
F_F = 1
F_P = 2
F_Q = 3
F_U = 4
F_V = 5
N_FUN = 6


class AffineGrid(NamedTuple):
    """What the closed form needs of a stretch's grid, whatever the path (built once per grid:
    :func:`affine_grid`). Pieces p = 0..P-1 between l^d's breaks; points are each piece's knots and
    interval midpoints (2 n_p + 1; a break is a point of both pieces, its two one-sided limits)."""

    nodes: np.ndarray  # (P, N) s of each piece's Chebyshev nodes, ascending
    half: np.ndarray  # (P,) half-lengths of the pieces
    u: np.ndarray  # (N,) the nodes on [-1, 1]
    bary: np.ndarray  # (N,) barycentric weights of u
    cumint: np.ndarray  # (N, N) values at the nodes -> int_{-1}^{u_j} of the interpolant
    weights: np.ndarray  # (N,) values at the nodes -> int_{-1}^{1} of the interpolant
    to_cheb: np.ndarray  # (N, N) values at the nodes -> Chebyshev coefficients
    interp: np.ndarray  # (M, N) values at a point's piece's nodes -> value at point m (row m)
    pt_start: np.ndarray  # (P + 1,) int64: piece p's points are [pt_start[p], pt_start[p + 1])
    pt_s: np.ndarray  # (M,) the points' s


class ChebOperator(NamedTuple):
    """The n-node operators on [-1, 1], whatever the stretch (:func:`cheb_operator`)."""

    u: np.ndarray  # (n,) first-kind Chebyshev nodes, ascending
    bary: np.ndarray  # (n,) their barycentric weights
    cumint: np.ndarray  # (n, n) values at the nodes -> int_{-1}^{u_j} of the interpolant
    weights: np.ndarray  # (n,) values at the nodes -> int_{-1}^{1} of the interpolant
    to_cheb: np.ndarray  # (n, n) values at the nodes -> Chebyshev coefficients


def cheb_operator(n: int) -> ChebOperator:
    """The :class:`ChebOperator` of n nodes (the same for every grid: its caller keeps it)."""
    cheb = np.polynomial.chebyshev
    u = np.cos(np.pi * (np.arange(n)[::-1] + 0.5) / n)  # ascending
    k = np.arange(n)[::-1]
    bary = (-1.0) ** k * np.sin(np.pi * (k + 0.5) / n)
    to_cheb = np.linalg.inv(cheb.chebvander(u, n - 1))
    ints = cheb.chebint(to_cheb, lbnd=-1, axis=0)  # column j: the integral of cardinal function j
    cumint = cheb.chebvander(u, n) @ ints
    weights = (cheb.chebvander(np.ones(1), n) @ ints)[0]
    return ChebOperator(u, bary, np.ascontiguousarray(cumint), weights, np.ascontiguousarray(to_cheb))


def bary_matrix(x: np.ndarray, u: np.ndarray, bary: np.ndarray) -> np.ndarray:
    """The barycentric interpolation matrix (len(x), len(u)) from values at the Chebyshev nodes ``u`` (their
    weights ``bary``) to the points ``x`` of [-1, 1]; a point on a node takes that node's value exactly."""
    d = x[:, None] - u[None, :]
    on = d == 0.0
    d[on] = 1.0
    c = bary[None, :] / d
    c /= c.sum(axis=1, keepdims=True)
    hit = on.any(axis=1)
    c[hit] = on[hit].astype(float)
    return c


def affine_grid(knots: np.ndarray, breaks: np.ndarray, n: int = N_NODES,
                op: ChebOperator | None = None) -> AffineGrid:
    """The :class:`AffineGrid` of a stretch on the grid ``knots`` (the RK4 step's interval ends) cut at
    ``breaks`` (l^d's, each a knot; those outside (knots[0], knots[-1]) are ignored); ``op``: the
    n-node operator (:func:`cheb_operator`, built here if not given)."""
    knots = np.asarray(knots, float)
    inner = [b for b in np.asarray(breaks, float) if knots[0] < b < knots[-1]]
    cuts = [0] + [int(np.argmin(np.abs(knots - b))) for b in inner] + [knots.shape[0] - 1]
    for b, c in zip(inner, cuts[1:-1]):
        if abs(knots[c] - b) > 1e-12:
            raise ValueError(f"l^d's break {b!r} is not a knot of the grid")
    op = cheb_operator(n) if op is None else op
    if op.u.shape[0] != n:
        raise ValueError(f"an operator of {op.u.shape[0]} nodes for a grid of {n}")
    u, bary, cumint, weights, to_cheb = op
    nodes, half, pts, starts = [], [], [], [0]
    for c0, c1 in zip(cuts[:-1], cuts[1:]):
        kn = knots[c0 : c1 + 1]
        a, b = kn[0], kn[-1]
        nodes.append(0.5 * (a + b) + 0.5 * (b - a) * u)
        half.append(0.5 * (b - a))
        p = np.empty(2 * (kn.shape[0] - 1) + 1)
        p[0::2] = kn
        p[1::2] = 0.5 * (kn[:-1] + kn[1:])
        pts.append(p)
        starts.append(starts[-1] + p.shape[0])
    interp = np.empty((starts[-1], n))
    for i, p in enumerate(pts):
        interp[starts[i] : starts[i + 1]] = bary_matrix((p - (knots[cuts[i]] + half[i])) / half[i], u, bary)
    return AffineGrid(np.ascontiguousarray(nodes), np.array(half), u, bary, cumint,
                      weights, to_cheb, np.ascontiguousarray(interp),
                      np.array(starts, dtype=np.int64), np.concatenate(pts))


def record_size(grid: AffineGrid) -> int:
    """The length of a path's record on ``grid``."""
    return H_SIZE + N_ARR * ((grid.pt_s.shape[0] - grid.pt_start.shape[0] + 1) // 2)


@kernel
def _bary(grid, p, vals, x):
    """The interpolant of ``vals`` (at piece p's nodes) at s = x."""
    t = (x - grid.nodes[p, 0]) / grid.half[p] + grid.u[0]
    num = 0.0
    den = 0.0
    for k in range(vals.shape[0]):
        d = t - grid.u[k]
        if d == 0.0:
            return vals[k]
        c = grid.bary[k] / d
        num += c * vals[k]
        den += c
    return num / den


@kernel
def _bound_at(grid, p, f, x, kind):
    """The bound a check puts on zeta0 at s = x (kind 0: fell back, -F/E; 1: took off, -Q/P)."""
    if kind == 0:
        return -_bary(grid, p, f[:, F_F], x) / _bary(grid, p, f[:, F_E], x)
    return -_bary(grid, p, f[:, F_Q], x) / _bary(grid, p, f[:, F_P], x)


@kernel
def _vertex(ya, ym, yb):
    """The vertex u of the parabola through (0, ya), (1/2, ym), (1, yb) where it is a maximum, else NaN."""
    a = 2.0 * ya - 4.0 * ym + 2.0 * yb
    b = -3.0 * ya + 4.0 * ym - yb
    if a < 0.0:
        return -b / (2.0 * a)
    return np.nan


@kernel
def _extremum(grid, p, f, kind, sign, s_a, h, ya, ym, yb):
    """The largest of sign x bound over [s_a, s_a + h] (sign -1: the smallest bound), from its values at
    the interval's rows and, where their parabola peaks inside, the interpolants at its vertex and at a
    second parabola's (the continuous extremum to round-off where it is inside the interval)."""
    best = max(ya, ym, yb)
    u = _vertex(ya, ym, yb)
    d = REFINE
    for _ in range(3):
        if not 0.0 < u < 1.0:
            break
        lo = max(u - d, 0.0)
        hi = min(u + d, 1.0)
        y0 = sign * _bound_at(grid, p, f, s_a + lo * h, kind)
        y1 = sign * _bound_at(grid, p, f, s_a + 0.5 * (lo + hi) * h, kind)
        y2 = sign * _bound_at(grid, p, f, s_a + hi * h, kind)
        best = max(best, y0, y1, y2)
        u = lo + _vertex(y0, y1, y2) * (hi - lo)
        d *= REFINE
    return best


@kernel
def _half_line(c1, c0, lo, hi):
    """(lo, hi) narrowed by the check c1 zeta0 + c0 > 0."""
    if c1 > 0.0:
        lo = max(lo, -c0 / c1)
    elif c1 < 0.0:
        hi = min(hi, -c0 / c1)
    elif not c0 > 0.0:
        lo = np.inf
    return lo, hi


@kernel
def _nodes_into(grid, q, pw, coeffs, cop, lp, row, pt, w, a, eb, f, A0, G0):
    """Piece q's nodes: a, e^{-A} b and the six functions at its nodes into ``a``, ``eb``, ``f`` (from A,
    G at the piece's start); returns (A, G at its end, ok: no singular or toe-roll node, den's sign)."""
    n = grid.u.shape[0]
    half = grid.half[q]
    b = np.empty(n)
    al = np.empty(n)
    be = np.empty(n)
    ga = np.empty(n)
    de = np.empty(n)
    sign = 0.0
    ok = True
    for k in range(n):
        table_row(pw, coeffs, cop, lp, grid.nodes[q, k], 0, pt, w, row)
        l = row[C_LD]
        den = row[C_D0] + l * row[C_DL]
        if den == 0.0 or row[C_PHASE] == PHASE_TOE or (sign != 0.0 and den * sign < 0.0):
            ok = False
        sign = den
        a[k] = -2.0 * (row[C_A0] + l * row[C_AL]) / den
        b[k] = -(row[C_G0] + l * row[C_GL]) / den
        al[k] = row[C_DL] * a[k] + 2.0 * row[C_AL]  # R_z = al zeta + be
        be[k] = row[C_DL] * b[k] + row[C_GL]
        ga[k] = row[C_RX1] * a[k] + 2.0 * row[C_RX2]  # R_x = ga zeta + de
        de[k] = row[C_RX1] * b[k]
    A_end = A0
    for k in range(n):
        A = A0
        for j in range(n):
            A += half * grid.cumint[k, j] * a[j]
        E = math.exp(A)
        eb[k] = b[k] / E
        f[k, F_E] = E
        A_end += half * grid.weights[k] * a[k]
    G_end = G0
    for k in range(n):
        G = G0
        for j in range(n):
            G += half * grid.cumint[k, j] * eb[j]
        G_end += half * grid.weights[k] * eb[k]
        E = f[k, F_E]
        f[k, F_F] = E * G
        f[k, F_P] = al[k] * E
        f[k, F_Q] = al[k] * E * G + be[k]
        f[k, F_U] = ga[k] * E
        f[k, F_V] = ga[k] * E * G + de[k]
    return A_end, G_end, ok


@kernel
def _tail(grid, vals):
    """The Chebyshev coefficients' tail of ``vals`` at the nodes: |c_{N-1}| + |c_{N-2}|."""
    n = vals.shape[0]
    out = 0.0
    for i in range(n - 2, n):
        c = 0.0
        for k in range(n):
            c += grid.to_cheb[i, k] * vals[k]
        out += abs(c)
    return out


@kernel
def path_record(grid, pw, coeffs, cop, lp, mu, rec):
    """The record (``H_*``) of the path ``coeffs`` (robot ``pw``, CoP ``cop``, law ``lp``: law 1's) on
    ``grid`` with the friction limit ``mu`` (inf: none) into ``rec`` (:func:`record_size`)."""
    n = grid.u.shape[0]
    n_pc = grid.half.shape[0]
    m = grid.pt_s.shape[0]
    n_int = (m - n_pc) // 2
    pt = np.empty(PT_SIZE)
    w = np.empty(TB_SIZE + 12)
    row = np.empty(N_COLS)
    a = np.empty(n)
    eb = np.empty(n)
    f = np.empty((n_pc, n, N_FUN))
    vals = np.empty((m, N_FUN))  # the functions at the check points
    eps = np.finfo(np.float64).eps
    A = 0.0
    G = 0.0
    err_a = 0.0
    err_g = 0.0
    mass_a = 0.0  # int |a|, int |e^-A b|: the rounding terms' and the tolerance's scales
    mass_g = 0.0
    err_t = 0.0
    ok = True
    for q in range(n_pc):
        A1, G1, ok_q = _nodes_into(grid, q, pw, coeffs, cop, lp, row, pt, w, a, eb, f[q], A, G)
        ok = ok and ok_q
        half = grid.half[q]
        ma = 0.0
        mg = 0.0
        for k in range(n):
            ma += half * grid.weights[k] * abs(a[k])
            mg += half * grid.weights[k] * abs(eb[k])
        # the quadrature on N first-kind nodes aliases c_{N+j} T_{N+j} onto -c_{N-j} T_{N-j}: the integral
        # errs by |c_{N+j}| |I_{N+j} + I_{N-j}| <~ 4 / N^2 each (I_k = int T_k); the tail's level from its
        # last two kept terms (twice, for the terms beyond), plus the sum's rounding; A's error moves every
        # later e^-A b with it
        ea = ALIAS * half * _tail(grid, a) / (n * n) + n * eps * ma
        err_g += err_a * mg + ALIAS * half * _tail(grid, eb) / (n * n) + n * eps * mg
        err_a += ea
        mass_a += ma
        mass_g += mg
        A, G = A1, G1
        for c in range(N_FUN):
            big = 0.0
            for k in range(n):
                big = max(big, abs(f[q, k, c]))
            err_t = max(err_t, 2.0 * _tail(grid, f[q, :, c]) / big if big > 0.0 else 0.0)
        j0 = grid.pt_start[q]
        j1 = grid.pt_start[q + 1]
        np.dot(grid.interp[j0:j1], f[q], vals[j0:j1])  # the points' values (BLAS: 5x a loop here)
    E = math.exp(A)
    rec[H_E] = E
    rec[H_F] = E * G
    rec[H_G] = G
    rec[H_ERR_A] = err_a
    rec[H_ERR_G] = err_g
    rec[H_MU] = mu
    rec[H_ERR_T] = err_t + n * eps  # (the bounds' own rounding: ratios of N-term sums)
    rec[H_N] = n_int
    rec[H_P0] = vals[0, F_P]
    rec[H_Q0] = vals[0, F_Q]
    rec[H_OK] = 1.0 if ok and err_a <= ERR_TOL and err_g <= ERR_TOL * mass_g else 0.0
    fb = rec[H_SIZE + A_FB * n_int : H_SIZE + (A_FB + 1) * n_int]
    olo = rec[H_SIZE + A_LO * n_int : H_SIZE + (A_LO + 1) * n_int]
    ohi = rec[H_SIZE + A_HI * n_int : H_SIZE + (A_HI + 1) * n_int]
    clo = rec[H_SIZE + A_CLO * n_int : H_SIZE + (A_CLO + 1) * n_int]
    chi = rec[H_SIZE + A_CHI * n_int : H_SIZE + (A_CHI + 1) * n_int]
    y = np.empty(3)
    i = 0
    run_lo = -np.inf
    run_hi = np.inf
    for q in range(n_pc):
        j0 = grid.pt_start[q]
        for jj in range((grid.pt_start[q + 1] - j0) // 2):
            j = j0 + 2 * jj
            s_a = grid.pt_s[j]
            h = grid.pt_s[j + 2] - s_a
            for r in range(3):
                y[r] = -vals[j + r, F_F] / vals[j + r, F_E]
            fb[i] = max(y[0], y[1], y[2])
            if 0.0 < _vertex(y[0], y[1], y[2]) < 1.0:  # (a call passes the grid's arrays: only where needed)
                fb[i] = _extremum(grid, q, f[q], 0, 1.0, s_a, h, y[0], y[1], y[2])
            lo = -np.inf
            hi = np.inf
            pos = vals[j, F_P] > 0.0 and vals[j + 1, F_P] > 0.0 and vals[j + 2, F_P] > 0.0
            neg = vals[j, F_P] < 0.0 and vals[j + 1, F_P] < 0.0 and vals[j + 2, F_P] < 0.0
            for r in range(3):
                y[r] = -vals[j + r, F_Q] / vals[j + r, F_P]
                lo, hi = _half_line(vals[j + r, F_P], vals[j + r, F_Q], lo, hi)
            if pos and 0.0 < _vertex(y[0], y[1], y[2]) < 1.0:  # R_z > 0 above the bound: its largest inside
                lo = max(lo, _extremum(grid, q, f[q], 1, 1.0, s_a, h, y[0], y[1], y[2]))
            elif neg and 0.0 < _vertex(-y[0], -y[1], -y[2]) < 1.0:  # below it: its smallest
                hi = min(hi, -_extremum(grid, q, f[q], 1, -1.0, s_a, h, -y[0], -y[1], -y[2]))
            if mu < np.inf:  # the cone mu R_z - |R_x| > 0 at the rows: both of its faces
                for r in range(3):
                    pz = mu * vals[j + r, F_P]
                    qz = mu * vals[j + r, F_Q]
                    lo, hi = _half_line(pz - vals[j + r, F_U], qz - vals[j + r, F_V], lo, hi)
                    lo, hi = _half_line(pz + vals[j + r, F_U], qz + vals[j + r, F_V], lo, hi)
            olo[i] = lo
            ohi[i] = hi
            run_lo = max(run_lo, fb[i], lo)
            run_hi = min(run_hi, hi)
            clo[i] = run_lo
            chi[i] = run_hi
            i += 1
    rec[H_LO] = run_lo
    rec[H_HI] = run_hi


@kernel
def _first_at_least(x, v):
    """The first i with x[i] >= v in a non-decreasing x (x.shape[0] if none)."""
    lo = 0
    hi = x.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if x[mid] >= v:
            hi = mid
        else:
            lo = mid + 1
    return lo


@kernel
def verdict(rec, zeta0):
    """(code, zeta(s_end)) of the stretch from zeta0 by its record, as RoughMap._seg(table, coeffs, zeta0,
    start=True) (zeta(s_end) NaN unless COMPLETED)."""
    if not zeta0 > 0.0:
        return status.FELL_BACK, np.nan
    if rec[H_LO] < zeta0 < rec[H_HI]:
        return status.COMPLETED, rec[H_E] * zeta0 + rec[H_F]
    n = int(rec[H_N])
    clo = rec[H_SIZE + A_CLO * n : H_SIZE + (A_CLO + 1) * n]
    chi = rec[H_SIZE + A_CHI * n : H_SIZE + (A_CHI + 1) * n]
    i = _first_at_least(clo, zeta0)
    lo = 0
    hi = n  # the first with chi <= zeta0 (chi non-increasing)
    while lo < hi:
        mid = (lo + hi) // 2
        if chi[mid] <= zeta0:
            hi = mid
        else:
            lo = mid + 1
    i = min(i, lo)
    if i >= n:  # rounding between the prefix extrema and the global bounds: none failed
        return status.COMPLETED, rec[H_E] * zeta0 + rec[H_F]
    if zeta0 <= rec[H_SIZE + A_FB * n + i]:
        return status.FELL_BACK, np.nan
    if rec[H_MU] < np.inf and not (i == 0 and not rec[H_P0] * zeta0 + rec[H_Q0] > 0.0):
        return status.SLIPPED, np.nan
    return status.TOOK_OFF, np.nan


def zeta_error(rec: np.ndarray, zeta0: float) -> float:
    """The estimated relative error of zeta(s_end) from zeta0 (``H_ERR_A``, ``H_ERR_G``)."""
    return float(rec[H_ERR_A] + rec[H_ERR_G] / abs(zeta0 + rec[H_G]) + 4.0 * np.finfo(float).eps)
