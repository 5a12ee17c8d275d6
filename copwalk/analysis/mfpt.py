"""Mean first-passage time on rough ground (Byl & Tedrake, 2009), from a Markov chain over sdot.

>>> from copwalk.analysis.mfpt import mfpt
>>> res = mfpt(cfg)                  # cfg.terrain: normal sigma; cfg.mfpt: bins, samples
>>> res.mfpt, res.expected_steps, res.stationary

Once the finite-time controller has put the joints back on the path, the state is sdot alone. On rough
ground that is *not* true at the start of a step: the impact on a foothold at another height leaves
dq+ off q'(0) (whatever the restart rule), and the tracking transient that follows is where the
robot may take off or tip its foot. So the chain's section is mid-step, s = ``mfpt.section`` (0.5),
where the transient is over (``section_error`` records the largest tracking error met there): its
states are ``mfpt.bins`` bins of sdot(section) over [sdot_min, sdot_max] plus an absorbing *fallen*
state. Row i comes from full-order simulations (:func:`copwalk.core.hybrid.simulate_steps`) started on
the path at s = section with sdot = the bin's centre, through the impact on a foothold at height h
(restart by ``sim.restart``) and the next step's transient, to s = section of the next step
(``PU_STOP``; with path.toe_roll the contact-mode simulator's, copwalk.analysis.toe_run.toe_walk):

* the heights are the ``mfpt.samples`` strata midpoints of the distribution, h_j = F^-1((j + 1/2)/S)
  (normal, uniform; a ``table`` uses its heights with their probabilities, exactly);
* the failure probability is not counted from the samples but computed from the survivable interval:
  the edges between failing and surviving strata are found by bisection on the outcome, and
  p_fall = F(h_lo) + 1 - F(h_hi) from the distribution's CDF (scipy.special.ndtr, the bits of scipy.stats.norm), so that it resolves
  probabilities far below 1/S. Where even the extreme strata survive, the edge is searched out to
  TAIL_SIGMAS sigma; a height that far that is still survived leaves the tail beyond it unresolved
  (``tail``): the chain cannot tell an MFPT above ``resolvable_bound`` = min(1 / (pi . tail), 1e12)
  from infinity (pi . tail is 1e-23 for a normal distribution; 1e12 because ARPACK gives pi to about
  1e-13 of its largest entry, and smaller entries are set to 0). If the surviving strata are not contiguous the
  interval assumption fails and the strata are counted instead (``non_interval`` bins);
* each surviving stratum carries (1 - p_fall) / (survivors) to the two bins nearest to its next
  sdot(0), split linearly (hat functions); a next sdot outside the grid goes to the edge bin
  (``clamped`` counts the weight).

A row is :func:`_bin_row`'s; a step map with a batch form (a ``BatchStep``) gets the same rows for a chunk's
bins at once, in lockstep (:func:`copwalk.analysis.mfpt_batch.lockstep_rows`).

From the transient block Q (sparse): the quasi-stationary distribution pi (left eigenvector of the
largest eigenvalue lambda_2 of the whole chain, scipy.sparse.linalg.eigs), 1 - lambda_2 = pi.p_fall /
pi.1 (an identity for the eigenvector, computed without the cancellation of 1 - lambda_2), the MFPT
1 / (1 - lambda_2), and the expected steps to failure from each bin, (I - Q) m = 1 (spsolve; infinite
where failure is not certain). Steps are transitions of the chain (section to section), counted
including the one that fails.

``monte_carlo(cfg, n)``: n full-order walks from the cycle start (s = 0) on i.i.d. heights (stream
k + 1 of ``terrain.seed`` for walk k), each up to ``mfpt.mc_steps`` steps, for the cross-check of the
chain's expected steps from the cycle's sdot(section); a walk that fails in step j counts j
transitions if it failed after the section, j - 1 before. Both take an injected ``map``.
"""

from __future__ import annotations

import builtins
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse

from copwalk.analysis.mfpt_batch import (EDGE_TOL, TAIL_SIGMAS, BatchStep, _cdf, _sf, _shift, far_points,  # noqa: F401
                                         lockstep_rows, looped, strata)
