"""A corrected path's zero-dynamics table from its rows at Chebyshev nodes, with its error estimate (issue 27).

The reduced rough-ground map (copwalk.problem.rough) needs, per foothold height, the table
(:func:`copwalk.core.zd_table.build_table`) of the corrected path q^d + q_c over [0, s_c] at the fine
grid's points (3 an interval): for law 2, ~500 distinct points, one model evaluation (two calls of the
model's terms) each, the map's largest cost. The columns split in two:

- the path's **model columns** (``MODEL_COLS``: D0, Dl, A0, Al, G0, R_x's and the torques'): functions of
  q, q', q'' of the one polynomial path, so analytic in s over the whole stretch (l^d does not enter them,
  its breaks cut nothing): interpolated from the rows at ``n`` first-kind Chebyshev nodes of [0, s_c], one
  matrix product to every point;
- the **path-independent columns** (s, l^d with its side at a break, m g, law 2's target and its slope, the
  sub-phase): the same for every height, so copied from a table the map builds once (``base``);

and the held-CoP columns (30) (C_UH*, C_UT*) are computed from the interpolated ones by the kernel
``build_table`` uses (``zd_table._held_cop``).

The **error estimate** (returned; the caller uses the exact table where it is above its tolerance): for
each model column, ALIAS times its Chebyshev coefficients' tail |c_{n-1}| + |c_{n-2}| plus the
interpolation's rounding, n eps max|column| (absolute; the columns are entire functions of s, whose
coefficients fall geometrically, so the tail bounds the rest), relative to the column's largest value; for
the held columns that error carried through U1 = -2 (A0 + l Al) / den, U0 = -(G0 + l Gl) / den, den = D0 + l Dl,
row by row (inf where |den| is within its error of 0: the law's singular-row test needs the exact zero).
The largest of these is the estimate (over the columns interpolated: all, or ``RUN_COLS``, the ones a run
of the zero dynamics reads, the torques then NaN). tests/problem/test_rough_cheb.py holds it against the
exact table (every column's error below it) and the map against the exact-table map.

The same interpolant gives a row anywhere on the stretch (:func:`cheb_row`, from :class:`ChebRows`): law 2's
switches of branch compute rows between table points, and on an interpolated table they read these instead
of the path's model (:func:`row_at`, chosen by type when a step is compiled), within the same estimate.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from numba import types
from numba.core.errors import TypingError
from numba.extending import overload

from copwalk.core.biped import P_G, P_LMAX, P_LMIN, P_MASS, TB_SIZE
from copwalk.core.jit import kernel
from copwalk.core.path import PT_SIZE
from copwalk.core.zd_affine import bary_matrix
from copwalk.core.zd_table import (C_A0, C_AL, C_D0, C_DL, C_G0, C_GL, C_RX1, C_RX2, C_TQ0, C_TQ1, C_TQ2, C_UH0,
                                   C_UH1, C_UT0, C_UT1, N_COLS, _held_cop, held_cops, model_row, path_free_row,
                                   table_row)

# the columns that depend on the path (interpolated); every other column is the base table's
MODEL_COLS = np.array([C_D0, C_DL, C_A0, C_AL, C_G0, C_RX1, C_RX2] + list(range(C_TQ1, C_TQ1 + 5))
                      + list(range(C_TQ2, C_TQ2 + 5)) + list(range(C_TQ0, C_TQ0 + 5)), dtype=np.int64)
# the estimate's positions of D0, Dl, A0, Al, G0 in MODEL_COLS (and in any grid's ``cols``)
_I_D0, _I_DL, _I_A0, _I_AL, _I_G0 = 0, 1, 2, 3, 4
# the model columns a run of the zero dynamics reads, recorded or not, but for the torques (the rough-ground
# map's, which holds no actuator limit): a grid on these leaves the torques NaN, at a third of the cost
RUN_COLS = MODEL_COLS[:7].copy()
# those an unrecorded run reads (the rough-ground map's without a friction limit: R_x is read only by the slip rule
# on a recorded step): R_x NaN too
STEP_COLS = MODEL_COLS[:5].copy()
_HELD = np.array([C_UH1, C_UH0, C_UT1, C_UT0], dtype=np.int64)
ALIAS = 4.0  # the truncation error's factor on the coefficients' tail
N_NODES = 24  # nodes of the stretch (the model columns' tails ~1e-15 relative on the chain's footholds)


class ChebTableGrid(NamedTuple):
    """What the interpolated table needs of a stretch's points, whatever the path (:func:`cheb_table_grid`)."""

    nodes: np.ndarray  # (n,) s of the Chebyshev nodes of [a, b], ascending
    to_cheb: np.ndarray  # (n, n) values at the nodes -> Chebyshev coefficients
    interp: np.ndarray  # (n, m) values at the nodes -> values at the m distinct points (its transpose)
    pt_of_row: np.ndarray  # (rows,) int64: each table row's distinct point
    base: np.ndarray  # (rows, N_COLS) the path-independent columns (the rest overwritten, or NaN: not in cols)
    cols: np.ndarray  # int64: the model columns interpolated (MODEL_COLS or its first ones, RUN_COLS)
    u: np.ndarray  # (n,) the nodes on [-1, 1]
    bary: np.ndarray  # (n,) their barycentric weights
    span: np.ndarray  # (2,) the stretch's middle and half-length: s = mid + half u


