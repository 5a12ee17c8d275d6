"""The reduced rough-ground map's batch for law 2 in one compiled call (copwalk.problem.rough, issue 27).

Law 1's batch (:func:`copwalk.core.rough_groups.affine_groups`) with law 2's corrected stretch: every height
group of a batch by the kernels the map's Python path calls, in its order: the height's landing and the
transitions from the section to it (:func:`copwalk.core.rough_groups.land`), the tail to s* and the
corrected stretch by :func:`copwalk.core.rough_groups.run_live` with law 2's key (one step or the batch as
RoughMap._segs takes them, the slip rule :func:`copwalk.core.rough_groups.slip_code` with a friction limit),
the corrected table from Chebyshev nodes (:func:`copwalk.core.zd_cheb_table.cheb_cols_into`, into one table a
batch) and the step's rows between its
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
from copwalk.core.laws import LAW_MONITOR
from copwalk.core.rough_groups import fail_off_stretch, land, run_live
from copwalk.core.zd_cheb_table import ChebRows, cheb_cols_into
from copwalk.core.zd_table import build_table


@kernel
def _group(ctx, tag, grid, tol, corr_pts, h, idx, sec, sec_of, sdots, codes, zeta, buf, rows):
    """One height's transitions ``idx`` into ``codes`` and ``zeta``: (done, the corrected table's estimate:
    -1 where none was made, inf where it was above ``tol`` and the exact table was used); ``buf``: the batch's
    table, the grid's base in every column but those the interpolation writes, ``rows``: the batch's ChebRows
    (its node values rewritten with the table's: the step's rows between table points)."""
    go, code, ratio, code2, on_corr, cc, tail, start = land(ctx, tag, h, idx, sec, sec_of, sdots, codes, zeta)
    if go == 0:
        return False, -1.0
    run_live(ctx, LAW_MONITOR, tail, ctx.coeffs, zeta, codes, idx, start)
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
        run_live(ctx, LAW_MONITOR, buf, rows, zeta, codes, idx, True)
    else:
        run_live(ctx, LAW_MONITOR, build_table(ctx.pc, cc, ctx.cop, ctx.lp, corr_pts), cc, zeta, codes, idx, True)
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
