"""The MFPT chain's lockstep driver (copwalk.analysis.mfpt_batch) against the scalar one (mfpt._bin_row):
the same rows, float for float, on the reduced model and on synthetic maps whose failure sets are known
(an interval with distinct codes at its two ends, one whose far point survives, survivors that are not one
interval, a table); the edges within EDGE_TOL of the known ones; and the batch form's contract."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.special

from copwalk.analysis import mfpt as M
from copwalk.analysis.mfpt_batch import EDGE_TOL, TAIL_SIGMAS, BatchStep, lockstep_rows, looped
from copwalk.config import load_config
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

OK = int(Outcome.COMPLETED)
LO, HI, MID, DEEP = int(Outcome.SCUFF), int(Outcome.TOOK_OFF), int(Outcome.FELL_BACK), int(Outcome.SLIPPED)
SIGMA = 0.006
REDUCED = ["terrain.distribution=normal", f"terrain.sigma={SIGMA}", "control.correction=bezier", "mfpt.model=reduced",
           "mfpt.bins=12", "mfpt.samples=4"]


def as_batch(step):
    """The step map's batch form: its own (RoughMap.transitions) or, by definition, looped over it."""
    return step if isinstance(step, BatchStep) else BatchStep(step, looped(step))


def _same_rows(a, b):
    """Equal, and equal in repr (the same Python types, dict order and every float's digits)."""
    assert a == b
    assert repr(a) == repr(b)


# ---- the reduced model ----------------------------------------------------------------------------


@pytest.fixture(scope="module", params=[(1, None), (2, None), (1, 0.7), (2, 0.7)],
                ids=["law1", "law2", "law1-mu0.7", "law2-mu0.7"])
def reduced(request):
    law, mu = request.param
    sets = REDUCED + [f"control.law={law}"] + (["control.kvs=20"] if law == 2 else [])
    sets += [f"terrain.friction={mu}"] if mu else []
    cfg = load_config(None, sets)
    return cfg, Problem.from_config(cfg)


def test_reduced_rows_equal_the_scalar_rows(reduced):
    """12 bins x 4 strata: every row of the lockstep driver is _bin_row's, bit for bit; the grid has rows
    found by bisection (not multiples of 1/S) among those counted."""
    cfg, pb = reduced
    step = as_batch(M.one_step_map(cfg, pb))
    edges = M.grid(cfg, pb, M.section_sdot(cfg, pb))
    centres = 0.5 * (edges[1:] + edges[:-1])
    scalar = [M._bin_row(cfg, pb, float(c), step.one) for c in centres]
    _same_rows(lockstep_rows(cfg, pb, centres, step), scalar)
    S = cfg.mfpt.samples
    assert any(0 < r[0] < 1 and abs(r[0] * S - round(r[0] * S)) > 1e-9 for r in scalar)


def test_the_reduced_chain_is_one_lockstep_over_every_bin(reduced):
    """The reduced chain is one task of all its bins (its cost is per height, shared across bins), and its rows
    are those of the full-order chain's 25-bin tasks (CHUNK), bit for bit: a bin's row is its own."""
    cfg, pb = reduced
    cfg = dataclasses.replace(cfg, mfpt=dataclasses.replace(cfg.mfpt, bins=30))
    tasks = []

    def spy(f, ts):
        ts = list(ts)
        tasks.extend(ts)
        return map(f, ts)

    M.build_chain(cfg, map=spy)
    assert len(tasks) == 1 and len(tasks[0][1]) == 30
    _, idx, centres = tasks[0]
    one = M._chunk_task(tasks[0])[1]
    assert M.CHUNK < 30
    chunked = [r for i in range(0, 30, M.CHUNK) for r in M._chunk_task((cfg, idx[i:i + M.CHUNK],
                                                                        centres[i:i + M.CHUNK]))[1]]
    _same_rows(one, chunked)


def _fields(res):
    return {f.name: getattr(res, f.name) for f in dataclasses.fields(res)}


