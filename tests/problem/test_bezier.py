"""path.bezier end to end: the paper's path in Bezier form gives the four-point numbers, the completion
and its reported residuals, the one-form-or-the-other rule, overrides of one control point, the HZD
worked example (tools/hzd_example.py) against the closed-form restricted map, and the CLI."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from copwalk import load_config
from copwalk.analysis.poincare import analyse
from copwalk.cli import main
from copwalk.config import ConfigError, PathConfig, config_from_dict
from copwalk.optimize.gait import Evaluator
from copwalk.problem import Problem, ProblemError
from copwalk.problem import paths

ROOT = Path(__file__).resolve().parents[2]
CASES = {
    "paper law 1": (None, []),
    "paper law 2 K_vs 2": (None, ["control.law=2", "control.kvs=2"]),
    "point-foot Rabbit": (ROOT / "configs" / "rabbit-point-foot.yaml", []),
}


def as_bezier_config(cfg, complete=True):
    ctrl = paths.as_bezier(Problem.from_config(cfg).reference.coeffs)
    return dataclasses.replace(cfg, path=PathConfig(bezier=tuple(map(tuple, ctrl)), complete=complete))


def close(a, b, rel=1e-12):
    return abs(a - b) <= rel * max(1.0, abs(a))


@pytest.mark.parametrize("case", list(CASES))
def test_the_paper_path_as_bezier_gives_the_four_point_numbers(case):
    path, sets = CASES[case]
    four = load_config(path, sets)
    bez = as_bezier_config(four)
    a, b = analyse(four), analyse(bez)
    for name in ("fixed_point", "slope", "basin_min", "basin_max", "mean_speed"):
        assert close(getattr(a, name), getattr(b, name)), (name, getattr(a, name), getattr(b, name))
    assert Problem.from_config(bez).reference.kind == "bezier"
    if four.control.law == 1:  # J, the optimiser's closed form (law 1's cyclic step)
        ja = Evaluator(four, four.analysis.grid).gait(four).J
        jb = Evaluator(bez, bez.analysis.grid).gait(bez).J
        assert close(float(ja), float(jb)), (ja, jb)


def test_complete_false_on_an_invariant_path_changes_nothing():
    four = load_config()
    done, given = analyse(as_bezier_config(four)), analyse(as_bezier_config(four, complete=False))
    for name in ("fixed_point", "slope", "basin_min", "basin_max"):
        assert close(getattr(done, name), getattr(given, name))
    note = Problem.from_config(as_bezier_config(four, complete=False)).reference.note
    assert "as given" in note and "sim.restart" in note


def _bent(cfg, tolerance):
    """The paper's path at degree 5 with c_0 moved 0.5 deg off E c_M: not impact invariant."""
    ctrl = paths.elevate(paths.monomial_to_bezier(Problem.from_config(cfg).reference.coeffs))
    ctrl[1, 0] += math.radians(0.5)
    rows = tuple(tuple(float(x) for x in row) for row in np.degrees(ctrl))
    return dataclasses.replace(cfg, path=PathConfig(bezier=rows, complete=False, tolerance=tolerance))


def test_a_path_that_is_not_invariant_is_refused_above_the_tolerance():
    with pytest.raises(ProblemError, match=r"path.bezier: not impact invariant: c_0 is 0.5 deg from E c_M"):
        Problem.build(_bent(load_config(), 1e-3))


def test_a_path_that_is_not_invariant_runs_with_its_residuals_and_the_restart_rule():
    problem = Problem.build(_bent(load_config(), 2.0))  # c_0 moved 0.5 deg also turns q'(0) by 1.57 deg
    assert "|c_0 - E c_M| <= 0.5 deg" in problem.reference.note
    completed = Problem.build(dataclasses.replace(problem.config, path=dataclasses.replace(problem.config.path,
                                                                                            complete=True)))
    assert "c_0 moved by up to 0.5 deg" in completed.reference.note
    assert problem.restart == 0.0  # the default sim.restart: the projection of dq+ on q'(0)
    paper_rule = dataclasses.replace(problem.config, sim=dataclasses.replace(problem.config.sim, restart="paper"))
    assert Problem.build(paper_rule).restart == pytest.approx(problem.alpha)


def test_both_forms_in_one_config_are_one_error(tmp_path):
    f = tmp_path / "both.yaml"
    f.write_text(yaml.safe_dump({"path": {"bezier": [[0.0] * 5] * 5, "alpha": 2.0}}))
    with pytest.raises(ConfigError, match="give either the four-point keys .* or bezier, not both"):
        load_config(f)


def test_a_bezier_config_replaces_the_four_point_defaults_and_back():
    four = load_config()
    bez = as_bezier_config(four)
    cfg = config_from_dict({"path": {"bezier": [list(r) for r in bez.path.bezier]}})
    assert cfg.path.kind == "bezier" and cfg.path.q_end is None and cfg.path.alpha is None
    back = config_from_dict({"path": {k: getattr(four.path, k) for k in ("q_end", "dq_end", "q_mid", "alpha")}},
                            under=cfg)
    assert back.path == four.path