class ChebRows(NamedTuple):
    """A path's rows anywhere on a stretch from its model columns at the Chebyshev nodes (:func:`cheb_row`): what a
    step on an interpolated table is given in place of the path's coefficients, so that the rows it computes
    between table points (law 2's switches of branch) come from the same interpolant as the table's own."""

    u: np.ndarray
    bary: np.ndarray
    span: np.ndarray
    vals: np.ndarray  # (n, len(cols)) the model columns at the nodes (cheb_cols_into's)
    cols: np.ndarray  # int64


def cheb_table_grid(s_points: np.ndarray, base: np.ndarray, u: np.ndarray, bary: np.ndarray,
                    to_cheb: np.ndarray, cols: np.ndarray = MODEL_COLS) -> ChebTableGrid:
    """The :class:`ChebTableGrid` of the table points ``s_points`` (build_table's, ascending) on their span,
    from a table ``base`` at those points on any path (its path-independent columns are kept), the
    n-node operator's ``u``, ``bary``, ``to_cheb`` (copwalk.core.zd_affine.cheb_operator) and the model
    columns to interpolate, ``cols`` (MODEL_COLS's first k, k >= 5: the held columns need D0 .. G0; the
    others NaN)."""
    cols = np.ascontiguousarray(cols, dtype=np.int64)
    if not (5 <= cols.shape[0] <= MODEL_COLS.shape[0] and np.array_equal(cols, MODEL_COLS[: cols.shape[0]])):
        raise ValueError(f"cheb_table_grid: cols must be MODEL_COLS's first k >= 5 columns, not {cols.tolist()}")
    base = np.array(base, dtype=float)
    base[:, MODEL_COLS[cols.shape[0]:]] = np.nan
    if u.shape[0] > TB_SIZE + 12:  # cheb_row's weights live in a step's model scratch
        raise ValueError(f"cheb_table_grid: at most {TB_SIZE + 12} nodes, not {u.shape[0]}")
    s_points = np.asarray(s_points, float)
    a, b = float(s_points[0]), float(s_points[-1])
    if not b > a:
        raise ValueError(f"cheb_table_grid: an empty stretch [{a!r}, {b!r}]")
    half, mid = 0.5 * (b - a), 0.5 * (a + b)
    pts, pt_of_row = np.unique(s_points, return_inverse=True)
    c = bary_matrix((pts - mid) / half, u, bary)
    return ChebTableGrid(np.ascontiguousarray(mid + half * u), np.ascontiguousarray(to_cheb), np.ascontiguousarray(c.T),
                         np.ascontiguousarray(pt_of_row.ravel(), dtype=np.int64), np.ascontiguousarray(base), cols,
                         np.ascontiguousarray(u, dtype=float), np.ascontiguousarray(bary, dtype=float),
                         np.array([mid, half]))


