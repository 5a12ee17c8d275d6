"""A run that fails at the instant it saturates says so, instead of "0 s in all" (issue 27)."""

from __future__ import annotations

from copwalk import load_config
from copwalk.analysis.simulate import simulate


def test_a_failure_at_the_instant_of_saturation_is_named():
    sim = simulate(load_config(None, ["actuators.torque_limit=55"]), steps=3, record=False)
    (line,) = sim.torque_warnings()
    assert "0 s in all" not in line
    assert f"only at an instant ({sim.outcome.label} at t = {sim.outcome_time:.4g} s)" in line
