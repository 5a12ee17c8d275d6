"""The MFPT chain's rows in lockstep (copwalk.analysis.mfpt): every bin of a chunk at once, so that a step map
with a batch form is asked a few large batches instead of one Python call per transition.

The rows are those of the scalar driver, :func:`copwalk.analysis.mfpt._bin_row`, float for float: the
strata of every bin in one batch (bins x strata), then each bin's far-point probes (the sides whose extreme
stratum survives) in one batch, then the bisections of the survivable interval's edges, all bins and both
sides together, one batch per level over the brackets still wider than EDGE_TOL. A bracket takes the
midpoints ``_edge`` takes and stops by its rule, so it ends on the same edge with the same failing code; the
code at the bracket's initial failing end is the one already asked there (the stratum's or the far
point's), which ``_edge`` asks again where no midpoint fails (a step map is a function). The contiguity,
discrete and tail rules and the order in which the probabilities are summed are ``_bin_row``'s.

Here too, because both drivers read them: the distribution's strata, CDF and survival function, and the
edges' tolerances (copwalk.analysis.mfpt re-exports them).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable, NamedTuple

import numpy as np
import scipy.special  # the normal's cdf, sf and ppf as scipy.stats.norm computes them, without its ~0.4 ms a call

from copwalk.analysis.mfpt_chain import _contiguous
from copwalk.analysis.terrain import is_flat
from copwalk.outcomes import Outcome

if TYPE_CHECKING:
    from copwalk.config import Config
    from copwalk.problem import Problem

TAIL_SIGMAS = 10.0  # the survivable interval's edges are searched out to this many sigma
EDGE_TOL = 1e-5  # m, bisection of the survivable interval's edges
_OK = int(Outcome.COMPLETED)


class BatchStep(NamedTuple):
    """A chain transition with a batch form: what :func:`copwalk.analysis.mfpt.one_step_map` returns for a
    model whose chunks run in lockstep (:func:`lockstep_rows`); any other step map is a plain callable,
    run bin by bin.

    ``one(sdot, h) -> (code, next sdot, tracking error)``: the scalar transition, the signature of
    :func:`copwalk.analysis.mfpt.transition` (nan where it fails). ``many(sdots, hs) -> (codes, next sdots,
    errors)``: the same of float64 arrays of one length, as int64, float64, float64 arrays, elementwise equal
    to ``one`` bit for bit: its definition is ``looped(one)``, which a faster form must equal (the
    conformance test, tests/analysis/test_mfpt_batch.py). Calling the tuple calls ``one``, so that every user
    of a step map (the walks, ``_edge``, the tools) takes it as it is."""

    one: Callable[[float, float], tuple]
    many: Callable[[np.ndarray, np.ndarray], tuple]

    def __call__(self, sdot: float, h: float) -> tuple:
        return self.one(sdot, h)


def looped(one: Callable[[float, float], tuple]) -> Callable[[np.ndarray, np.ndarray], tuple]:
    """The batch form of a scalar transition, by definition: ``one`` on each pair, in order."""

    def many(sdots: np.ndarray, hs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = [one(float(s), float(h)) for s, h in zip(sdots, hs)]
        codes = np.array([int(r[0]) for r in out], dtype=np.int64)
        return (codes, np.array([r[1] for r in out], dtype=np.float64),
                np.array([r[2] for r in out], dtype=np.float64))

    return many


# ---- the distribution --------------------------------------------------------------------------------


def _shift(cfg: Config, problem: Problem) -> float:
    return math.tan(math.radians(cfg.terrain.slope)) * float(np.real(problem.reference.step_length))


def strata(cfg: Config, problem: Problem) -> tuple[np.ndarray, np.ndarray, str]:
    """(heights, probabilities, kind) of one step's landing: kind 'continuous' (strata midpoints) or
    'discrete' (flat ground, a table)."""
    t = cfg.terrain
    mu = _shift(cfg, problem)
    S = cfg.mfpt.samples
    if is_flat(t) or (t.distribution in ("normal", "uniform") and t.sigma == 0.0):
        return np.array([mu]), np.array([1.0]), "discrete"
    if t.distribution == "table":
        h, counts = np.unique(np.asarray(t.heights, float), return_counts=True)
        return h + mu, counts / counts.sum(), "discrete"
    u = (np.arange(S) + 0.5) / S
    if t.distribution == "normal":
        h = mu + t.sigma * scipy.special.ndtri(u)
    else:
        h = mu + t.sigma * (2.0 * u - 1.0)
    return h, np.full(S, 1.0 / S), "continuous"


def _cdf(cfg: Config, mu: float, h: float) -> float:
    t = cfg.terrain
    if t.distribution == "normal":
        return float(scipy.special.ndtr((h - mu) / t.sigma))
    return float(np.clip((h - mu + t.sigma) / (2.0 * t.sigma), 0.0, 1.0))


def _sf(cfg: Config, mu: float, h: float) -> float:
    t = cfg.terrain
    if t.distribution == "normal":
        return float(scipy.special.ndtr(-((h - mu) / t.sigma)))
    return float(np.clip((mu + t.sigma - h) / (2.0 * t.sigma), 0.0, 1.0))


def far_points(cfg: Config, mu: float) -> tuple[float, float]:
    """The heights out to which the edges are searched where an extreme stratum survives."""
    t = cfg.terrain
    if t.distribution == "normal":
        return mu - TAIL_SIGMAS * t.sigma, mu + TAIL_SIGMAS * t.sigma
    return mu - t.sigma, mu + t.sigma


# ---- the lockstep driver -----------------------------------------------------------------------------


def _counted(results, prob, ok, kind, err) -> tuple:
    """A row whose failures are counted from the strata (discrete, none survived, or not one interval)."""
    codes = {}
    for (c, _), p in zip(results, prob):
        if c != _OK:
            codes[int(c)] = codes.get(int(c), 0.0) + float(p)
    p_fall = float(prob[~ok].sum())
    surv = [(sd, float(p)) for (c, sd), p in zip(results, prob) if c == _OK]
    return p_fall, 0.0, surv, codes, kind == "continuous" and ok.any() and not _contiguous(ok), err


def _bisect(step: BatchStep, sdot: np.ndarray, h_ok: np.ndarray, h_bad: np.ndarray, code_bad: np.ndarray) -> None:
    """All brackets (in place) down to EDGE_TOL, ``_edge``'s midpoints: one batch per level over those still
    bisecting. ``sdot``: each bracket's bin."""
    live = np.flatnonzero(np.abs(h_bad - h_ok) > EDGE_TOL)
    while live.size:
        mid = 0.5 * (h_ok[live] + h_bad[live])
        code = step.many(sdot[live], mid)[0]
        good = code == _OK
        h_ok[live[good]] = mid[good]
        h_bad[live[~good]] = mid[~good]
        code_bad[live[~good]] = code[~good]
        live = live[np.abs(h_bad[live] - h_ok[live]) > EDGE_TOL]


