"""The terrain sampler's distributions pinned by their moments on a large seeded sample: each bound is
five standard errors of the estimate, so a sampler off by a few per cent (a normal drawn with 1.05 sigma)
fails, while the seeded sample passes every run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from copwalk.analysis.terrain import draw_heights, rng_of
from copwalk.config.schema import TerrainConfig

N = 200_000
SIGMA = 0.004  # m


def _draw(**kw):
    terrain = TerrainConfig(seed=12345, **kw)
    return draw_heights(terrain, N, rng_of(terrain), step_length=0.46)


def _standardised(h, mean, var):
    z = (h - mean) / math.sqrt(var)
    return float(np.mean(z ** 3)), float(np.mean(z ** 4))


def test_normal_heights_have_the_normal_moments():
    h = _draw(distribution="normal", sigma=SIGMA)
    assert abs(h.mean()) < 5 * SIGMA / math.sqrt(N)
    assert abs(h.std() - SIGMA) < 5 * SIGMA / math.sqrt(2 * N)  # SE of a normal sample's std
    skew, kurt = _standardised(h, 0.0, SIGMA ** 2)
    assert abs(skew) < 5 * math.sqrt(6 / N) and abs(kurt - 3.0) < 5 * math.sqrt(96 / N)


def test_uniform_heights_have_the_uniform_moments():
    h = _draw(distribution="uniform", sigma=SIGMA)
    var = SIGMA ** 2 / 3
    assert h.min() >= -SIGMA and h.max() <= SIGMA
    assert abs(h.mean()) < 5 * math.sqrt(var / N)
    # var of the sample variance: (mu4 - var^2) / n, mu4 = sigma^4 / 5 for U(-sigma, sigma)
    assert abs(h.var() - var) < 5 * math.sqrt((SIGMA ** 4 / 5 - var ** 2) / N)
    _, kurt = _standardised(h, 0.0, var)
    assert abs(kurt - 1.8) < 0.02


def test_table_heights_are_equally_likely():
    table = (-0.006, -0.002, 0.0, 0.003)
    h = _draw(distribution="table", heights=table)
    assert set(np.unique(h)) == set(table)
    p = 1 / len(table)
    for v in table:
        count = int(np.sum(h == v))
        assert abs(count - N * p) < 5 * math.sqrt(N * p * (1 - p)), (v, count)


def test_slope_adds_its_rise_to_every_height():
    h = _draw(distribution="normal", sigma=SIGMA, slope=2.0)
    rise = math.tan(math.radians(2.0)) * 0.46
    flat = _draw(distribution="normal", sigma=SIGMA)
    assert np.allclose(h - flat, rise, rtol=0, atol=1e-15)


@pytest.mark.parametrize("kind", ["normal", "uniform"])
def test_zero_sigma_is_flat(kind):
    assert not np.any(_draw(distribution=kind, sigma=0.0))
