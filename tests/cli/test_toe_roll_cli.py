"""`copwalk poincare` with path.toe_roll: the summary names the sub-phases, the JSON holds the cycle, the
stored file reads back, and bad toe-roll input is one line with exit 2."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from copwalk.analysis.poincare import analyse
from copwalk.cli import main
from copwalk.config import load_config

SMALL = ["--set", "analysis.grid=200", "--set", "analysis.phase_curves=3", "--set", "analysis.map_samples=10"]


@pytest.fixture
def runner():
    return CliRunner()


@pytest.mark.parametrize("law", [1, 2])
def test_poincare_with_toe_roll(runner, tmp_path, law):
    out = tmp_path / "t.h5"
    res = runner.invoke(main, ["poincare", "configs/toe-roll.yaml", *SMALL, "--set", f"control.law={law}",
                               "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "foot flat, then toe roll from s = 0.65 to 2 deg" in res.stdout
    assert "(stable)" in res.stdout
    res = runner.invoke(main, ["poincare", "configs/toe-roll.yaml", *SMALL, "--set", f"control.law={law}", "--json",
                               "--no-save"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    ref = analyse(load_config("configs/toe-roll.yaml", overrides={"analysis.grid": 200, "analysis.phase_curves": 3,
                                                                  "analysis.map_samples": 10, "control.law": law}))
    assert data["status"] == "cycle" and data["fixed_point"] == pytest.approx(ref.fixed_point, rel=1e-12)
    assert abs(data["slope"]) < 1


@pytest.mark.parametrize("value, message", [
    ("{start: 1.0, angle: 2}", "path.toe_roll.start: 1: s_r must be inside (0, 1)"),
    ("{start: 0.7}", "path.toe_roll.angle: missing key"),
    ("{start: 0.7, angle: 2, shape: x2}", "path.toe_roll.shape: unknown key"),
    ("3", "path.toe_roll: expected null or a mapping"),
    ("{start: 0.7, angle: 60}", "path: the swing foot touches the ground at s = 0.695"),
])
def test_bad_toe_roll_is_one_line_and_exit_2(runner, value, message):
    res = runner.invoke(main, ["poincare", "--no-save", "--set", f"path.toe_roll={value}"])
    assert res.exit_code == 2, res.output
    assert message in res.output
    assert "Traceback" not in res.output


def test_the_numba_loop_still_refuses_a_toe_roll_rather_than_walk_it_flat():
    """push, mfpt and the sweeps route a toe roll to the contact-mode simulator (tests/cli/
    test_toe_commands_cli.py); the numba loop's inputs still refuse it, so no caller walks it flat."""
    from copwalk.problem import Problem, ProblemError

    with pytest.raises(ProblemError, match="path.toe_roll: the full-order plant does not take the toe-rotation"):
        Problem.from_config(load_config("configs/toe-roll.yaml")).closed_loop_lp


def test_optimize_with_toe_roll_refuses_law_2_in_one_line(runner):
    res = runner.invoke(main, ["optimize", "--no-save", "configs/toe-roll.yaml", "--set", "control.law=2",
                               "--set", "control.target=3.0"])
    assert res.exit_code == 2, res.output
    assert "control.law: copwalk optimize takes path.toe_roll under law 1 only" in res.output
    assert "Traceback" not in res.output and sum(line.startswith("Error:") for line in res.output.splitlines()) == 1


@pytest.mark.slow
def test_optimize_with_toe_roll_moves_s_r_and_checks_the_optimum_in_the_full_order(runner):
    import json

    res = runner.invoke(main, ["optimize", "configs/toe-roll.yaml", "--no-save", "--json", "--set", "optimize.grid=40",
                               "--set", "optimize.max_iter=8", "--set",
                               "optimize.free=[path.alpha, path.toe_roll.start, path.toe_roll.angle]"])
    assert res.exit_code in (0, 3), res.output  # 3: a result (the full-order check failed), printed
    out = json.loads(res.stdout)
    assert out["keys"][-2:] == ["path.toe_roll.start", "path.toe_roll.angle"]
    assert out["after"]["J"] < out["before"]["J"]
    assert out["verification"]["outcome"] in ("completed", "took_off", "heel_down", "fell_back", "toe_stays")
    assert "rotation started" in out["verification"]["message"]


def test_sensitivity_passes_through_the_toe_roll(runner):
    """Complex-step derivatives through the rebuilt end pose and the rotation rows, against central
    differences of the reduced analysis."""
    from copwalk.config import with_overrides
    from copwalk.problem import Problem
    from copwalk.problem.reduced import search_cycle

    key = "robot.foot.toe"  # l_max: in the landing's root, the foot vector and the toe rows
    res = runner.invoke(main, ["poincare", "configs/toe-roll.yaml", "--sensitivity", key, "--json", "--no-save"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)["sensitivities"][key]
    base = load_config("configs/toe-roll.yaml")

    def cycle(v):
        return search_cycle(Problem.build(with_overrides(base, [f"{key}={v!r}"])).zero_dynamics())
    h = 1e-6
    hi, lo = cycle(0.2 + h), cycle(0.2 - h)
    assert d["fixed_point"] == pytest.approx((hi.fixed_point - lo.fixed_point) / (2 * h), rel=1e-6)
    assert d["slope"] == pytest.approx((hi.slope - lo.slope) / (2 * h), rel=1e-5)
    assert d["basin_max"] == pytest.approx((hi.basin_max - lo.basin_max) / (2 * h), rel=1e-6)
