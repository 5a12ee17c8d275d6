"""copwalk's reduced law-1 analysis of a point-foot walker against the HZD book's closed-form
restricted Poincare map (copwalk.analysis.hzd), which integrates no ODE and solves no impact."""

from __future__ import annotations

from pathlib import Path

import pytest

from copwalk import load_config
from copwalk.analysis.hzd import restricted_map
from copwalk.analysis.poincare import analyse
from copwalk.problem import Problem

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


@pytest.fixture(scope="module")
def rabbit():
    problem = Problem.from_config(load_config(CONFIGS / "rabbit-point-foot.yaml"))
    return problem, restricted_map(problem.pc, problem.reference.coeffs), analyse(problem)


def test_closed_form_slope_is_copwalks_law1_slope(rabbit):
    _, closed, reduced = rabbit
    assert 0.3 < closed.slope < 0.9  # a stable gait, away from the trivial ends
    assert abs(closed.slope - reduced.slope) < 1e-8  # measured 2.1e-12 at analysis.grid 300


def test_closed_form_fixed_point_is_copwalks(rabbit):
    _, closed, reduced = rabbit
    assert abs(closed.fixed_point - reduced.fixed_point) < 1e-8 * reduced.fixed_point
    assert closed.quadrature_error < 1e-10


def test_momentum_about_the_landing_point_is_what_eq_15_restarts_with(rabbit):
    """sigma+ = I(0) sdot-/alpha (copwalk's impact invariant path) equals the momentum about the swing
    contact before impact (conserved through it): copwalk's impact solve agrees with conservation."""
    problem, closed, _ = rabbit
    assert closed.inertia_start / (problem.alpha * closed.inertia_end) == pytest.approx(closed.delta_zero, abs=1e-13)


def test_a_flat_foot_is_refused():
    problem = Problem.from_config(load_config())
    with pytest.raises(ValueError, match="point foot"):
        restricted_map(problem.pc, problem.reference.coeffs)
