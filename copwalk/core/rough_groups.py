"""The reduced rough-ground map's batch for law 1 in one compiled call (copwalk.problem.rough, issue 27).

:meth:`copwalk.problem.rough.RoughMap.transitions` groups a batch by height; for a law whose corrected
stretch has a closed form (law 1, :mod:`copwalk.core.zd_affine`) :func:`affine_groups` runs every group
of the batch here, each by the kernels the map's Python path calls, in its order: the height's landing
(:func:`copwalk.core.rough_landing.landing_kernel`), the tail from the last knot to s* (its 2-knot table by
:func:`copwalk.core.zd_table.build_table`, the zero dynamics by law 1's own entries, one step or the batch as
the map takes them), the impact's ratio, the corrected stretch's record
(:func:`copwalk.core.zd_affine.path_record`, on twice the nodes where it is not exact) and each sdot's
verdict (:func:`copwalk.core.zd_affine.verdict`). The step from the section is each sdot's, recorded once by
the map (:class:`Sections`, read by :func:`from_section`); with a friction limit the tail's slip rule is
:func:`slip_code`, the map's own. A group this call does not finish (the record not exact on either grid:
the fine table's RK4; a scuff on the corrected stretch: a shorter grid; a failed landing root: the map's
error) is left to the map's Python path (``done[g]`` 0), which gives the same answers
(tests/problem/test_rough_groups.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from copwalk.core import status
from copwalk.core import zd_affine as za
from copwalk.core.jit import kernel
from copwalk.core.rough_landing import B_CONVERGED, LD_CODE, LD_CODE2, LD_FLAG, LD_RATIO, LD_S, LD_S2, landing_kernel
from copwalk.core.laws import LAW_TRACK
from copwalk.core.zd_laws import _batch
from copwalk.core.zd_table import N_COLS, build_table
from copwalk.core.zero_dynamics import RC_RX, RC_RZ, integrate_step

# the scalars of a map (RoughCtx.scal)
S_C = 0
S_SECTION = 1
S_RESTART = 2
S_MISSED = 3
S_XTOL = 4
S_RTOL = 5
S_LMIN = 6
S_LMAX = 7
S_MU = 8
S_KNOT_TOL = 9
N_SCAL = 10
# the step's flags as run-time booleans: a literal True or False would compile law 1's whole step once more
# per constant (beside the map's own call with Python bools), ~6 s of CPU each
_YES = np.bool_(True)
_NO = np.bool_(False)


class RoughCtx(NamedTuple):
    """What a RoughMap's groups read whatever the batch (built once, in RoughMap.__init__)."""

    pc: np.ndarray  # the model's packed robot
    coeffs: np.ndarray  # the nominal path
    cop: np.ndarray
    cl_lp: np.ndarray
    ctrl: np.ndarray  # the full-order guards' control vector (no correction)
    lp: np.ndarray
    post_knots: np.ndarray  # the nominal table's knots from the section
    post: np.ndarray  # its table
    post_soles: np.ndarray
    corr_knots: np.ndarray
    mid_s: np.ndarray
    mid_g: np.ndarray
    q_0: np.ndarray
    d1_0: np.ndarray
    sc_pow: np.ndarray
    scal: np.ndarray  # S_*


class GroupBatch(NamedTuple):
    """A batch by height: group g is the transitions ``order[starts[g]:starts[g + 1]]`` at height ``hs[g]``,
    transition i from ``sdots[i]``, its recorded step from the section row ``sec_of[i]`` of :class:`Sections`."""

    hs: np.ndarray
    order: np.ndarray  # int64
    starts: np.ndarray  # int64, one more than hs
    sec_of: np.ndarray  # int64
    sdots: np.ndarray


class GroupOut(NamedTuple):
    """What :func:`affine_groups` gives: per transition (codes int64, next sdots, errors), per group ``done``
    (1: done here, 0: left to the map)."""

    codes: np.ndarray
    nxt: np.ndarray
    errs: np.ndarray
    done: np.ndarray  # int64


class Sections(NamedTuple):
    """The recorded steps from the section of a batch's distinct sdots (RoughMap._section_step's)."""

    code: np.ndarray  # int64: the step's code
    done: np.ndarray  # int64: intervals completed
    slip: np.ndarray  # int64: first row outside the friction cone, -1 none
    zetas: np.ndarray  # (U, max done) zeta at the intervals' ends (NaN past done)


