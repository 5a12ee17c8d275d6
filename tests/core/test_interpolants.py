"""The step's interpolants (copwalk.core.interpolants): the fall-back point on the cubic Hermite
interpolant of zeta, and the smallest normal reaction on the parabola through three samples.

hermite_zero answers most intervals from a quick bound (inlined into the step) and calls the search
for the rest; the quick answer must be the search's answer wherever it is given."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.core.interpolants import (_hermite_zero_search, hermite, hermite_stays_positive, hermite_zero,
                                       quadratic_at, quadratic_min)


def _cubics(n, seed):
    """Random Hermite data (values, slopes per unit u), many of them near the quick bound's edge."""
    rng = np.random.default_rng(seed)
    za = rng.uniform(0.01, 2.0, n)
    zb = rng.uniform(-0.5, 2.0, n)
    scale = np.minimum(za, np.abs(zb)) / 0.15
    dza = rng.uniform(-1.5, 1.5, n) * scale
    dzb = rng.uniform(-1.5, 1.5, n) * scale
    return za, zb, dza, dzb


def test_quick_answer_is_the_searchs():
    """Wherever hermite_zero answers -1 without searching, the search answers -1 too, and everywhere
    the two give the same u. Both outcomes occur in the sample, so the test can fail either way."""
    za, zb, dza, dzb = _cubics(20000, 1)
    quick = np.array([hermite_stays_positive(*c) for c in zip(za, zb, dza, dzb)])
    assert 1000 < quick.sum() < len(za) - 1000
    got = np.array([hermite_zero(*c) for c in zip(za, zb, dza, dzb)])
    full = np.array([_hermite_zero_search(*c) for c in zip(za, zb, dza, dzb)])
    np.testing.assert_array_equal(got, full)
    assert np.all(full[quick] == -1.0)
    assert np.sum(full >= 0.0) > 1000


def test_the_quick_bound_is_tight_enough_to_matter():
    """A cubic whose slopes just miss the bound dips below zero (the bound is not vacuous): values 1,
    slopes -4 and +4 per unit u reach 1 - 4u + ... = 0 inside the step."""
    u = hermite_zero(1.0, 1.0, -4.0, 4.0)
    assert 0.0 < u < 0.5
    assert abs(hermite(1.0, 1.0, -4.0, 4.0, 1.0, u)) < 1e-12
    # positive on [0, u): it is the first zero
    us = np.linspace(0.0, u, 200, endpoint=False)
    assert np.all([hermite(1.0, 1.0, -4.0, 4.0, 1.0, v) > 0.0 for v in us])


def test_first_zero_when_the_end_is_below_zero():
    """zb < 0 with both slopes the secant's: the interpolant is the line 1 - 2u, its zero u = 1/2."""
    za, zb = 1.0, -1.0
    dz = zb - za  # the secant's slope: the Hermite cubic is that line
    u = hermite_zero(za, zb, dz, dz)
    assert u == pytest.approx(0.5, abs=1e-15)


def test_parabola_minimum_inside_and_at_the_samples():
    """(u - 0.3)^2 + 2 sampled at 0, 1/2, 1: minimum 2 at u = 0.3; a rising parabola's is its first sample."""
    f = lambda u: (u - 0.3) ** 2 + 2.0
    best, u = quadratic_min(f(0.0), f(0.5), f(1.0))
    assert best == pytest.approx(2.0, abs=1e-14) and u == pytest.approx(0.3, abs=1e-14)
    g = lambda u: u * u + u + 1.0
    assert quadratic_min(g(0.0), g(0.5), g(1.0)) == (1.0, 0.0)
    assert quadratic_at(f(0.0), f(0.5), f(1.0), 0.8) == pytest.approx(f(0.8), abs=1e-14)