def lockstep_rows(cfg: Config, problem: Problem, centres: np.ndarray, step: BatchStep) -> list[tuple]:
    """``_bin_row`` of every bin centre in ``centres``, asking ``step.many`` in lockstep."""
    h, prob, kind = strata(cfg, problem)
    centres = np.asarray(centres, dtype=np.float64)
    B, S = len(centres), len(h)
    # bin-major: each bin's sdot in one run (a scalar map keeps the zero dynamics of the last sdot asked)
    c, nxt, e = (a.reshape(B, S) for a in step.many(np.repeat(centres, S), np.tile(h, B)))
    ok = c == _OK
    n_ok = ok.sum(axis=1)
    first, last = ok.argmax(axis=1), S - 1 - ok[:, ::-1].argmax(axis=1)
    interval = (n_ok > 0) & (last - first + 1 == n_ok) & (kind != "discrete")  # else counted
    rows = [None] * B
    mu = _shift(cfg, problem)
    far = far_points(cfg, mu)
    strata_of = {}  # bin -> (its strata's (code, next sdot), section error), the bins whose edges are searched
    sides, probes = [], []  # each (bin, side) of those: [bin, side (0 lo, 1 hi), h_ok, h_bad, code at h_bad]
    for b, (cb, sb, eb, okb) in enumerate(zip(c.tolist(), nxt.tolist(), e.tolist(), ok.tolist())):
        err = max([x for x, o in zip(eb, okb) if o], default=0.0)
        results = list(zip(cb, sb))
        if not interval[b]:
            rows[b] = _counted(results, prob, ok[b], kind, err)
            continue
        strata_of[b] = results, err
        lo, hi = int(first[b]), int(last[b])
        for side, idx, nbr in ((0, lo, lo - 1), (1, hi, hi + 1)):
            if 0 <= nbr < S:
                sides.append([b, side, float(h[idx]), float(h[nbr]), cb[nbr]])
            else:
                probes.append(len(sides))
                sides.append([b, side, float(h[idx]), far[side], None])
    tails = {}
    if probes:
        pc = step.many(centres[[sides[k][0] for k in probes]], np.array([sides[k][3] for k in probes]))[0]
        for k, code in zip(probes, pc.tolist()):
            b, side, _, h_far, _ = sides[k]
            if code == _OK:  # survived out to the far point: the tail beyond is unresolved
                tails[b, side] = _cdf(cfg, mu, h_far) if side == 0 else _sf(cfg, mu, h_far)
            sides[k][4] = code
    open_ = [s for s in sides if (s[0], s[1]) not in tails]
    h_ok = np.array([s[2] for s in open_], dtype=np.float64)
    h_bad = np.array([s[3] for s in open_], dtype=np.float64)
    code_bad = np.array([s[4] for s in open_], dtype=np.int64)
    _bisect(step, centres[[s[0] for s in open_]], h_ok, h_bad, code_bad)
    edges = {(s[0], s[1]): (edge, code) for s, edge, code in zip(open_, h_ok.tolist(), code_bad.tolist())}
    for b, (results, err) in strata_of.items():
        tail, p_fall, codes = 0.0, 0.0, {}
        for side in (0, 1):  # lo, then hi: _bin_row's order of the sums
            if (b, side) in tails:
                tail += tails[b, side]
                continue
            edge, code = edges[b, side]
            p = _cdf(cfg, mu, edge) if side == 0 else _sf(cfg, mu, edge)
            p_fall += p
            codes[code] = codes.get(code, 0.0) + p
        w = (1.0 - p_fall) / int(n_ok[b])
        rows[b] = (p_fall, tail, [(sd, w) for (cc, sd) in results if cc == _OK], codes, False, err)
    return rows
