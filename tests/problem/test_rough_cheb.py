"""Law 2's corrected-stretch table from Chebyshev nodes (copwalk.core.zd_cheb_table, copwalk.problem.rough_cheb)
against the exact table (copwalk.core.zd_table.build_table at every point) and the map on it against the
exact-table map (RoughMap(closed_form=False))."""

from __future__ import annotations

import math

import numpy as np
import pytest

from copwalk.analysis import mfpt as M
from copwalk.config import load_config
from copwalk.core import zd_cheb_table as zc
from copwalk.core import zd_table as zt
from copwalk.core.toe import PHASE_TOE
from copwalk.outcomes import Outcome
from copwalk.problem import Problem
from copwalk.problem import rough_cheb
from copwalk.problem.rough import RoughMap
from copwalk.problem.rough_cheb import ChebTable

BASE = ["terrain.distribution=normal", "terrain.sigma=0.006", "control.correction=bezier", "control.law=2",
        "control.kvs=20"]
# footholds from far below to far above (the corrected path bends most for the far ones)
HEIGHTS = (-0.03, -0.015, -0.006, -0.001, 0.0, 0.003, 0.008, 0.015, 0.025)
# the columns that do not depend on the path: copied, never interpolated
EXACT_COLS = [zt.C_S, zt.C_LD, zt.C_GL, zt.C_SC, zt.C_DSC, zt.C_PHASE]


@pytest.fixture(scope="module")
def maps():
    cfg = load_config(None, BASE)
    pr = Problem.from_config(cfg)
    return cfg, pr, RoughMap(pr), RoughMap(pr, closed_form=False)


def _corrected(rm, h):
    L = rm.landing(h)
    assert L.code == Outcome.COMPLETED and L.code2 == Outcome.COMPLETED, h
    return L.corr_coeffs


@pytest.mark.parametrize("n_nodes", [24, 14])
@pytest.mark.parametrize("cols", ["all", "run", "step"])
def test_the_estimate_bounds_every_columns_error(maps, n_nodes, cols):
    """Every column of the interpolated table within the estimate of the exact one (relative to the column's
    largest value), on 24 nodes (the map's: the estimates below the map's tolerance) and on 14 (above it);
    with every model column interpolated, or the map's (RUN_COLS: the torques NaN, the rest as with all)."""
    _, _, rm, _ = maps
    ct = ChebTable(rm, n_nodes, cols={"all": zc.MODEL_COLS, "run": zc.RUN_COLS, "step": zc.STEP_COLS}[cols])
    torques = np.setdiff1d(zc.MODEL_COLS, zc.RUN_COLS)
    assert torques.size == 15 and zt.C_TQ1 in torques and zt.C_RX1 not in torques
    if cols == "step":  # and R_x: NaN with the torques
        torques = np.setdiff1d(zc.MODEL_COLS, zc.STEP_COLS)
        assert torques.size == 17 and {zt.C_RX1, zt.C_RX2} <= set(torques.tolist())
    full = ChebTable(rm, n_nodes, cols=zc.MODEL_COLS)
    for h in HEIGHTS:
        cc = _corrected(rm, h)
        exact = rm._build(cc, rm.corr_knots, rm.corr_pts)
        table, est, _ = ct.estimate(cc)
        assert np.array_equal(table[:, EXACT_COLS], exact[:, EXACT_COLS])
        if cols != "all":
            assert np.all(np.isnan(table[:, torques]))
            kept = np.setdiff1d(np.arange(zt.N_COLS), torques)
            assert np.array_equal(table[:, kept], full.estimate(cc)[0][:, kept])
            table[:, torques] = exact[:, torques]
        err = np.abs(table - exact).max(axis=0) / np.abs(exact).max(axis=0).clip(1e-300)
        assert err.max() <= est, (h, n_nodes, err.max(), est, int(err.argmax()))
        if n_nodes == 24:
            assert est <= rough_cheb.TOL and err.max() > 0.0
        else:
            assert est > rough_cheb.TOL and err.max() > 1e-12  # the tolerance bites: not a too loose estimate