@kernel
def from_section(code, done, slip, zetas, sdot, rows):
    """(code, zeta) of the nominal zero dynamics from the section with ``sdot`` over the first ``rows`` rows,
    read off its recorded step (``code``, ``done`` intervals, ``zetas`` at their ends, first slip row
    ``slip``, -1 none): RoughMap._from_section."""
    j = rows // 3
    if slip >= 0 and slip < 3 * min(j, done):
        return status.SLIPPED, np.nan
    if j == 0:
        return status.COMPLETED, 0.5 * sdot * sdot
    if j > done:
        return code, np.nan
    return status.COMPLETED, zetas[j - 1]


@kernel
def slip_code(rec, code, start, mu):
    """The friction cone's verdict on a recorded step (``rec``, rows reached) that ended with ``code``:
    SLIPPED at a row where mu R_z - |R_x| <= 0, or for a take-off; ``code`` where the cone holds, or where
    the step (``start``: the table begins a step) starts with R_z <= 0 (RoughMap._slip)."""
    n = rec.shape[0]
    if start and n > 0 and rec[0, RC_RZ] <= 0.0:
        return code
    for r in range(n):
        if mu * rec[r, RC_RZ] - abs(rec[r, RC_RX]) <= 0.0:
            return status.SLIPPED
    if code == status.TOOK_OFF:
        return status.SLIPPED
    return code


@kernel
def live_zetas(codes, idx, zeta):
    """(the transitions of ``idx`` still live, codes COMPLETED, in idx's order; their zetas): what a stretch's
    zero dynamics runs on (law 1's tail here, law 2's stretches in rough_cheb_groups)."""
    m = 0
    for i in idx:
        if codes[i] == status.COMPLETED:
            m += 1
    live = np.empty(m, dtype=np.int64)
    z0 = np.empty(m)
    k = 0
    for i in idx:
        if codes[i] == status.COMPLETED:
            live[k] = i
            z0[k] = zeta[i]
            k += 1
    return live, z0


@kernel
def run_live(ctx, law, table, coeffs, zeta, codes, idx, start):
    """The zero dynamics of ``law`` (its literal compile key, copwalk.core.laws) over ``table`` (the path
    ``coeffs``) of the live transitions ``idx`` (codes COMPLETED), in place: RoughMap._segs (the batch entry for
    more than one without a friction limit, else one step each, recorded for the slip rule with one); the
    tail to s* and the corrected stretch of laws 1 and 2's batches."""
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
        _batch(table, ctx.lp, law, z0, l_min, l_max, ctx.pc, coeffs, ctx.cop, c, s_ev, z1, dur, np.empty((m, 0)))
        for k in range(m):
            codes[live[k]] = c[k]
            zeta[live[k]] = z1[k]
        return
    for i in live:
        if mu == np.inf:
            out = integrate_step(table, ctx.lp, law, zeta[i], l_min, l_max, _NO, _NO, ctx.pc, coeffs, ctx.cop)
            codes[i] = out[0]
            zeta[i] = out[2]
        else:
            out = integrate_step(table, ctx.lp, law, zeta[i], l_min, l_max, _YES, _NO, ctx.pc, coeffs, ctx.cop)
            codes[i] = slip_code(out[9], out[0], start, mu)
            zeta[i] = out[2]


