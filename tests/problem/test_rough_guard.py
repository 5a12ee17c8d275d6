"""The landing's guard on the corrected stretch evaluated only where its sign is not proven
(copwalk.core.rough_landing.level_crossing) against the guard at every sample (crossing), on corrected
paths of the reduced map's own landings and on the ground raised and lowered (the impact height moved), so
that the first crossing falls before, inside and after the samples the bound skips; and the bound itself
(swing_bounds) against the heights' slopes on a fine grid."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import rough_landing as rl
from copwalk.core.biped import swing_heights
from copwalk.problem import Problem
from copwalk.problem.rough import GUARD_XTOL, RTOL, RoughMap

BASE = ["terrain.distribution=normal", "terrain.sigma=0.006", "control.correction=bezier", "control.law=1"]


@pytest.fixture(scope="module")
def rm():
    return RoughMap(Problem.from_config(load_config(None, BASE)))


def _paths(rm, wavy=0):
    """The corrected paths of the map's landings, and ``wavy`` paths with random quartics added (guards
    that rise and fall on the stretch: crossings where it falls steeply)."""
    rng = np.random.default_rng(27)
    out = []
    for _ in range(wavy):
        c = np.zeros((5, max(rm.coeffs.shape[1], 5)))
        c[:, : rm.coeffs.shape[1]] += rm.coeffs
        c[:, :5] += rng.normal(0.0, 0.4, (5, 5)) / rm.s_c ** np.arange(5)
        out.append(np.ascontiguousarray(c))
    for h in np.linspace(-0.04, 0.04, 9):
        L = rm._landing(float(h))
        if L.corr_coeffs is not rm.coeffs:
            out.append(np.ascontiguousarray(L.corr_coeffs))
    assert len(out) >= 6
    return out


def test_the_bounds_bound_the_slope_and_the_curvature(rm):
    s = np.linspace(0.0, rm.s_c, 20001)
    ds = s[1] - s[0]
    for cc in _paths(rm, wavy=12):
        g = np.empty(s.shape[0])
        swing_heights(rm.p, cc, s, g)
        slope = np.abs(np.diff(g)) / ds
        curvature = np.abs(np.diff(g, 2)) / ds**2
        rate, curv = rl.swing_bounds(rm.p, cc, 0.0, rm.s_c)
        assert slope.max() <= rate < 10.0 * slope.max()  # bounds, and ones that let samples be skipped
        assert curvature.max() <= curv < 50.0 * curvature.max()


def test_level_crossing_is_crossing_on_every_sample(rm):
    knots = rm.corr_knots
    seen = {"none": 0, "root": 0, "skipped": 0, "armed late": 0}
    for cc in _paths(rm, wavy=12):
        rate, curv = rl.swing_bounds(rm.p, cc, knots[0], knots[-1])
        heights = np.empty(knots.shape[0])
        swing_heights(rm.p, cc, knots, heights)
        for lift in np.linspace(heights.min() - 0.01, heights.max(), 41) - rm.ctrl[cl.K_IMPACT_H]:  # the ground moved
            ctrl = rm.ctrl.copy()
            ctrl[cl.K_IMPACT_H] += lift
            for armed in (False, True):
                g = heights - ctrl[cl.K_IMPACT_H]
                want = rl.crossing(rm.p, cc, rm.cop, rm.cl_lp, ctrl, rm._tag, knots, g, 0.0, armed, GUARD_XTOL, RTOL)
                got = rl.level_crossing(rm.p, cc, rm.cop, rm.cl_lp, ctrl, rm._tag, knots, armed, rate, curv,
                                        GUARD_XTOL, RTOL)
                assert got[0] == want[0] and got[2] == want[2] and got[3] == want[3]
                assert np.float64(got[1]).tobytes() == np.float64(want[1]).tobytes()
                if not want[0]:
                    seen["none"] += 1
                elif want[1] not in knots:
                    seen["root"] += 1
                    # a crossing after samples above that the bound skips
                    first = int(np.searchsorted(knots, want[1]))
                    seen["skipped"] += int(np.count_nonzero(g[:first] > rate * np.diff(knots)[0] + rl.GUARD_SLACK) > 0)
                if not armed and g[0] <= 0.0 and want[0]:
                    seen["armed late"] += 1
    assert all(v > 0 for v in seen.values()), seen
