"""`copwalk simulate` and `copwalk poincare --full-order` with path.toe_roll run the contact-mode simulator
(copwalk.analysis.toe_contact): where each step's rotation started, in text and JSON, the outcome labels,
the Floquet multipliers of the exact monodromy against the reduced slope."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from copwalk.analysis.toe_contact import simulate_toe
from copwalk.cli import main
from copwalk.config import load_config, with_overrides
from copwalk.problem import Problem

TOE = "configs/toe-roll.yaml"


@pytest.fixture
def runner():
    return CliRunner()


def test_simulate_reports_where_each_rotation_started(runner):
    args = ["simulate", TOE, "--steps", "2", "--no-save", "--set", "sim.speed_factor=1"]
    res = runner.invoke(main, [*args, "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    problem = Problem.from_config(with_overrides(load_config(TOE), ["sim.speed_factor=1"]))
    assert data["outcome"] == "completed" and data["steps_completed"] == 2
    assert data["rotation_start"] == ["at_s_r", "at_s_r"]
    assert data["rotation_s"] == pytest.approx([0.65, 0.65], abs=1e-12)
    assert data["rotation_t"][1] - data["rotation_t"][0] == pytest.approx(0.5078, abs=1e-3)  # one cyclic step apart
    assert data["sdot_end"] == pytest.approx([problem.cycle.fixed_point] * 2, rel=1e-8)
    assert data["qf_impact_deg"] == pytest.approx([2.0, 2.0], rel=1e-8)
    assert all(v > 0.1 for v in data["toe_velocity_z"]) and data["output"] is None
    res = runner.invoke(main, args)
    assert res.exit_code == 0, res.output
    assert "completed: 2 of 2 steps" in res.stdout
    assert res.stdout.count("rotation from s = 0.65 at t = ") == 2 and "(at_s_r)" in res.stdout


def test_simulate_failure_is_the_simulators_label(runner, tmp_path):
    """The config's start (speed_factor 0.9 ... the default) takes off in the first step: the outcome is
    simulate_toe's label, exit 0 (a result, not an error); its file holds the run up to the failure."""
    res = runner.invoke(main, ["simulate", TOE, "--steps", "2", "--json", "--no-save"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    ref = simulate_toe(Problem.from_config(load_config(TOE)), steps=2)
    assert data["outcome"] == ref["outcome"] != "completed"
    assert data["steps_completed"] == len(ref["sdot_end"])
    out = tmp_path / "failed.h5"
    res = runner.invoke(main, ["simulate", TOE, "--steps", "2", "-o", str(out)])
    assert res.exit_code == 0 and f"outcome          {ref['outcome']} in step 1" in res.stdout
    assert f"written          {out}" in res.stdout
    from copwalk.storage import read_result

    back = read_result(out)
    assert back.outcome == ref["outcome"] and back.steps_completed == 0
    assert back.series["t"][-1] == ref["t"] and set(back.series["step"]) == {1}


def test_simulate_refuses_what_the_contact_simulator_does_not_model(runner):
    res = runner.invoke(main, ["simulate", TOE, "--no-save", "--set", "control.correction=bezier"])
    assert res.exit_code == 2 and "control.correction" in res.output and "Traceback" not in res.output


@pytest.mark.slow
@pytest.mark.parametrize("law", [1, 2])
def test_poincare_full_order_with_toe_roll(runner, law):
    """The exact monodromy's dominant multiplier is the reduced slope to 1e-8 (the reduced slope of the
    same grid; measured 2.1e-10 relative at grid 200), the rotation at s_r, no GSN (not built)."""
    res = runner.invoke(main, ["poincare", TOE, "--full-order", "--json", "--no-save", "--set", f"control.law={law}",
                               "--set", "analysis.grid=200"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["floquet_converged"] and data["floquet_outcome"] == "completed"
    assert data["floquet_dominant"] == pytest.approx(data["slope"], abs=1e-8)
    assert data["floquet_rotation_start"] == "at_s_r" and data["floquet_rotation_s"] == pytest.approx(0.65, abs=1e-12)
    assert data["floquet_multiplier_error"][0] < 1e-8
    assert data["gsn_outcome"] == "invalid"
    res = runner.invoke(main, ["poincare", TOE, "--full-order", "--no-save", "--set", f"control.law={law}",
                               "--set", "analysis.grid=200"])
    assert "rotation         the cycle's foot starts turning about its toe at s = 0.65" in res.stdout