from copwalk.analysis.mfpt_chain import PI_FLOOR, _contiguous, _expected_steps, _quasi_stationary, _reach  # noqa: F401
from copwalk.analysis.correction import correction_summary, section_problem
from copwalk.analysis.terrain import draw_heights, rng_of
from copwalk.analysis.toe_push import on_path as toe_on_path
from copwalk.analysis.toe_run import toe_walk
from copwalk.config import Config, to_yaml
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core.step_table import T_TIMPACT
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

MAX_RESOLVED = 1e12  # steps: escape rates below 1e-12 are below the eigenvector's accuracy
CHUNK = 25  # bins per task of the full-order chain (in lockstep: 25 to 200 made no difference, bench_mfpt_lockstep.py)
# the reduced chain is one task: its cost is per height (a landing, a table) and the bins' shallow bisection levels
# share heights, so one lockstep over every bin asks ~20 % fewer heights in 8x fewer calls (docs/robustness.md)
SDOT_RANGE = (0.4, 1.8)  # default grid, in units of the cyclic sdot(0)
_NO_PUSH = None
CENSORED = (Outcome.COMPLETED, Outcome.MAX_TIME)  # Monte Carlo walks that did not fall


def _no_push():
    global _NO_PUSH
    if _NO_PUSH is None:
        from copwalk.analysis.simulate import no_push
        _NO_PUSH = no_push()
    return _NO_PUSH


def on_path(problem: Problem, sdot: float, s: float = 0.0) -> np.ndarray:
    if getattr(problem.config.path, "toe_roll", None) is not None:  # the foot turned in the rotation
        return toe_on_path(problem, sdot, s)
    q0, d1, _ = problem.reference.point(s)
    x = np.zeros(cl.N_X)
    x[cl.X_Q : cl.X_Q + 5] = q0
    x[cl.X_DQ : cl.X_DQ + 5] = d1 * sdot
    x[cl.X_S] = s
    x[cl.X_SD] = sdot
    return x


def _stop_at(step: int, s: float) -> np.ndarray:
    push = _no_push().copy()
    push[hy.PU_STEP], push[hy.PU_S], push[hy.PU_STOP] = step, s, 1.0
    return push


def walk(problem: Problem, x0: np.ndarray, ground: np.ndarray, push: np.ndarray | None = None):
    """(code, steps completed, step where it ended, s there, end state) of len(ground) steps.

    ``sim.max_time`` is allowed *per step*: a walk of thousands of steps is not a run of the
    ``simulate`` command, and a limit on its total time would end long walks as ``max_time`` (which
    the Monte Carlo walks once counted as falls, biasing their mean low at small sigma)."""
    sim = problem.config.sim
    n = len(ground)
    if getattr(problem.config.path, "toe_roll", None) is not None:  # contact modes: the SciPy-driven plant
        return toe_walk(problem, x0, ground, push, sim.max_time * max(n, 1))
    code, _, step, s_end, y, _, table, *_ = hy.simulate_steps(
        x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.closed_loop_lp,
        problem.ctrl, n, sim.rtol, sim.atol, sim.max_time * max(n, 1), False, 0, ground, problem.restart,
        _no_push() if push is None else push, *hy.tangent_work(0))
    done = int(np.sum(np.isfinite(table[:, T_TIMPACT]))) if table.shape[0] else 0
    return int(code), done, int(step), float(s_end), y


def transition(problem: Problem, sdot: float, h: float) -> tuple[int, float, float]:
    """(outcome code, sdot at the next section, tracking error there) from the path at the section
    with ``sdot``, through the landing at height h and the next step's start."""
    s_sec = problem.config.mfpt.section
    code, done, _, _, y = walk(problem, on_path(problem, sdot, s_sec), np.array([h, 0.0]), _stop_at(2, s_sec))
    if code == Outcome.COMPLETED and done > 1:  # the next step landed (on level ground) before the section
        return int(Outcome.SCUFF), math.nan, math.nan
    if code != Outcome.COMPLETED:
        return code, math.nan, math.nan
    q = problem.reference.point(s_sec)[0]
    return code, float(y[cl.X_SD]), float(np.max(np.abs(y[cl.X_Q : cl.X_Q + 5] - q)))


def one_step(problem: Problem, sdot: float, h: float) -> tuple[int, float]:
    code, sd, _ = transition(problem, sdot, h)
    return code, sd