@kernel
def land(ctx, tag, h, idx, sec, sec_of, sdots, codes, zeta):
    """One height's landing and its transitions ``idx`` from the section up to the last knot <= s* into
    ``codes`` and ``zeta``: (go on: 0 where this height is left to the map, the landing's code, the impact's
    ratio, the second step's code, whether the transitions reach the corrected stretch, the corrected path's
    coefficients, the tail's table to s* and whether the tail starts the step), any law."""
    scal = ctx.scal
    s_c = scal[S_C]
    cc = np.empty((5, max(ctx.coeffs.shape[1], 5)))
    out = landing_kernel(ctx.pc, ctx.coeffs, ctx.cop, ctx.cl_lp, ctx.ctrl, tag, h, ctx.post_knots, ctx.post_soles,
                         ctx.corr_knots, ctx.mid_s, ctx.mid_g, ctx.q_0, ctx.d1_0, ctx.sc_pow, s_c, scal[S_SECTION],
                         scal[S_RESTART], scal[S_MISSED], scal[S_XTOL], scal[S_RTOL], cc)
    code = int(out[LD_CODE])
    ratio = out[LD_RATIO]
    code2 = int(out[LD_CODE2])
    on_corr = code == status.COMPLETED and code2 != status.FELL_BACK
    tail = np.zeros((0, N_COLS))
    # a failed root, or a scuff on the corrected stretch (its record on a shorter grid), or the nominal path
    # after it before the section: the map's
    if out[LD_FLAG] != B_CONVERGED or (on_corr and out[LD_S2] != s_c):
        return 0, code, ratio, code2, on_corr, cc, tail, False
    s_star = out[LD_S]
    # the rows up to the last knot <= s* and the tail's table (RoughMap._upto)
    knots = ctx.post_knots
    j = np.searchsorted(knots, s_star + scal[S_KNOT_TOL], side="right") - 1
    rows = 3 * j
    if s_star - knots[j] > scal[S_KNOT_TOL]:
        pts = np.empty(3)
        pts[0] = knots[j]
        pts[1] = 0.5 * (knots[j] + s_star)
        pts[2] = s_star
        tail = build_table(ctx.pc, ctx.coeffs, ctx.cop, ctx.lp, pts)
    for i in idx:
        u = sec_of[i]
        codes[i], zeta[i] = from_section(sec.code[u], sec.done[u], sec.slip[u], sec.zetas[u], sdots[i], rows)
    return 1, code, ratio, code2, on_corr, cc, tail, rows == 0


@kernel
def fail_off_stretch(code, codes, idx):
    """The live transitions ``idx`` of a height whose landing does not reach the corrected stretch: its code,
    or FELL_BACK (RoughMap._group)."""
    for i in idx:
        if codes[i] == status.COMPLETED:
            codes[i] = code if code != status.COMPLETED else status.FELL_BACK


@kernel
def _group(ctx, tag, grid, finer, h, idx, sec, sec_of, sdots, codes, zeta, rec, rec2):
    """One height's transitions ``idx`` into ``codes`` and ``zeta`` (zeta at the next section): True, or
    False where this height is left to the map (the module's docstring)."""
    go, code, ratio, code2, on_corr, cc, tail, start = land(ctx, tag, h, idx, sec, sec_of, sdots, codes, zeta)
    if go == 0:
        return False
    scal = ctx.scal
    run_live(ctx, LAW_TRACK, tail, ctx.coeffs, zeta, codes, idx, start)
    alive = False
    for i in idx:
        alive = alive or codes[i] == status.COMPLETED
    if not on_corr:
        fail_off_stretch(code, codes, idx)
        return True
    if not alive:  # none reaches the corrected stretch: its record is not needed
        return True
    za.path_record(grid, ctx.pc, cc, ctx.cop, ctx.lp, scal[S_MU], rec)
    if not rec[za.H_OK]:  # where it is not exact on either grid the map does the height
        za.path_record(finer, ctx.pc, cc, ctx.cop, ctx.lp, scal[S_MU], rec2)
        if not rec2[za.H_OK]:
            return False
        rec = rec2
    for i in idx:
        if codes[i] == status.COMPLETED:
            sd_plus = ratio * math.sqrt(2.0 * zeta[i])
            codes[i], zeta[i] = za.verdict(rec, 0.5 * sd_plus * sd_plus)
            if code2 != status.COMPLETED and codes[i] == status.COMPLETED:
                codes[i] = code2
    return True


@kernel
def affine_groups(ctx, tag, grid, finer, batch, sec, out):
    """Every height group of ``batch`` (:class:`GroupBatch`, its sdots' steps from the section ``sec``) into
    ``out`` (:class:`GroupOut`); ``grid``, ``finer``: the corrected stretch's closed-form grids (its nodes,
    twice those)."""
    sdots = batch.sdots
    zeta = np.empty(sdots.shape[0])
    size = za.H_SIZE + za.N_ARR * ((grid.pt_s.shape[0] - grid.pt_start.shape[0] + 1) // 2)  # za.record_size
    rec = np.empty(size)
    rec2 = np.empty(size)
    codes = out.codes
    for g in range(batch.hs.shape[0]):
        idx = batch.order[batch.starts[g] : batch.starts[g + 1]]
        ok = _group(ctx, tag, grid, finer, batch.hs[g], idx, sec, batch.sec_of, sdots, codes, zeta, rec, rec2)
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
