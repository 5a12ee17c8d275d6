"""Law 1's search without iterating gives the iterative search's bits: the basin's kernel
(copwalk/core/zd_basin.py) against the Python interpolants (copwalk/problem/edges.py), the affine
map's reference step against the one the kernel's 48-point scan picks, the scan's outcomes against
the kernel's step by step, phi on one float against ``return_map``, and ``search_cycle`` against the
search as it was (the kernel's outcomes on the scan, Brent's method on ``return_map``, the basin on
the Python curve), on the paper's config, the point-foot robot and variants."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from copwalk.config import load_config
from copwalk.problem import Problem, law1
from copwalk.problem import reduced as rd
from copwalk.problem.edges import _Curve, curve_zeta0_bounds

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
CASES = {
    "paper": (None, []),
    "cop -0.04 -> 0.2": (None, ["cop.start=-0.04", "cop.end=0.2"]),
    "cop -0.02 -> 0.1": (None, ["cop.start=-0.02", "cop.end=0.1"]),
    "alpha 1.9": (None, ["path.alpha=1.9"]),
    "grid 200": (None, ["analysis.grid=200"]),
    "point foot": (CONFIGS / "rabbit-point-foot.yaml", []),
}


@pytest.fixture(scope="module", params=list(CASES))
def zdyn(request):
    path, sets = CASES[request.param]
    return Problem.build(load_config(path, sets)).zero_dynamics()


def _kernel_affine(z):
    """law1_affine as it was: the middle completing step of the kernel's scan."""
    codes = z._kernel_steps(0.5 * (rd._AFFINE_SCAN / z.alpha) ** 2)[0]
    ok = np.flatnonzero(codes == 0)
    return z._affine_at(float(rd._AFFINE_SCAN[ok[len(ok) // 2]]))


def _iterative_search(z):
    """search_cycle's law-1 branch as it was: (fixed point, slope, basin_min, basin_max, fixed points)."""
    x = rd._SCAN
    codes, y, _ = z.steps(x / z.alpha, durations=False)
    ok = codes == 0
    g = np.where(ok, y - x, np.nan)
    fixed = []
    for i in range(len(x) - 1):
        if ok[i] and ok[i + 1] and np.sign(g[i]) != np.sign(g[i + 1]):
            root = brentq(lambda v: z.return_map(v)[0] - v, x[i], x[i + 1], xtol=1e-14, rtol=1e-14)
            a, b = rd.affine_map(z, root)
            closed = math.sqrt(2.0 * b / (1.0 - a / z.alpha ** 2))
            fixed.append(float(closed if abs(closed - root) <= 1e-9 * root else root))
    slopes = [rd.slope(z, r) for r in fixed]
    anchor = [r for r, d in zip(fixed, slopes) if abs(d) < 1.0][0]
    lo, hi = curve_zeta0_bounds(_Curve(z, anchor))
    return anchor, slopes[fixed.index(anchor)], z.alpha * math.sqrt(2.0 * lo), z.alpha * math.sqrt(2.0 * hi), fixed


def _edges(z):
    _, _, lo, hi = z.law1_affine
    return np.concatenate([e * (1.0 + np.linspace(-3e-6, 3e-6, 61)) for e in (lo, hi)])


def test_the_basin_kernel_gives_the_python_curves_bits(zdyn):
    fp = rd.search_cycle(zdyn, basin=False).fixed_point
    for x in (0.8 * fp, fp, 1.2 * fp):
        fast = law1.zeta0_bounds(zdyn, x)
        reference = curve_zeta0_bounds(_Curve(zdyn, x))
        assert fast == reference and math.isfinite(fast[0]) and fast[0] < fast[1]


def test_the_affine_maps_reference_step_is_the_kernel_scans(zdyn):
    assert zdyn.law1_affine == _kernel_affine(zdyn)


def test_the_scans_outcomes_are_the_kernels_step_by_step(zdyn):
    sdot0 = np.concatenate([rd._SCAN / zdyn.alpha, np.sqrt(2.0 * _edges(zdyn))])
    z0 = 0.5 * sdot0 ** 2
    codes, sdot1, _ = zdyn._kernel_steps(z0)
    ok, y = zdyn._affine_outcomes(z0, *zdyn.law1_affine)
    assert np.array_equal(ok, codes == 0)
    assert 10 < ok.sum() < len(z0) - 10  # completing and failing steps, both edges crossed
    assert np.array_equal(y[ok], zdyn.steps(sdot0, durations=False)[1][ok])  # steps' own bits
    assert np.max(np.abs(y[ok] / sdot1[ok] - 1.0)) < 1e-13


def test_phi_on_one_float_is_return_maps(zdyn):
    affine = zdyn.law1_affine
    x = np.concatenate([np.linspace(0.3, 9.0, 301), zdyn.alpha * np.sqrt(2.0 * _edges(zdyn))])
    fast = np.array([rd._affine_phi(zdyn, affine, float(v)) for v in x])
    reference = np.array([zdyn.return_map(float(v))[0] for v in x])
    assert np.array_equal(fast, reference, equal_nan=True)
    assert np.isnan(fast).any() and np.isfinite(fast).any()


def test_search_cycle_is_the_iterative_search(zdyn):
    cycle = rd.search_cycle(zdyn)
    fp, slope, lo, hi, fixed = _iterative_search(zdyn)
    assert (cycle.fixed_point, cycle.slope, cycle.basin_min, cycle.basin_max) == (fp, slope, lo, hi)
    assert cycle.fixed_points == tuple(fixed)


def test_the_tables_interval_holds_the_basin_and_one_reference_step_serves(zdyn, monkeypatch):
    _, _, lo, hi = zdyn.law1_affine
    lo_t, hi_t = law1.table_zeta0_interval(zdyn.table)
    assert lo_t <= lo * (1.0 + 1e-12) and hi * (1.0 - 1e-12) <= hi_t
    assert hi_t < 1.01 * hi and lo_t > 0.99 * lo  # close to it: a good guess of the completing steps

    fresh = dataclasses.replace(zdyn)  # law1_affine not computed yet
    calls = {"affine_at": 0, "kernel_steps": 0}
    affine_at, kernel_steps = rd.ZeroDynamics._affine_at, rd.ZeroDynamics._kernel_steps

    def count(name, f):
        def counted(*args):
            calls[name] += 1
            return f(*args)
        return counted

    monkeypatch.setattr(rd.ZeroDynamics, "_affine_at", count("affine_at", affine_at))
    monkeypatch.setattr(rd.ZeroDynamics, "_kernel_steps", count("kernel_steps", kernel_steps))
    assert fresh.law1_affine == zdyn.law1_affine
    assert calls == {"affine_at": 1, "kernel_steps": 0}  # no step run on the 48-point scan