def test_reduced_chain_equals_the_scalar_chain(reduced, monkeypatch):
    """The whole MfptResult, run in lockstep and bin by bin: equal."""
    cfg, _ = reduced
    cfg = dataclasses.replace(cfg, mfpt=dataclasses.replace(cfg.mfpt, bins=60))
    real = M.one_step_map
    monkeypatch.setattr(M, "one_step_map", lambda c, p: as_batch(real(c, p)))
    batched = _fields(M.build_chain(cfg))
    monkeypatch.setattr(M, "one_step_map", lambda c, p: as_batch(real(c, p)).one)  # the scalar map: _bin_row, CHUNK
    scalar = _fields(M.build_chain(cfg))
    assert batched.keys() == scalar.keys()
    for k, v in scalar.items():
        if isinstance(v, np.ndarray):
            assert v.dtype == batched[k].dtype and np.array_equal(v, batched[k], equal_nan=True), k
        else:
            assert v == batched[k] or (v != v and batched[k] != batched[k]), k


def test_the_batch_form_is_the_scalar_map_elementwise(reduced):
    """The contract of BatchStep.many (RoughMap.transitions where it has one): looped(one), bit for bit,
    on a batch mixing survivals and failures, one sdot repeated and sdots alternating; and on none."""
    cfg, pb = reduced
    step = as_batch(M.one_step_map(cfg, pb))
    sd = np.array([1.6, 2.3, 2.3, 2.3, 3.1, 1.6, 2.3, 5.0, 2.3, 0.8, 2.8, 2.8])
    h = np.array([0.0, -0.006, 0.004, 0.019, -0.02, 0.05, 0.0, 0.0, 0.06, 0.001, 0.012, -0.015])
    got, ref = step.many(sd, h), looped(step.one)(sd, h)
    assert {int(x) for x in ref[0]} - {OK} and OK in ref[0]  # failures and survivals
    for g, r, dt in zip(got, ref, (np.int64, np.float64, np.float64)):
        assert g.dtype == r.dtype == dt and g.shape == sd.shape
        assert np.array_equal(g, r, equal_nan=True)
    empty = step.many(np.zeros(0), np.zeros(0))
    assert [a.shape for a in empty] == [(0,)] * 3 and [a.dtype for a in empty] == [np.int64, np.float64, np.float64]


def test_the_full_order_map_stays_scalar(reduced):
    """Full order: scalar; reduced: a BatchStep, RoughMap's own transition and transitions."""
    cfg = load_config(None, ["terrain.distribution=normal", f"terrain.sigma={SIGMA}"])
    assert not isinstance(M.one_step_map(cfg, Problem.from_config(cfg)), BatchStep)
    step = M.one_step_map(*reduced)
    assert isinstance(step, BatchStep) and step.many.__func__ is type(step.many.__self__).transitions


# ---- synthetic maps -------------------------------------------------------------------------------


@dataclasses.dataclass
class Bands:
    """A map whose failures are known: code LO where h < -A(sdot) (DEEP below -A - deep), HI where h > B(sdot),
    MID where |h - c| < w;
    elsewhere next sdot 0.8 sdot + 0.5 + 20 h and a tracking error 1e-3 |h|. ``many`` is numpy's, not a
    loop (a batch form of its own, to be equal to looped(one))."""

    a0: float = -0.013  # A = a0 + a1 sdot
    a1: float = 0.01
    b: float = 0.007
    c: float = 0.001
    w: float = 0.0
    hi_code: int = HI
    deep: float = math.inf

    def one(self, sdot, h):
        if h < -(self.a0 + self.a1 * sdot) - self.deep:
            return DEEP, math.nan, math.nan
        if h < -(self.a0 + self.a1 * sdot):
            return LO, math.nan, math.nan
        if h > self.b:
            return self.hi_code, math.nan, math.nan
        if abs(h - self.c) < self.w:
            return MID, math.nan, math.nan
        return OK, 0.8 * sdot + 0.5 + 20.0 * h, 1e-3 * abs(h)

    def many(self, sdot, h):
        lo, hi, mid = h < -(self.a0 + self.a1 * sdot), h > self.b, np.abs(h - self.c) < self.w
        deep = h < -(self.a0 + self.a1 * sdot) - self.deep
        code = np.where(deep, DEEP, np.where(lo, LO, np.where(hi, self.hi_code, np.where(mid, MID, OK)))).astype(np.int64)
        ok = code == OK
        return code, np.where(ok, 0.8 * sdot + 0.5 + 20.0 * h, np.nan), np.where(ok, 1e-3 * np.abs(h), np.nan)


