"""The MFPT chain: its linear algebra against dense numpy, sigma = 0, and (slow) the chain against
full-order Monte Carlo walks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse

from copwalk.analysis import mfpt as M
from copwalk.config import load_config
from copwalk.outcomes import Outcome


def test_quasi_stationary_mfpt_and_expected_steps_equal_dense_algebra():
    rng = np.random.default_rng(3)
    n = 30
    P = rng.random((n, n)) * (rng.random((n, n)) < 0.3)
    p_fall = rng.uniform(0.0, 0.05, n)
    p_fall[:10] = 0.0  # some bins never fail directly
    P *= ((1 - p_fall) / P.sum(axis=1))[:, None]
    Q = scipy.sparse.csr_matrix(P)
    pi, lam2, mfpt = M._quasi_stationary(Q, p_fall)
    vals, vecs = np.linalg.eig(P.T)
    k = int(np.argmax(np.abs(vals)))
    ref = np.abs(np.real(vecs[:, k]))
    ref /= ref.sum()
    assert np.allclose(pi, ref, atol=1e-12)
    assert lam2 == pytest.approx(float(np.real(vals[k])), abs=1e-13)
    assert mfpt == pytest.approx(1.0 / (1.0 - np.real(vals[k])), rel=1e-10)
    m = M._expected_steps(Q, p_fall)
    assert np.allclose(m, np.linalg.solve(np.eye(n) - P, np.ones(n)), rtol=1e-10)


def test_a_closed_class_that_never_fails_gives_infinite_steps():
    P = np.array([[0.5, 0.5, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    P[0] *= 0.9  # bin 0 fails with 0.1
    p = np.array([0.1, 0.0, 0.0])
    m = M._expected_steps(scipy.sparse.csr_matrix(P), p)
    assert np.all(np.isinf(m))  # from 0 the walk may enter {1, 2} and never fail
    pi, _, mfpt = M._quasi_stationary(scipy.sparse.csr_matrix(P), p)
    assert math.isinf(mfpt)


def test_sigma_zero_never_fails_and_sits_at_the_fixed_point():
    """Flat ground: the MFPT is above the resolvable bound and the quasi-stationary sdot is the cycle's."""
    cfg = load_config(None, ["terrain.distribution=normal", "terrain.sigma=0", "mfpt.bins=40"])
    res = M.build_chain(cfg)
    assert res.above_bound and math.isinf(res.mfpt)
    width = res.edges[1] - res.edges[0]
    assert abs(res.stationary_mean - res.cycle_sdot0) < width


@pytest.mark.slow
def test_walks_fall_where_the_one_step_interval_says_and_the_chain_is_its_rate():
    """sigma = 4 mm (MFPT 65 steps; the walks outlast sim.max_time, 30 s = 72 steps, the case that caught
    walks ended at max_time being counted as falls). Sample-free checks: each of 300 full-order walks
    falls at the first foothold outside the one-step survivable interval at the cycle (bisected as the
    chain does), and the chain's expected steps equal 1/p of that interval to 1 %. (These 300 seeds are
    an unlucky sample: their mean, 54.9 +- 3.2, is 3.3 s.e. below the chain's 65.4, and the same seeds
    judged by the interval give the same 54.9; docs/robustness.md checks the 95 % interval with 1000.)"""
    import scipy.stats

    from copwalk.analysis.terrain import draw_heights, rng_of
    from copwalk.problem import Problem

    sigma = 0.004
    cfg = load_config(None, ["terrain.distribution=normal", f"terrain.sigma={sigma}", "mfpt.bins=200",
                             "mfpt.samples=8", "mfpt.mc_steps=1000"])
    res = M.mfpt(cfg, monte_carlo_walks=300)
    problem = Problem.from_config(cfg)
    sdot = M.cycle_section_sdot(problem)
    lo, _ = M._edge(M.one_step_map(cfg, problem), sdot, 0.0, -M.TAIL_SIGMAS * sigma)
    hi, _ = M._edge(M.one_step_map(cfg, problem), sdot, 0.0, M.TAIL_SIGMAS * sigma)
    first = np.array([np.flatnonzero((h < lo) | (h > hi))[0] + 1 for h in
                      (draw_heights(cfg.terrain, 1000, rng_of(cfg.terrain, k + 1)) for k in range(300))])
    assert np.mean(res.mc_steps == first) >= 0.99, np.flatnonzero(res.mc_steps != first)
    p = scipy.stats.norm.cdf(lo / sigma) + scipy.stats.norm.sf(hi / sigma)
    assert res.start_expected_steps == pytest.approx(1.0 / p, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("sets, sigma", [([], 0.006), (["control.law=2", "control.kvs=20"], 0.006)])
def test_chain_agrees_with_monte_carlo_for_a_short_mfpt(sets, sigma):
    """For sigma = 6 mm (an MFPT of some ten steps) the chain's expected steps from the cycle lie inside
    the 95 % interval (1.96 standard errors) of 300 full-order walks (fixed seeds: deterministic)."""
    cfg = load_config(None, sets + ["terrain.distribution=normal", f"terrain.sigma={sigma}", "mfpt.bins=200",
                                    "mfpt.samples=8", "mfpt.mc_steps=1000"])
    res = M.mfpt(cfg, monte_carlo_walks=300)
    mean, se, censored = res.monte_carlo_estimate()
    assert censored == 0 and 3 < mean < 300
    assert abs(res.start_expected_steps - mean) < 1.96 * se, (res.start_expected_steps, mean, se)
    assert all(Outcome(int(c)) != Outcome.COMPLETED for c in res.mc_codes)


def test_a_walk_longer_than_max_time_is_censored_not_a_fall():
    """sim.max_time bounds each step of a Monte Carlo walk, not the walk: on flat ground, 40 steps
    (16.6 s) with a 5 s limit all complete, and each walk counts as censored at 40 steps."""
    cfg = load_config(None, ["sim.max_time=5", "mfpt.mc_steps=40"])
    steps, codes = M.monte_carlo(cfg, 2)
    assert list(steps) == [40, 40] and all(Outcome(int(c)) == Outcome.COMPLETED for c in codes)
    res = dataclasses.replace(M.build_chain(load_config(None, ["mfpt.bins=20", "sim.max_time=5"])),
                              mc_steps=steps, mc_codes=np.array([Outcome.MAX_TIME, Outcome.COMPLETED]))
    assert res.monte_carlo_estimate()[2] == 2
