"""Law 1's outcomes from its affine step (zeta(1) = a zeta(0) + b, completing on one interval of
zeta(0)) against the kernel's step by step, across the basin and around both of its edges."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.problem import Problem


@pytest.fixture(scope="module")
def law1():
    return Problem.from_config(load_config(None, [])).zero_dynamics()


def test_affine_outcomes_equal_the_kernel_across_the_basin_and_at_its_edges(law1):
    a, b, lo, hi = law1.law1_affine
    edges = law1.alpha * np.sqrt(2.0 * np.array([lo, hi]))
    x = np.concatenate([np.linspace(0.3, 9.0, 1500)] + [e * (1.0 + np.linspace(-3e-6, 3e-6, 61)) for e in edges])
    codes_k, y_k, _ = law1.steps(x / law1.alpha)
    codes_a, y_a, dur = law1.steps(x / law1.alpha, durations=False)
    assert np.array_equal(codes_k, codes_a)
    ok = codes_k == 0
    assert 0.2 < ok.mean() < 0.9  # both sides of the basin are in the grid
    assert np.max(np.abs(y_a[ok] - y_k[ok]) / y_k[ok]) < 1e-13
    assert np.isnan(dur[ok]).mean() > 0.9  # the affine map served the inside
    assert np.array_equal(np.isnan(law1.return_map(x * 1.0)), ~ok)


def test_the_basin_of_the_affine_map_is_the_search_cycle_basin(law1):
    from copwalk.problem.reduced import search_cycle

    _, _, lo, hi = law1.law1_affine
    cyc = search_cycle(law1)
    assert abs(law1.alpha * np.sqrt(2.0 * lo) - cyc.basin_min) < 1e-12 * cyc.basin_min
    assert abs(law1.alpha * np.sqrt(2.0 * hi) - cyc.basin_max) < 1e-12 * cyc.basin_max


def test_law2_has_no_affine_map():
    z = Problem.from_config(load_config(None, ["control.law=2"])).zero_dynamics()
    assert z.law1_affine is None