def cycle_section_sdot(problem: Problem) -> float:
    """sdot at the section of the (flat-ground) cycle: from the cycle start, stopped there."""
    c0 = problem.cycle.fixed_point / problem.alpha
    code, _, _, _, y = walk(problem, on_path(problem, c0), np.zeros(1), _stop_at(1, problem.config.mfpt.section))
    return float(y[cl.X_SD]) if code == Outcome.COMPLETED else math.nan


def _edge(step, sdot0: float, h_ok: float, h_bad: float) -> tuple[float, int]:
    """Bisection between a survived and a failed height: (the survivable edge, failing code there)."""
    code_bad = None
    while abs(h_bad - h_ok) > EDGE_TOL:
        mid = 0.5 * (h_ok + h_bad)
        code = step(sdot0, mid)[0]
        if code == Outcome.COMPLETED:
            h_ok = mid
        else:
            h_bad, code_bad = mid, code
    if code_bad is None:
        code_bad = step(sdot0, h_bad)[0]
    return h_ok, int(code_bad)


def one_step_map(cfg: Config, problem: Problem):
    """The chain's transition (sdot, h) -> (code, next sdot, tracking error at the section) of ``mfpt.model``:
    full-order simulations (:func:`transition`) or the reduced model with the post-impact correction
    (:class:`copwalk.problem.rough.RoughMap`, one per config in a process; with its batch form, a
    :class:`copwalk.analysis.mfpt_batch.BatchStep`); an unknown model is an error."""
    model = cfg.mfpt.model
    if model == "full":
        return lambda sdot, h: transition(problem, sdot, h)
    if model == "reduced":  # its batch form, RoughMap.transitions (= looped(transition)): chunks in lockstep
        rm = _rough_map(cfg, problem)
        return BatchStep(rm.transition, rm.transitions)
    raise ValueError(f"mfpt.model: unknown model {model!r}")


_ROUGH = {}  # config hash -> RoughMap (its per-height cache is what makes it fast)


def _rough_map(cfg: Config, problem: Problem):
    from copwalk.config import config_hash
    from copwalk.problem.rough import RoughMap

    key = config_hash(cfg)
    if key not in _ROUGH:
        _ROUGH.clear()  # one config at a time
        _ROUGH[key] = RoughMap(problem)
    return _ROUGH[key]


def _check_model(cfg: Config) -> None:
    """The reduced model only where it is the full-order motion (copwalk.problem.rough.refusal_of)."""
    from copwalk.problem import ProblemError
    from copwalk.problem.rough import refusal_of

    if cfg.mfpt.model == "reduced" and (why := refusal_of(cfg)):
        raise ProblemError(cfg.source, *why)


def section_sdot(cfg: Config, problem: Problem) -> float:
    """sdot at the section of the flat-ground cycle, by the chain's model."""
    if cfg.mfpt.model == "reduced":
        return _rough_map(cfg, problem).section_sdot(problem.cycle.fixed_point / problem.alpha)
    return cycle_section_sdot(problem)


def _bin_row(cfg: Config, problem: Problem, sdot0: float, step=None):
    """One bin: (p_fall, tail, [(next sdot, weight)], {code: probability}, non_interval, section error);
    ``step``: the transition (:func:`one_step_map`, full-order by default)."""
    step = step or one_step_map(cfg, problem)
    h, prob, kind = strata(cfg, problem)
    full = [step(sdot0, float(x)) for x in h]
    err = max([e for c, _, e in full if c == Outcome.COMPLETED], default=0.0)
    results = [(c, sd) for c, sd, _ in full]
    ok = np.array([c == Outcome.COMPLETED for c, _ in results])
    codes = {}
    if kind == "discrete" or not ok.any() or not _contiguous(ok):
        for (c, _), p in zip(results, prob):
            if c != Outcome.COMPLETED:
                codes[int(c)] = codes.get(int(c), 0.0) + float(p)
        p_fall = float(prob[~ok].sum())
        surv = [(sd, float(p)) for (c, sd), p in zip(results, prob) if c == Outcome.COMPLETED]
        return p_fall, 0.0, surv, codes, kind == "continuous" and ok.any() and not _contiguous(ok), err
    mu = _shift(cfg, problem)
    first, last = int(np.argmax(ok)), len(ok) - 1 - int(np.argmax(ok[::-1]))
    tail = 0.0
    lo_far, hi_far = far_points(cfg, mu)
    p_fall = 0.0
    for side, idx, nbr, far in (("lo", first, first - 1, lo_far), ("hi", last, last + 1, hi_far)):
        if 0 <= nbr < len(ok):
            edge, code = _edge(step, sdot0, float(h[idx]), float(h[nbr]))
        else:
            code = step(sdot0, far)[0]
            if code == Outcome.COMPLETED:  # survived out to the far point: the tail beyond is unresolved
                tail += _cdf(cfg, mu, far) if side == "lo" else _sf(cfg, mu, far)
                continue
            edge, code = _edge(step, sdot0, float(h[idx]), far)
        p = _cdf(cfg, mu, edge) if side == "lo" else _sf(cfg, mu, edge)
        p_fall += p
        codes[int(code)] = codes.get(int(code), 0.0) + p
    n_ok = int(ok.sum())
    surv = [(sd, (1.0 - p_fall) / n_ok) for (c, sd) in results if c == Outcome.COMPLETED]
    return p_fall, tail, surv, codes, False, err