def rows_of(grid: ChebTableGrid, vals: np.ndarray) -> ChebRows:
    """The :class:`ChebRows` of ``grid`` for the model columns ``vals`` at its nodes (cheb_cols_into's)."""
    return ChebRows(grid.u, grid.bary, grid.span, vals, grid.cols)


@kernel
def _held_error(row, e, l, c1, c0, out):
    """The errors of the held columns c1, c0 at ``row`` given the model columns' errors ``e`` into out[0:2]
    (inf where den = D0 + l Dl is within its error of 0)."""
    den = row[C_D0] + l * row[C_DL]
    eden = e[_I_D0] + abs(l) * e[_I_DL]
    if not abs(den) > eden:
        out[0] = np.inf
        out[1] = np.inf
        return
    out[0] = (2.0 * (e[_I_A0] + abs(l) * e[_I_AL]) + abs(row[c1]) * eden) / abs(den)
    out[1] = (e[_I_G0] + abs(row[c0]) * eden) / abs(den)


@kernel
def cheb_table_into(grid, p, coeffs, table, vals):
    """The table of the path ``coeffs`` at ``grid``'s points into ``table`` (rows, N_COLS): the base's rows, then
    :func:`cheb_cols_into`; returns its estimate."""
    flat = table.ravel()  # (flat loops: a row assignment compiles numba's shape-mismatch message)
    src = grid.base.ravel()
    for k in range(flat.shape[0]):
        flat[k] = src[k]
    return cheb_cols_into(grid, p, coeffs, table, vals)


@kernel
def cheb_cols_into(grid, p, coeffs, table, vals):
    """The interpolated columns (``grid.cols``) and the held ones of the path ``coeffs`` into ``table``, whose
    other columns are the grid's base already (a batch copies it once), from the rows at the grid's nodes (their
    model columns into ``vals``, (n, len(cols)): :func:`rows_of`); returns the estimate of its largest relative
    error (the module's docstring)."""
    n = grid.nodes.shape[0]
    cols = grid.cols
    nc = cols.shape[0]
    row = np.empty(N_COLS)
    pt = np.empty(PT_SIZE)
    w = np.empty(TB_SIZE + 12)
    for k in range(n):
        model_row(p, coeffs, grid.nodes[k], pt, w, row)
        for j in range(nc):
            vals[k, j] = row[cols[j]]
    eps = np.finfo(np.float64).eps
    err = np.empty(nc)
    worst = 0.0
    for j in range(nc):
        tail = 0.0
        for i in range(n - 2, n):
            c = 0.0
            for k in range(n):
                c += grid.to_cheb[i, k] * vals[k, j]
            tail += abs(c)
        scale = 0.0
        for k in range(n):
            scale = max(scale, abs(vals[k, j]))
        err[j] = ALIAS * tail + n * eps * scale
        if scale > 0.0:
            worst = max(worst, err[j] / scale)
    m = grid.interp.shape[1]
    at = np.zeros((nc, m))  # the model columns at the distinct points, one column a row (long inner loops)
    for j in range(nc):
        for k in range(n):
            c = vals[k, j]
            for i in range(m):
                at[j, i] += c * grid.interp[k, i]
    l_heel = -p[P_LMIN].real
    l_toe = p[P_LMAX].real
    # the held columns (30) and their errors at each distinct point, from a row of its model columns
    held = np.empty((4, m))
    big = np.zeros(4)  # the held columns' largest errors and values (UH1, UH0, UT1, UT0)
    top = np.zeros(4)
    e2 = np.empty(2)
    for i in range(m):
        for j in range(nc):
            row[cols[j]] = at[j, i]
        row[C_GL] = grid.base[0, C_GL]
        _held_cop(row, C_UH1, C_UH0, l_heel)
        _held_cop(row, C_UT1, C_UT0, l_toe)
        _held_error(row, err, l_heel, C_UH1, C_UH0, e2)
        big[0] = max(big[0], e2[0])
        big[1] = max(big[1], e2[1])
        _held_error(row, err, l_toe, C_UT1, C_UT0, e2)
        big[2] = max(big[2], e2[0])
        big[3] = max(big[3], e2[1])
        for c in range(4):
            held[c, i] = row[_HELD[c]]
            top[c] = max(top[c], abs(row[_HELD[c]]))
    for c in range(4):
        if big[c] > 0.0:
            worst = max(worst, big[c] / top[c] if top[c] > 0.0 else np.inf)
    for r in range(table.shape[0]):
        i = grid.pt_of_row[r]
        for j in range(nc):
            table[r, cols[j]] = at[j, i]
        for c in range(4):
            table[r, _HELD[c]] = held[c, i]
    return worst