def test_the_maps_table_holds_the_columns_its_runs_read(maps):
    """Without a friction limit the map's runs are unrecorded: its table interpolates STEP_COLS (R_x NaN); with one
    the slip rule reads R_x on recorded runs: RUN_COLS."""
    _, _, rm, _ = maps
    assert rm.mu == math.inf and np.array_equal(rm.cheb.grid.cols, zc.STEP_COLS)
    cc = _corrected(rm, 0.008)
    table, _ = rm.cheb.table(cc)
    assert np.all(np.isnan(table[:, [zt.C_RX1, zt.C_RX2]])) and np.all(np.isfinite(table[:, [zt.C_D0, zt.C_G0]]))
    slip = RoughMap(Problem.from_config(load_config(None, BASE + ["terrain.friction=0.7"])))
    assert np.array_equal(slip.cheb.grid.cols, zc.RUN_COLS)
    assert np.all(np.isfinite(slip.cheb.table(cc)[0][:, [zt.C_RX1, zt.C_RX2]]))


def test_above_the_tolerance_the_exact_table(maps):
    _, _, rm, _ = maps
    ct = ChebTable(rm, 14)
    cc = _corrected(rm, 0.015)
    assert ct.table(cc) is None and ct.exact == 1 and ct.worst == 0.0
    ct24 = ChebTable(rm)
    out = ct24.table(cc)
    assert out is not None and ct24.exact == 0 and 0.0 < ct24.worst == ct24.estimate(cc)[1]
    # the map: the same height through its own ChebTable, or with every estimate refused the exact table
    rm.cheb, keep = ct, rm.cheb
    try:
        corr, rec, path = rm.zd_corrected(cc, rm.s_c)
    finally:
        rm.cheb = keep
    assert rec is None and np.array_equal(corr, rm._build(cc, rm.corr_knots, rm.corr_pts))
    assert path is None  # the exact table's step: the path's own rows


def test_a_vanishing_denominator_is_no_estimate():
    """|D0 + l Dl| within its error: the law's singular-row test needs the exact zero, so the estimate is inf."""
    row = np.zeros(zt.N_COLS)
    e = np.full(zc.MODEL_COLS.shape[0], 1e-16)
    out = np.empty(2)
    row[zt.C_D0], row[zt.C_DL] = 1e-17, 0.0
    zc._held_error(row, e, 0.1, zt.C_UH1, zt.C_UH0, out)
    assert np.all(np.isinf(out))
    row[zt.C_D0], row[zt.C_DL], row[zt.C_A0], row[zt.C_G0] = 2.0, 1.0, 3.0, 4.0
    row[zt.C_UH1], row[zt.C_UH0] = -2.0 * 3.0 / 2.1, -4.0 / 2.1
    zc._held_error(row, e, 0.1, zt.C_UH1, zt.C_UH0, out)
    eden = 1e-16 * 1.1
    assert out[0] == pytest.approx((2.0 * 1e-16 * 1.1 + abs(row[zt.C_UH1]) * eden) / 2.1, rel=1e-12)
    assert out[1] == pytest.approx((1e-16 + abs(row[zt.C_UH0]) * eden) / 2.1, rel=1e-12)


def test_a_toe_roll_stretch_is_refused(maps):
    _, _, rm, _ = maps
    base = rm._build(rm.coeffs, rm.corr_knots, rm.corr_pts)
    assert ChebTable.holds(base)
    base[-1, zt.C_PHASE] = PHASE_TOE
    assert not ChebTable.holds(base)
    with pytest.raises(ValueError, match="toe-roll"):
        ChebTable(rm, base=base)
    assert ChebTable.of(rm, base=base) is None and isinstance(ChebTable.of(rm), ChebTable)