class Recorder:
    """A batch form that records every batch asked of it (and a scalar map every pair)."""

    def __init__(self, fn):
        self.fn, self.calls = fn, []

    def __call__(self, *args):
        self.calls.append(args)
        return self.fn(*args)


CENTRES = np.linspace(0.6, 3.0, 13)  # all fail at 0.6 ([0.007, 0.007]); the lo edge beyond the strata from ~2.2
_TERRAIN = {"normal": ["terrain.distribution=normal", f"terrain.sigma={SIGMA}", "mfpt.samples=8"],
            "uniform": ["terrain.distribution=uniform", "terrain.sigma=0.02", "mfpt.samples=5"],
            "table": ["terrain.distribution=table", "terrain.heights=[-0.012, -0.004, 0.0, 0.0, 0.003, 0.009]"],
            "flat": []}


@pytest.fixture(scope="module")
def problem():
    return Problem.from_config(load_config(None, []))  # strata read its step length (no slope: mu = 0)


def _cfg(kind, *more):
    return load_config(None, _TERRAIN[kind] + list(more))


def _drivers(cfg, pb, bands, centres=CENTRES):
    """(lockstep rows, scalar rows, lockstep's batches, scalar's pairs)."""
    many, one = Recorder(bands.many), Recorder(bands.one)
    rows = lockstep_rows(cfg, pb, centres, BatchStep(bands.one, many))
    scalar = [M._bin_row(cfg, pb, float(c), one) for c in centres]
    return rows, scalar, many.calls, one.calls


CASES = {  # kind, map, what it exercises
    "interval": ("normal", Bands()),  # edges between strata, one beyond them (a far probe that fails), all-fail bins
    "tail": ("normal", Bands(b=math.inf, a0=0.5)),  # never fails: both far points survive
    "hi-tail": ("normal", Bands(b=math.inf)),
    "one-code": ("normal", Bands(hi_code=LO)),  # both ends the same code: the sums' order
    "two-codes": ("normal", Bands(deep=0.001)),  # another code at the strata than at the edge
    # the edges just inside the top stratum and the lower far point: no midpoint fails, the code is the end's
    "edge-at-the-end": ("normal", Bands(a0=TAIL_SIGMAS * SIGMA - 1e-7, a1=0.0,
                                        b=SIGMA * float(scipy.special.ndtri(15 / 16)) - 1e-7)),
    "not-interval": ("normal", Bands(w=0.0015)),  # fails around 1 mm: survivors on both sides
    "uniform": ("uniform", Bands(a0=-0.024, b=0.015)),
    "uniform-tail": ("uniform", Bands(a0=0.5, b=0.0185)),
    "table": ("table", Bands()),
    "flat": ("flat", Bands(a0=-0.016)),
}


@pytest.mark.parametrize("case", list(CASES))
def test_synthetic_rows_equal_the_scalar_rows(case, problem):
    """Each synthetic map through both drivers: the same rows; the lockstep asks the pairs the scalar asks
    and no pair twice (the same midpoints), in one batch for the strata, at most one for the far points and
    one per level of bisection."""
    kind, bands = CASES[case]
    cfg = _cfg(kind)
    rows, scalar, batches, pairs = _drivers(cfg, problem, bands)
    _same_rows(rows, scalar)
    asked = [(s, h) for sd, hs in batches for s, h in zip(sd.tolist(), hs.tolist())]
    assert len(asked) == len(set(asked)) and set(asked) == set(pairs)
    assert len(batches[0][0]) == len(CENTRES) * len(M.strata(cfg, problem)[0])
    widest = (TAIL_SIGMAS + 3.0) * cfg.terrain.sigma if kind == "normal" else 2.0 * max(cfg.terrain.sigma, 0.02)
    assert len(batches) <= 2 + math.ceil(math.log2(widest / EDGE_TOL)) + 1
    assert all(len(sd) <= 2 * len(CENTRES) for sd, _ in batches[1:])


