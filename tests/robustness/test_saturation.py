"""Actuator limits in the plant: off by default (bit for bit), never exceeded when set, recorded."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.analysis.simulate import simulate
from copwalk.config import load_config

ERROR = "configs/paper-model-error.yaml"


def test_a_limit_never_reached_changes_nothing_bit_for_bit():
    """With no limit, or a limit above every torque, the run is the same to the last bit."""
    free = simulate(load_config(ERROR), steps=4)
    high = simulate(load_config(ERROR, ["actuators.torque_limit=1000"]), steps=4)
    assert np.array_equal(free.steps.sdot_end, high.steps.sdot_end)
    assert np.array_equal(free.torque, high.torque) and np.array_equal(free.q, high.q)
    assert np.all(high.steps.saturation_time == 0.0)


def test_the_applied_torque_never_exceeds_the_limit_and_saturation_is_timed():
    """Fig. 12's plant demands 259 N m; with the paper's 150 N m the applied torques stay within it, the
    first step saturates for a measured time, the summary warns, and the walk differs."""
    free = simulate(load_config(ERROR), steps=2)
    assert free.max_torque > 250 and any("exceeds the paper's 150 N m" in w for w in free.torque_warnings())
    sat = simulate(load_config(ERROR, ["actuators.torque_limit=paper"]), steps=2)
    assert np.max(np.abs(sat.torque)) <= 150.0
    assert sat.steps.saturation_time[0] > 0.01
    assert any("saturated at the 150 N m limit" in w for w in sat.torque_warnings())
    assert sat.summary()["warnings"] and sat.summary()["torque_limit"] == 150.0
    assert abs(sat.steps.sdot_end[0] - free.steps.sdot_end[0]) > 1e-3
    # the time at saturation is the time the recorded torques sit on the limit (to the recording's points)
    step1 = (sat.step == 1) & (sat.t < sat.steps.t_impact[0])
    t, on = sat.t[step1], np.any(np.abs(sat.torque[step1]) >= 150.0 - 1e-9, axis=1)
    measured = float(np.sum(np.diff(t) * 0.5 * (on[1:].astype(float) + on[:-1])))
    assert sat.steps.saturation_time[0] == pytest.approx(measured, rel=1e-9)