def test_the_map_on_it_is_the_exact_tables_map(maps):
    """The chain's range of sdots against footholds from -45 to +45 mm: the same codes (fell back,
    stubbed and impossible impacts among them), the next sdots to 1e-12 relative; law 1's map does not use it."""
    cfg, pr, rm, exact = maps
    assert rm.cheb is not None and exact.cheb is None
    c0 = M.section_sdot(cfg, pr)
    edges = M.grid(cfg, pr, c0)
    sd = np.tile(np.linspace(edges[0], edges[-1], 50), 40)
    hs = np.repeat(np.linspace(-0.045, 0.045, 40), 50)
    ca, xa, ea = rm.transitions(sd, hs)
    cb, xb, eb = exact.transitions(sd, hs)
    assert np.array_equal(ca, cb)
    assert len(set(ca.tolist())) >= 3 and np.count_nonzero(ca == Outcome.COMPLETED) > 100
    ok = ca == Outcome.COMPLETED
    assert np.all(np.isnan(xa[~ok])) and np.array_equal(np.isnan(ea), np.isnan(eb))
    assert np.max(np.abs(xa[ok] - xb[ok]) / xb[ok]) < 1e-12
    assert rm.cheb.exact == 0 and 0.0 < rm.cheb.worst <= rough_cheb.TOL
    law1 = RoughMap(Problem.from_config(load_config(None, BASE[:3])))
    assert law1.cheb is None and law1.affine is not None
    assert math.isfinite(rm.transition(float(sd[0]), 0.002)[1])


SDOTS = [0.2, 0.9, 1.5, 2.3, 2.3 + 1e-9, 2.8, 3.6, 5.0]
GRID_H = np.concatenate([np.linspace(-0.08, 0.08, 33), [-0.0, 0.0, 0.5, -0.2]])


def _bits(a):
    return np.asarray(a, dtype=np.float64).view(np.int64)


@pytest.mark.parametrize("sets,scuff_s,n_nodes,needed", [
    ((), None, 24, {Outcome.COMPLETED, Outcome.TOOK_OFF, Outcome.GUARD_MISSED, Outcome.STUBBED,
                    Outcome.IMPOSSIBLE_IMPACT}),
    ((), None, 14, {Outcome.COMPLETED, Outcome.TOOK_OFF}),  # every estimate above the tolerance: the exact tables
    (("terrain.friction=0.7",), 0.97, 24, {Outcome.COMPLETED, Outcome.SLIPPED, Outcome.SCUFF})])
def test_law2s_compiled_groups_are_the_python_path(sets, scuff_s, n_nodes, needed, monkeypatch):
    """rough_cheb_groups.cheb_groups (the batch in one call) against the map's Python path, bit for bit; the
    tables' estimates counted as the Python path counts them (it makes a table for every height that reaches
    the corrected stretch, the compiled call only where a transition is still alive there)."""
    from copwalk.core import closed_loop as cl
    from copwalk.problem import rough

    done, real = [], rough_cheb.rcg.cheb_groups
    monkeypatch.setattr(rough_cheb.rcg, "cheb_groups", lambda *a: (real(*a), done.append(a[-2].done.copy())))
    cfg = load_config(None, BASE + list(sets))
    maps = [RoughMap(Problem.from_config(cfg)) for _ in range(2)]
    for R in maps:
        R.cheb = ChebTable(R, n_nodes)
        if scuff_s is not None:
            R.ctrl[cl.K_SCUFF_S] = scuff_s
    maps[1]._ctx = None
    assert maps[0]._ctx is not None
    S, H = (a.ravel() for a in np.meshgrid(SDOTS, GRID_H))
    perm = np.random.default_rng(2).permutation(S.shape[0])
    got, want = (R.transitions(S[perm], H[perm]) for R in maps)
    assert np.array_equal(got[0], want[0])
    assert all(np.array_equal(_bits(a), _bits(b)) for a, b in zip(got[1:], want[1:]))
    assert needed <= set(got[0].tolist()), set(got[0].tolist())
    d = np.concatenate(done)
    assert d.sum() >= 0.8 * d.shape[0]
    fast, slow = maps[0].cheb, maps[1].cheb
    if n_nodes == 24:
        assert fast.exact == slow.exact == 0 and 0.0 < fast.worst <= slow.worst <= rough_cheb.TOL
    else:
        assert 0 < fast.exact <= slow.exact and fast.worst == slow.worst == 0.0
    assert rough.RoughMap(maps[0].problem, section=maps[0].s_c + 0.1)._ctx is None


