"""Reference path q^d(s) of Sect. 5.1 (eq. 15) and the CoP profiles l^d(s)."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import ConfigError, load_config
from copwalk.core import zd_table as zt
from copwalk.core.cop import cop_at
from copwalk.core.impact import relabel
from copwalk.problem import Problem
from copwalk.problem.profiles import profile_of
from copwalk.problem.reference import PathError, check_reference


@pytest.fixture(scope="module")
def ref(robot):
    return Problem.from_config(load_config()).reference


def _problem(overrides):
    return Problem.from_config(load_config(overrides=overrides))


def _profile(overrides):
    """l^d(s, side) of a config's CoP profile, through the one evaluator of the kernels."""
    cop = profile_of(load_config(overrides=overrides).cop).pack(load_config(overrides=overrides).cop)
    return lambda s, side="right": cop_at(cop, float(s), 0 if side == "right" else 1)[0]


def test_path_passes_through_the_papers_configurations(ref, q_end, dq_end, q_mid):
    q1, dq1, _ = ref.point(1.0)
    np.testing.assert_allclose(q1, q_end, atol=1e-13)
    np.testing.assert_allclose(dq1, dq_end, atol=1e-12)
    np.testing.assert_allclose(ref.point(0.5)[0], q_mid, atol=1e-13)
    np.testing.assert_allclose(ref.point(0.0)[0], relabel(q_end), atol=1e-13)


def test_perfectly_tracked_impact_lands_on_the_path_with_sdot_over_alpha(ref, robot, q_end):
    """Eq. (15): E Delta(q^d(1)) dq^d(1)/ds sdot = dq^d(0)/ds sdot / alpha, for any sdot."""
    for sdot in (1.0, 3.7):
        dq_minus = ref.point(1.0)[1] * sdot
        after = robot.impact(q_end, dq_minus)
        np.testing.assert_allclose(after.q_plus, ref.point(0.0)[0], atol=1e-13)
        np.testing.assert_allclose(after.dq_plus, ref.point(0.0)[1] * sdot / ref.alpha, rtol=1e-12, atol=1e-12)


def test_swing_foot_clears_the_ground_inside_the_step(ref, robot):
    assert ref.min_clearance > 0.01  # the swing sole is more than 1 cm up on [0.1, 0.9]
    assert ref.liftoff_s < 0.05
    heights = [robot.swing_foot_height(q) for q in ref.q(np.linspace(0.02, 0.98, 200))]
    assert min(heights) > ref.impact_height
    assert ref.step_length == pytest.approx(0.46, abs=0.005)


def test_impact_of_the_path_is_admissible(ref):
    assert ref.impulse_direction[1] > 0.0  # vertical impulse upward


def test_a_path_that_hits_the_ground_is_a_config_error():
    with pytest.raises(ConfigError, match=r"path: the swing foot touches the ground"):
        _problem({"path.alpha": 142.0})


def test_an_inadmissible_impact_is_refused(ref, robot):
    """Both impact hypotheses of Sect. 3.1 are checked (crafted impulses: a path that violates them
    already fails the clearance check first)."""
    s = np.linspace(0.0, 1.0, 11)
    heights = np.full(11, 1.0)
    heights[-1] = ref.impact_height
    cop = Problem.from_config(load_config()).cop
    with pytest.raises(PathError, match="impulse is not upward"):
        check_reference(ref, robot.params, heights, s, (np.array([1.0, -2.0]), np.array([0.0, 0.1])), cop)
    with pytest.raises(PathError, match="does not take off"):
        check_reference(ref, robot.params, heights, s, (np.array([1.0, 2.0]), np.array([0.0, -0.1])), cop)
    check_reference(ref, robot.params, heights, s, (np.array([1.0, 2.0]), np.array([0.0, 0.1])), cop)


def test_reversed_final_velocity_is_refused():
    with pytest.raises(ConfigError, match=r"path: the swing foot touches the ground"):
        _problem({"path.dq_end": [-3.57, -32.60, 61.60, -0.09, -29.50]})


def test_cop_profiles():
    lin = _profile({})
    assert lin(0.0) == pytest.approx(-0.06) and lin(1.0) == pytest.approx(0.18)
    assert lin(0.5) == pytest.approx(0.06)
    pc = _profile({"cop.profile": "piecewise_constant", "cop.breakpoints": [0.5], "cop.values": [0.0, 0.1]})
    assert pc(0.25) == 0.0 and pc(0.75) == 0.1
    assert pc(0.5, "left") == 0.0 and pc(0.5, "right") == 0.1
    tab = _profile({"cop.profile": "table", "cop.s": [0.0, 0.5, 1.0], "cop.l": [0.0, 0.1, 0.0]})
    assert tab(0.25) == pytest.approx(0.05)


def test_cop_profile_beyond_the_toe_is_a_config_error():
    with pytest.raises(ConfigError, match=r"cop\.end"):
        load_config(overrides={"cop.end": 0.25})


def test_grid_puts_jumps_on_interval_boundaries():
    problem = _problem({"cop.profile": "piecewise_constant", "cop.breakpoints": [0.3337], "cop.values": [0.0, 0.1]})
    zdyn = problem.zero_dynamics(10)
    s, l = zdyn.table[:, zt.C_S], zdyn.table[:, zt.C_LD]  # the grid and l^d at it, as the tables hold them
    s3, l3 = s.reshape(-1, 3), l.reshape(-1, 3)
    assert np.any(np.isclose(s3[:, 2], 0.3337))
    left = np.isclose(s3[:, 2], 0.3337)
    assert np.all(l3[left, 2] == 0.0)  # end of the interval before the jump: left limit
    right = np.isclose(s3[:, 0], 0.3337)
    assert np.all(l3[right, 0] == 0.1)
