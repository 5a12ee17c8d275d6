"""copwalk.core.biped.swing_heights against the model's terms it shortcuts: TB_SWING of
:func:`copwalk.core.biped.model_terms` at q^d(s), bit for bit, on the nominal path and on corrected paths
of the reduced rough-ground map (the landing's guard on the corrected stretch); and
copwalk.core.footing.soles_on_path (the landing's guard on a foothold at another height, its touch-down) against
the closed loop's outputs it shortcuts (footing.sole_on_path), the same way."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from copwalk.config import load_config
from copwalk.core.biped import TB_SIZE, TB_SWING, model_terms, swing_heights
from copwalk.core.path import PT_SIZE, path_into
from copwalk.core.closed_loop import A_SOLE_HEEL, A_SOLE_TOE, A_SWING, N_AUX
from copwalk.core.footing import sole_on_path, soles_on_path
from copwalk.problem import Problem
from copwalk.problem.rough import RoughMap


@njit(cache=False)
def _by_model_terms(p, coeffs, s_values, heights):
    pt = np.empty(PT_SIZE)
    w = np.empty(TB_SIZE)
    for i in range(s_values.shape[0]):
        path_into(coeffs, s_values[i], pt, 0)
        model_terms(p, pt, 0, w, 0)
        heights[i] = w[TB_SWING]


@pytest.fixture(scope="module")
def problem():
    return Problem.from_config(load_config(None, ["control.law=1"]))


def test_swing_heights_are_model_terms_bit_for_bit(problem):
    rng = np.random.default_rng(27)
    p = np.ascontiguousarray(problem.pc)
    base = np.ascontiguousarray(problem.reference.coeffs)
    s = np.concatenate([np.linspace(-0.1, 1.3, 2001), rng.uniform(0.0, 1.2, 2000)])
    paths = [base]
    for _ in range(8):  # corrected-like paths: the nominal one plus a random quartic (the correction's degree)
        c = np.zeros((5, max(base.shape[1], 5)))
        c[:, : base.shape[1]] += base
        c[:, :5] += rng.normal(0.0, 0.3, (5, 5))
        paths.append(np.ascontiguousarray(c))
    for c in paths:
        got, want = np.empty(s.shape[0]), np.empty(s.shape[0])
        swing_heights(p, c, s, got)
        _by_model_terms(p, c, s, want)
        assert np.array_equal(got.view(np.int64), want.view(np.int64))
        assert np.ptp(got) > 0.01  # heights that move: the comparison is not of constants


def test_the_soles_are_the_closed_loops_bit_for_bit():
    rm = RoughMap(Problem.from_config(load_config(None, ["control.law=2", "control.correction=bezier",
                                                         "terrain.distribution=normal", "terrain.sigma=0.006"])))
    rng = np.random.default_rng(5)
    s = np.concatenate([np.linspace(-0.1, 1.3, 701), rng.uniform(0.0, 1.2, 300)])
    paths = [rm.coeffs] + [rm.landing(h).corr_coeffs for h in (-0.02, 0.004, 0.03)]
    cols = [A_SWING, A_SOLE_HEEL, A_SOLE_TOE]
    for c in paths:
        c = np.ascontiguousarray(c)
        want = np.empty((s.shape[0], N_AUX))
        sole_on_path(rm.p, c, rm.cop, rm.cl_lp, rm.ctrl, s, want, rm._tag)
        got = np.full((s.shape[0], N_AUX), np.nan)
        soles_on_path(rm.p, c, s, got)
        assert np.array_equal(got[:, cols].view(np.int64), want[:, cols].view(np.int64))
        assert np.all(np.isnan(np.delete(got, cols, axis=1)))  # nothing else written
        assert np.ptp(got[:, A_SOLE_TOE]) > 0.1 and np.ptp(got[:, A_SWING]) > 0.01