def test_synthetic_branches_are_the_ones_meant(problem):
    """The cases above exercise what they say: all-fail rows and bisected rows, tails, non-interval rows."""
    rows = {case: _drivers(_cfg(kind), problem, bands)[0] for case, (kind, bands) in CASES.items()}
    assert rows["interval"][0][0] == 1.0 and all(0 < r[0] < 1 for r in rows["interval"][1:])
    assert all(r[1] > 0 and r[0] == 0 for r in rows["tail"])
    assert all(r[1] > 0 for r in rows["hi-tail"])
    assert sum(r[4] for r in rows["not-interval"]) >= 5
    assert all(r[1] == 0.0 and 0 < r[0] < 1 for r in rows["uniform-tail"])  # its far point is the end: no tail
    pairs = _drivers(_cfg("normal"), problem, CASES["edge-at-the-end"][1])[3]
    assert len(pairs) > len(set(pairs))  # _edge asked its failing end again: no midpoint failed
    strata_codes = {int(c) for _, bands in [CASES["two-codes"]] for c in bands.many(np.full(8, 2.0), M.strata(
        _cfg("normal"), problem)[0])[0]}
    assert DEEP in strata_codes and DEEP not in {c for r in rows["two-codes"] if r[0] < 1 for c in r[3]}


def _inverse(cfg, p, side):
    """The height whose lower (side 0) or upper (side 1) tail probability is p."""
    t = cfg.terrain
    if t.distribution == "normal":
        z = scipy.special.ndtri(p)
        return float(t.sigma * (z if side == 0 else -z))
    return float(-t.sigma + 2.0 * t.sigma * p) if side == 0 else float(t.sigma - 2.0 * t.sigma * p)


@pytest.mark.parametrize("case", ["interval", "uniform", "hi-tail", "two-codes", "edge-at-the-end"])
def test_edges_within_edge_tol_of_the_known_ones(case, problem):
    """The edges recovered from each row's failure probabilities by code: the lower one survivable and at
    most EDGE_TOL above -A(sdot), the upper at most EDGE_TOL below B; each failure labelled by its end."""
    kind, bands = CASES[case]
    cfg = _cfg(kind)
    rows = _drivers(cfg, problem, bands)[0]
    slack = 1e-12  # the inversion's round-off
    seen = 0
    for sdot, (p_fall, tail, _, codes, non_interval, _) in zip(CENTRES, rows):
        if p_fall == 1.0:
            continue
        assert not non_interval and set(codes) <= {LO, HI}
        lo, hi = -(bands.a0 + bands.a1 * sdot), bands.b
        if LO in codes:
            edge = _inverse(cfg, codes[LO], 0)
            assert -slack <= edge - lo <= EDGE_TOL + slack, (sdot, edge, lo)
            seen += 1
        if HI in codes:
            edge = _inverse(cfg, codes[HI], 1)
            assert -slack <= hi - edge <= EDGE_TOL + slack, (sdot, edge, hi)
            seen += 1
        assert p_fall == sum(codes.values())
    assert seen >= len(CENTRES)


def test_the_synthetic_batch_forms_are_their_scalar_maps(problem):
    rng = np.random.default_rng(5)
    sd, h = rng.uniform(0.5, 3.0, 400), rng.uniform(-0.03, 0.03, 400)
    for _, bands in CASES.values():
        for g, r in zip(bands.many(sd, h), looped(bands.one)(sd, h)):
            assert g.dtype == r.dtype and np.array_equal(g, r, equal_nan=True)