@kernel
def cheb_row(p, rows, cop, lp, s, side, pt, w, row):
    """:func:`copwalk.core.zd_table.table_row` at s with the model columns from the interpolant ``rows``
    (:class:`ChebRows`; the columns it does not hold NaN), the others as table_row computes them: a stretch
    without toe roll (ChebTable refuses one). ``w``: table_row's scratch (TB_SIZE + 12 >= the nodes), the
    barycentric weights at s; ``pt`` unused. Allocates nothing (a step's kernels count no references)."""
    x = (s - rows.span[0]) / rows.span[1]
    n = rows.u.shape[0]
    c = w
    hit = -1
    tot = 0.0
    for k in range(n):
        d = x - rows.u[k]
        if d == 0.0:
            hit = k
            break
        c[k] = rows.bary[k] / d
        tot += c[k]
    for j in range(N_COLS):
        row[j] = np.nan
    cols = rows.cols
    for j in range(cols.shape[0]):
        if hit >= 0:
            row[cols[j]] = rows.vals[hit, j]
            continue
        v = 0.0
        for k in range(n):
            v += rows.vals[k, j] * c[k]
        row[cols[j]] = v / tot
    row[C_GL] = p[P_MASS] * p[P_G]
    path_free_row(cop, lp, s, side, row)
    held_cops(p, row)


def row_at(p, coeffs, cop, lp, s, side, pt, w, row):
    """A row at s for a step between its table's points: :func:`copwalk.core.zd_table.table_row` of the path
    ``coeffs`` (its polynomial coefficients), or :func:`cheb_row` of an interpolated table's :class:`ChebRows`;
    chosen by type when a step is compiled (anything else is a typing error)."""
    if isinstance(coeffs, ChebRows):
        return cheb_row(p, coeffs, cop, lp, s, side, pt, w, row)
    return table_row(p, coeffs, cop, lp, s, side, pt, w, row)


def path_scratch(coeffs):
    """The path point's scratch (PT_SIZE) of a step given ``coeffs`` (row_at's): the path's dtype, or float."""
    return np.empty(PT_SIZE, dtype=float if isinstance(coeffs, ChebRows) else coeffs.dtype)


_OVERLOAD_FLAGS = {"error_model": "numpy"}  # the kernels' flags (copwalk.core.jit)


def _is_rows(coeffs) -> bool:
    return isinstance(coeffs, types.BaseNamedTuple) and coeffs.instance_class is ChebRows


@overload(row_at, inline="always", jit_options=_OVERLOAD_FLAGS)
def _ol_row_at(p, coeffs, cop, lp, s, side, pt, w, row):
    if _is_rows(coeffs):
        return lambda p, coeffs, cop, lp, s, side, pt, w, row: cheb_row(p, coeffs, cop, lp, s, side, pt, w, row)
    if isinstance(coeffs, types.Array) and coeffs.ndim == 2:
        return lambda p, coeffs, cop, lp, s, side, pt, w, row: table_row(p, coeffs, cop, lp, s, side, pt, w, row)
    raise TypingError(f"row_at: a path's coefficients (2-d array) or ChebRows, not {coeffs}")


@overload(path_scratch, inline="always", jit_options=_OVERLOAD_FLAGS)
def _ol_path_scratch(coeffs):
    if _is_rows(coeffs):
        return lambda coeffs: np.empty(PT_SIZE)
    if isinstance(coeffs, types.Array) and coeffs.ndim == 2:
        return lambda coeffs: np.empty(PT_SIZE, dtype=coeffs.dtype)
    raise TypingError(f"path_scratch: a path's coefficients (2-d array) or ChebRows, not {coeffs}")