def test_bad_bezier_sections_name_their_key():
    with pytest.raises(ConfigError, match=r"path.bezier: expected 5 rows"):
        config_from_dict({"path": {"bezier": [[0.0] * 5] * 4}})
    with pytest.raises(ConfigError, match=r"path.bezier\[0\]: a Bezier path needs degree M >= 3"):
        config_from_dict({"path": {"bezier": [[0.0] * 3] * 5}})
    with pytest.raises(ConfigError, match=r"path.bezier\[2\]: 4 control points where row 0 has 5"):
        config_from_dict({"path": {"bezier": [[0.0] * 5, [0.0] * 5, [0.0] * 4, [0.0] * 5, [0.0] * 5]}})
    with pytest.raises(ConfigError, match=r"path.complete: applies to a path.bezier only"):
        load_config(None, ["path.complete=false"])


def test_one_control_point_can_be_overridden(tmp_path):
    f = tmp_path / "bez.yaml"
    bez = as_bezier_config(load_config())
    f.write_text(yaml.safe_dump({"path": {"bezier": [list(r) for r in bez.path.bezier]}}))
    cfg = load_config(f, ["path.bezier[3][2]=141.5"])
    assert cfg.path.bezier[3][2] == 141.5 and cfg.path.bezier[3][1] == bez.path.bezier[3][1]
    with pytest.raises(ConfigError, match=r"path.bezier\[3\]\[9\]: index out of range"):
        load_config(f, ["path.bezier[3][9]=1"])


# ---- the HZD worked example ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def hzd():
    spec = importlib.util.spec_from_file_location("hzd_example", ROOT / "tools" / "hzd_example.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_hzd_example_closed_form_slope_equals_copwalks(hzd):
    out = hzd.check(load_config(ROOT / "configs" / "hzd-example.yaml"))
    assert 0.1 < out["closed_slope"] < 0.95
    assert abs(out["slope"] - out["closed_slope"]) < 1e-8  # measured 3.2e-12
    assert abs(out["fixed_point"] - out["closed_fixed_point"]) < 1e-8 * out["fixed_point"]


def test_hzd_example_shipped_config_is_what_the_tool_writes(hzd):
    shipped = load_config(ROOT / "configs" / "hzd-example.yaml")
    assert shipped.path == hzd.example_config().path


def test_hzd_example_phase_is_linear_along_copwalks_path(hzd):
    """The HZD form's defining property: theta = c q_t is affine in s along the converted path (so the
    book's impact rule, not copwalk's least-squares completion, chose c_1)."""
    tool = hzd.tool_gait()
    cfg = hzd.example_config()
    given = Problem.build(dataclasses.replace(cfg, path=dataclasses.replace(cfg.path, complete=False,
                                                                            tolerance=1e-10)))
    assert "as given" in given.reference.note  # the book's impact rule made it invariant: nothing to complete
    problem = Problem.from_config(cfg)
    for s in np.linspace(0.0, 1.0, 9):
        q_t = np.linalg.solve(hzd.T, problem.reference.q(s)[0] - hzd.T0)
        assert hzd.C @ q_t == pytest.approx(tool.theta_plus + s * (tool.theta_minus - tool.theta_plus), abs=1e-12)


# ---- the commands ----------------------------------------------------------------------------------
def test_config_bezier_prints_a_config_that_reproduces_the_paper(tmp_path):
    runner = CliRunner()
    res = runner.invoke(main, ["config", "--bezier"])
    assert res.exit_code == 0, res.output
    f = tmp_path / "bez.yaml"
    f.write_text(res.output)
    cfg = load_config(f)
    assert cfg.path.kind == "bezier" and len(cfg.path.bezier[0]) == 5
    res = runner.invoke(main, ["poincare", str(f), "--no-save", "--json"])
    assert res.exit_code == 0, res.output
    a = json.loads(res.stdout.splitlines()[-1])
    b = analyse(load_config())
    assert close(a["fixed_point"], b.fixed_point) and close(a["slope"], b.slope)
    assert "path.bezier completed" in res.stderr


@pytest.mark.slow
@pytest.mark.parametrize("sets", [[], ["control.law=2", "control.kvs=2"]])
def test_the_full_order_multipliers_agree_within_their_accuracy(sets):
    """The full-order multipliers of the two forms agree to 8e-12 (law 1) and 2.4e-11 (law 2) as
    measured, not 1e-12: the forms differ in the last bits of their coefficients, and the adaptive
    integrator's step sequence turns that into changes of its own error's size (docs/bezier.md). The
    claim tested is the one the numbers support: inside the multipliers' accuracy estimate."""
    from copwalk.analysis.floquet import floquet

    four = load_config(None, sets)
    a, b = floquet(four), floquet(as_bezier_config(four))
    diff = np.abs(np.asarray(a.multipliers)[:2] - np.asarray(b.multipliers)[:2])
    assert np.all(diff <= np.maximum(np.asarray(a.multiplier_error)[:2], 1e-12))
    assert diff.max() < 1e-9


def test_a_sweep_axis_over_one_control_point(tmp_path):
    bez = as_bezier_config(load_config())
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump({"name": "one-point", "analysis": "poincare",
                                    "base": {"path": {"bezier": [list(r) for r in bez.path.bezier]}},
                                    "axes": [{"key": "path.bezier[3][2]", "values": [139.0, 142.0]}]}))
    out = tmp_path / "sweep.h5"
    res = CliRunner().invoke(main, ["sweep", str(spec), "-o", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    from copwalk import open_result

    grid = open_result(out)
    for v in (139.0, 142.0):
        cfg = load_config(None, [f"path.bezier={[list(r) for r in bez.path.bezier]}", f"path.bezier[3][2]={v}"])
        expected = analyse(cfg).fixed_point
        assert float(grid["fixed_point"].sel({"path.bezier[3][2]": v})) == pytest.approx(expected, rel=1e-12)