def test_the_interpolated_columns_are_a_prefix_of_the_model_columns(maps):
    """The held columns need D0 .. G0 (the estimate's positions): any other choice of columns is refused."""
    _, _, rm, _ = maps
    for bad in (zc.MODEL_COLS[:4], zc.MODEL_COLS[1:8], zc.MODEL_COLS[::-1], np.array([zt.C_S, zt.C_LD, 2, 3, 4])):
        with pytest.raises(ValueError, match="first k >= 5"):
            ChebTable(rm, cols=bad)
    assert np.array_equal(ChebTable(rm).grid.cols, zc.RUN_COLS)


def test_a_row_between_table_points_is_the_interpolant_of_the_tables_columns(maps):
    """cheb_row (law 2's switches on an interpolated table): its model columns within the table's estimate of
    table_row's anywhere on the stretch, on a node exactly the node's values, its other columns table_row's
    bit for bit; the torques it does not hold NaN; row_at dispatches on type and refuses anything else."""
    import numba
    from numba.core.errors import TypingError

    from copwalk.core.biped import TB_SIZE
    from copwalk.core.path import PT_SIZE

    _, _, rm, _ = maps
    ct = ChebTable(rm)
    cc = _corrected(rm, 0.008)
    _, est, rows = ct.estimate(cc)
    pt, w = np.empty(PT_SIZE), np.empty(TB_SIZE + 12)
    exact, got = np.empty(zt.N_COLS), np.empty(zt.N_COLS)
    torques = np.setdiff1d(zc.MODEL_COLS, zc.RUN_COLS)
    kept = np.setdiff1d(np.arange(zt.N_COLS), np.concatenate([zc.MODEL_COLS, [zt.C_UH1, zt.C_UH0, zt.C_UT1,
                                                                               zt.C_UT0]]))
    mid, half = rows.span
    k = 7
    s_node = mid + half * rows.u[k]
    while (s_node - mid) / half != rows.u[k]:  # an s whose x is the node itself
        s_node = np.nextafter(s_node, np.inf if (s_node - mid) / half < rows.u[k] else -np.inf)
    scale = None
    for s in list(np.linspace(0.0, rm.s_c, 37)) + [0.123456789, s_node]:
        zt.table_row(rm.p, cc, rm.cop, rm.lp, s, 0, pt, w, exact)
        zc.cheb_row(rm.p, rows, rm.cop, rm.lp, s, 0, pt, w, got)
        if scale is None:
            full = rm._build(cc, rm.corr_knots, rm.corr_pts)
            scale = np.abs(full).max(axis=0).clip(1e-300)
        assert np.all(np.isnan(got[torques]))
        assert np.array_equal(got[kept], exact[kept]), s
        err = np.abs(got[zc.RUN_COLS] - exact[zc.RUN_COLS]) / scale[zc.RUN_COLS]
        assert err.max() <= est, (s, err.max(), est)
    assert np.array_equal(got[zc.RUN_COLS], rows.vals[k]), "a node's row is its values"

    @numba.njit
    def via(p, coeffs, cop, lp, s, out):
        zc.row_at(p, coeffs, cop, lp, s, 0, np.empty(PT_SIZE), np.empty(TB_SIZE + 12), out)

    via(rm.p, rows, rm.cop, rm.lp, 0.2, got)
    via(rm.p, cc, rm.cop, rm.lp, 0.2, exact)
    zc.cheb_row(rm.p, rows, rm.cop, rm.lp, 0.2, 0, pt, w, full[0])
    assert np.array_equal(got, full[0], equal_nan=True)
    zt.table_row(rm.p, cc, rm.cop, rm.lp, 0.2, 0, pt, w, full[1])
    assert np.array_equal(exact, full[1])
    with pytest.raises(TypingError, match="ChebRows"):
        via(rm.p, cc[0], rm.cop, rm.lp, 0.2, got)