def _chunk_task(task):
    cfg, indices, centres = task
    problem = Problem.from_config(cfg)
    step = one_step_map(cfg, problem)
    if isinstance(step, BatchStep):
        return indices, lockstep_rows(cfg, problem, centres, step)
    return indices, [_bin_row(cfg, problem, float(c), step) for c in centres]


# ---- the chain ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MfptResult:
    """The chain, its MFPT and (optionally) the Monte Carlo cross-check."""

    law: int
    kvs: float
    distribution: str
    sigma: float  # m
    slope: float  # deg
    seed: int
    restart: str
    section: float  # the section's phase s
    edges: np.ndarray  # (bins + 1,) sdot at the section, 1/s
    centres: np.ndarray  # (bins,) 1/s
    p_fall: np.ndarray  # (bins,) per-step failure probability from each bin
    tail: np.ndarray  # (bins,) unresolved tail probability (survived out to TAIL_SIGMAS)
    q_rows: np.ndarray  # COO of the transient block Q
    q_cols: np.ndarray
    q_vals: np.ndarray
    fail_codes: np.ndarray  # (n_codes,) outcome codes of the failures
    fail_probs: np.ndarray  # (bins, n_codes) probability of each failure from each bin
    lambda2: float
    mfpt: float  # 1 / (1 - lambda2), steps (inf: no failure reachable from pi)
    resolvable_bound: float  # steps: above it the chain cannot tell the MFPT from infinity
    expected_steps: np.ndarray  # (bins,) expected steps to failure from each bin (inf where not certain)
    stationary: np.ndarray  # (bins,) quasi-stationary distribution of sdot(0), sums to 1
    stationary_mean: float  # 1/s
    cycle_sdot0: float  # the flat-ground cycle's sdot at the section, 1/s
    start_expected_steps: float  # expected steps from the cycle's section sdot (interpolated)
    section_error: float  # rad, largest max |q - q^d| at the next section over the transitions
    clamped: float  # total weight sent to the edge bins from outside the grid
    non_interval: int  # bins where the survivable heights were not one interval
    simulations: int
    mc_steps: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # steps to failure per walk
    mc_codes: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # outcome per walk
    mc_max_steps: int = 0
    config_yaml: str = field(default="", repr=False)

    @property
    def Q(self) -> scipy.sparse.csr_matrix:
        n = len(self.centres)
        return scipy.sparse.csr_matrix((self.q_vals, (self.q_rows, self.q_cols)), shape=(n, n))

    @property
    def above_bound(self) -> bool:
        return not self.mfpt < self.resolvable_bound

    def failure_modes(self) -> dict:
        """Share of each outcome among the quasi-stationary failures."""
        w = self.stationary @ self.fail_probs
        tot = w.sum()
        return {Outcome(int(c)).label: float(v / tot) for c, v in zip(self.fail_codes, w)} if tot > 0 else {}

    def monte_carlo_estimate(self) -> tuple[float, float, int]:
        """(mean steps to failure, its standard error, censored walks) of the Monte Carlo walks."""
        n = len(self.mc_steps)
        if n == 0:
            return math.nan, math.nan, 0
        v = self.mc_steps.astype(float)
        return float(v.mean()), float(v.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan, \
            int(np.sum(np.isin(self.mc_codes, [int(c) for c in CENSORED])))

    def summary(self) -> dict:
        num = lambda v: float(v) if math.isfinite(float(v)) else None  # noqa: E731
        mean, se, cens = self.monte_carlo_estimate()
        return {"law": self.law, "kvs": self.kvs, "distribution": self.distribution, "sigma": self.sigma,
                "seed": self.seed, "restart": self.restart, "bins": len(self.centres), "lambda2": self.lambda2,
                "mfpt": num(self.mfpt), "above_bound": self.above_bound, "resolvable_bound": num(self.resolvable_bound),
                "start_expected_steps": num(self.start_expected_steps), "stationary_mean": num(self.stationary_mean),
                "cycle_sdot0": self.cycle_sdot0, "failure_modes": self.failure_modes(), "clamped": self.clamped,
                "non_interval": self.non_interval, "simulations": self.simulations,
                "monte_carlo": {"walks": len(self.mc_steps), "mean": num(mean), "stderr": num(se), "censored": cens,
                                "max_steps": self.mc_max_steps}} | correction_summary(self.config_yaml)


def grid(cfg: Config, problem: Problem, c0: float) -> np.ndarray:
    lo = cfg.mfpt.sdot_min or SDOT_RANGE[0] * c0
    hi = cfg.mfpt.sdot_max or SDOT_RANGE[1] * c0
    return np.linspace(lo, hi, cfg.mfpt.bins + 1)


def _hat(edges: np.ndarray, centres: np.ndarray, v: float) -> tuple[int, int, float, bool]:
    """(bin a, bin b, weight of b, clamped) of the linear split of v between the nearest centres."""
    n = len(centres)
    if v <= centres[0] or v >= centres[-1]:
        k = 0 if v <= centres[0] else n - 1
        return k, k, 0.0, bool(v < edges[0] or v > edges[-1])
    x = (v - centres[0]) / (centres[1] - centres[0])
    a = min(int(x), n - 2)
    return a, a + 1, float(x - a), False


def build_chain(cfg: Config, map=builtins.map) -> MfptResult:
    """The chain of ``cfg`` (its terrain, law and mfpt sections); ``map`` runs chunks of bins."""
    problem = Problem.from_config(cfg)
    _check_model(cfg)
    c0 = section_sdot(cfg, problem)
    edges = grid(cfg, problem, c0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    n = len(centres)
    chunk = n if cfg.mfpt.model == "reduced" else CHUNK
    tasks = [(cfg, np.arange(i, min(i + chunk, n)), centres[i : i + chunk]) for i in range(0, n, chunk)]
    rows = [None] * n
    for indices, out in map(_chunk_task, tasks):
        for i, r in zip(indices, out):
            rows[int(i)] = r
    p_fall = np.array([r[0] for r in rows])
    tail = np.array([r[1] for r in rows])
    codes = sorted({c for r in rows for c in r[3]})
    fail_probs = np.zeros((n, len(codes)))
    ri, ci, vi = [], [], []
    clamped = 0.0
    for i, (_, _, surv, cd, _, _) in enumerate(rows):
        for k, c in enumerate(codes):
            fail_probs[i, k] = cd.get(c, 0.0)
        for sd, wgt in surv:
            a, b, fb, cl_ = _hat(edges, centres, sd)
            clamped += wgt if cl_ else 0.0
            ri += [i, i]
            ci += [a, b]
            vi += [wgt * (1.0 - fb), wgt * fb]
    Q = scipy.sparse.csr_matrix((vi, (ri, ci)), shape=(n, n))
    Q.sum_duplicates()
    coo = Q.tocoo()
    pi, lam2, mfpt_val = _quasi_stationary(Q, p_fall)
    bound = min(MAX_RESOLVED, 1.0 / float(pi @ tail) if float(pi @ tail) > 0 else math.inf)
    m = _expected_steps(Q, p_fall)
    a, b, fb, _ = _hat(edges, centres, c0)
    start = (1 - fb) * m[a] + fb * m[b] if np.isfinite(m[a]) and np.isfinite(m[b]) else math.inf
    sims = sum(len(r[2]) for r in rows)  # a lower bound on the simulations (the strata); edges add ~20 per side
    t = cfg.terrain
    return MfptResult(law=int(cfg.control.law), kvs=float(cfg.control.kvs), distribution=t.distribution,
                      sigma=float(t.sigma), slope=float(t.slope), seed=int(t.seed), restart=cfg.sim.restart,
                      edges=edges, centres=centres, p_fall=p_fall, tail=tail, q_rows=coo.row.astype(np.int64),
                      q_cols=coo.col.astype(np.int64), q_vals=coo.data.astype(np.float64),
                      section=float(cfg.mfpt.section), section_error=float(max(r[5] for r in rows)),
                      fail_codes=np.array(codes, dtype=np.int64), fail_probs=fail_probs, lambda2=lam2,
                      mfpt=mfpt_val, resolvable_bound=bound, expected_steps=m, stationary=pi,
                      stationary_mean=float(pi @ centres), cycle_sdot0=float(c0), start_expected_steps=float(start),
                      clamped=float(clamped), non_interval=int(sum(r[4] for r in rows)), simulations=int(sims),
                      config_yaml=to_yaml(cfg))


def mfpt(cfg: Config, map=builtins.map, monte_carlo_walks: int = 0) -> MfptResult:
    """The chain and, with ``monte_carlo_walks`` > 0, that many full-order walks for the cross-check.
    Raises ValueError for a correction that has not blended out by the section (``section_problem``)."""
    if (why := section_problem(cfg)) is not None:
        raise ValueError(why)
    res = build_chain(cfg, map)
    if monte_carlo_walks:
        steps, codes = monte_carlo(cfg, monte_carlo_walks, map)
        import dataclasses
        res = dataclasses.replace(res, mc_steps=steps, mc_codes=codes, mc_max_steps=int(cfg.mfpt.mc_steps))
    return res


# ---- Monte Carlo ---------------------------------------------------------------------------------------


def _walk_task(task):
    cfg, walks = task
    problem = Problem.from_config(cfg)
    if cfg.mfpt.model == "reduced":
        return _reduced_walks(cfg, problem, walks)
    x0 = on_path(problem, problem.cycle.fixed_point / problem.alpha)
    L = float(np.real(problem.reference.step_length))
    out = []
    for k in walks:
        ground = draw_heights(cfg.terrain, cfg.mfpt.mc_steps, rng_of(cfg.terrain, int(k) + 1), L)
        code, done, step, s_end, _ = walk(problem, x0, ground)
        if code in CENSORED:  # not a fall: the walk's length is a lower bound
            out.append((int(k), done, code))
        else:  # transitions begun: the sections passed, plus the failing one
            out.append((int(k), step if s_end >= cfg.mfpt.section else step - 1, code))
    return out


def _reduced_walks(cfg: Config, problem: Problem, walks) -> list:
    """Walks of the reduced map from the cycle's section sdot on the heights of the full-order walks
    (stream k + 1): the transitions begun, the failing one included; mc_steps if none fails."""
    step = one_step_map(cfg, problem)
    sd0 = section_sdot(cfg, problem)
    L = float(np.real(problem.reference.step_length))
    out = []
    for k in walks:
        ground = draw_heights(cfg.terrain, cfg.mfpt.mc_steps, rng_of(cfg.terrain, int(k) + 1), L)
        sd, n, code = sd0, len(ground), int(Outcome.COMPLETED)
        for j, h in enumerate(ground):
            c, sd, _ = step(sd, float(h))
            if c != Outcome.COMPLETED:
                n, code = j + 1, int(c)
                break
        out.append((int(k), n, code))
    return out


def monte_carlo(cfg: Config, n: int, map=builtins.map, chunk: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """(steps to failure (including the failing step; mc_steps if censored), outcome code) of n walks
    (full-order, or of the reduced map with ``mfpt.model`` = reduced)."""
    Problem.from_config(cfg)
    _check_model(cfg)
    steps = np.zeros(n, np.int64)
    codes = np.zeros(n, np.int64)
    tasks = [(cfg, np.arange(i, min(i + chunk, n))) for i in range(0, n, chunk)]
    for out in map(_walk_task, tasks):
        for k, s, c in out:
            steps[k], codes[k] = s, c
    return steps, codes
