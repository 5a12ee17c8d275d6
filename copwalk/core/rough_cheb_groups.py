"""The reduced rough-ground map's batch for law 2 in one compiled call (copwalk.problem.rough, issue 27).

Law 1's batch (:func:`copwalk.core.rough_groups.affine_groups`) with law 2's corrected stretch: every height
group of a batch by the kernels the map's Python path calls, in its order: the height's landing and the
transitions from the section to it (:func:`copwalk.core.rough_groups.land`), the tail to s* and the
corrected stretch by law 2's own entries (one step or the batch as RoughMap._segs takes them, the slip rule
:func:`copwalk.core.rough_groups.slip_code` with a friction limit), the corrected table from Chebyshev nodes
(:func:`copwalk.core.zd_cheb_table.cheb_cols_into`, into one table a batch) and the step's rows between its
points from the same interpolant (``ChebRows``) where its estimate is within the map's tolerance, else the
exact one (:func:`copwalk.core.zd_table.build_table`) and the path's own rows, as
:class:`copwalk.problem.rough_cheb.ChebTable` decides.
A group it does not finish (a failed landing root, a scuff on the corrected stretch) is left to the map
(``done[g]`` 0); tests/problem/test_rough_cheb.py holds it to the Python path bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from copwalk.core import status
from copwalk.core.jit import kernel
from copwalk.core.rough_groups import _NO, _YES, S_LMAX, S_LMIN, S_MU, fail_off_stretch, land, live_zetas, slip_code
from copwalk.core.zd_cheb_table import ChebRows, cheb_cols_into
from copwalk.core.zd_laws import _batch_monitor, _run_monitor
from copwalk.core.zd_table import build_table


@kernel
def _segs(ctx, table, coeffs, zeta, codes, idx, start):
    """Law 2's zero dynamics over ``table`` (the path ``coeffs``) of the live transitions ``idx`` (codes
    COMPLETED), in place: RoughMap._segs (the batch entry for more than one without a friction limit)."""
    if table.shape[0] == 0:
        return
    live, z0 = live_zetas(codes, idx, zeta)
    m = live.shape[0]
    if m == 0:
        return
    l_min = ctx.scal[S_LMIN]
    l_max = ctx.scal[S_LMAX]
    mu = ctx.scal[S_MU]
    if mu == np.inf and m > 1:
        c = np.empty(m, dtype=np.int64)
        s_ev = np.empty(m)
        z1 = np.empty(m)
        dur = np.empty(m)
        _batch_monitor(table, ctx.lp, z0, l_min, l_max, ctx.pc, coeffs, ctx.cop, c, s_ev, z1, dur, np.empty((m, 0)))
        for k in range(m):
            codes[live[k]] = c[k]
            zeta[live[k]] = z1[k]
        return
    for i in live:
        if mu == np.inf:
            out = _run_monitor(table, ctx.lp, zeta[i], l_min, l_max, _NO, _NO, ctx.pc, coeffs, ctx.cop)
            codes[i] = out[0]
            zeta[i] = out[2]
        else:
            out = _run_monitor(table, ctx.lp, zeta[i], l_min, l_max, _YES, _NO, ctx.pc, coeffs, ctx.cop)
            codes[i] = slip_code(out[9], out[0], start, mu)
            zeta[i] = out[2]


@kernel
def _group(ctx, tag, grid, tol, corr_pts, h, idx, sec, sec_of, sdots, codes, zeta, buf, rows):
    """One height's transitions ``idx`` into ``codes`` and ``zeta``: (done, the corrected table's estimate:
    -1 where none was made, inf where it was above ``tol`` and the exact table was used); ``buf``: the batch's
    table, the grid's base in every column but those the interpolation writes, ``rows``: the batch's ChebRows
    (its node values rewritten with the table's: the step's rows between table points)."""
    go, code, ratio, code2, on_corr, cc, tail, start = land(ctx, tag, h, idx, sec, sec_of, sdots, codes, zeta)
    if go == 0:
        return False, -1.0
    _segs(ctx, tail, ctx.coeffs, zeta, codes, idx, start)
    if not on_corr:
        fail_off_stretch(code, codes, idx)
        return True, -1.0
    alive = False
    for i in idx:
        alive = alive or codes[i] == status.COMPLETED
    if not alive:  # none reaches the corrected stretch: its table is not needed
        return True, -1.0
    est = cheb_cols_into(grid, ctx.pc, cc, buf, rows.vals)
    for i in idx:
        if codes[i] == status.COMPLETED:
            sd_plus = ratio * math.sqrt(2.0 * zeta[i])
            zeta[i] = 0.5 * sd_plus * sd_plus
    if est <= tol:
        _segs(ctx, buf, rows, zeta, codes, idx, True)
    else:
        _segs(ctx, build_table(ctx.pc, cc, ctx.cop, ctx.lp, corr_pts), cc, zeta, codes, idx, True)
        est = np.inf
    if code2 != status.COMPLETED:
        for i in idx:
            if codes[i] == status.COMPLETED:
                codes[i] = code2
    return True, est


@kernel
def cheb_groups(ctx, tag, grid, tol, corr_pts, batch, sec, out, ests):
    """Every height group of ``batch`` (copwalk.core.rough_groups.GroupBatch, its sdots' steps from the section
    ``sec``) into ``out`` (GroupOut), each group's table estimate into ``ests``; ``grid``: the corrected
    stretch's ChebTableGrid, ``tol`` the largest estimate of a table used, ``corr_pts`` its points."""
    sdots = batch.sdots
    zeta = np.empty(sdots.shape[0])
    codes = out.codes
    buf = grid.base.copy()  # once a batch: every group rewrites only the interpolated and held columns
    rows = ChebRows(grid.u, grid.bary, grid.span, np.empty((grid.nodes.shape[0], grid.cols.shape[0])), grid.cols)
    for g in range(batch.hs.shape[0]):
        idx = batch.order[batch.starts[g] : batch.starts[g + 1]]
        ok, ests[g] = _group(ctx, tag, grid, tol, corr_pts, batch.hs[g], idx, sec, batch.sec_of, sdots, codes, zeta,
                             buf, rows)
        out.done[g] = 1 if ok else 0
        if not ok:
            continue
        for i in idx:
            if codes[i] == status.COMPLETED:
                out.nxt[i] = math.sqrt(2.0 * zeta[i])
                out.errs[i] = 0.0
            else:
                out.nxt[i] = np.nan
                out.errs[i] = np.nan
