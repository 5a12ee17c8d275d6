"""robot.joint_limits as every analysis reports it: the path's range (poincare), the recorded range
(simulate), the largest violation named by joint, and nothing extra without limits."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from numpy.polynomial import polynomial as P

from copwalk.analysis.joints import JointReport, path_range, recorded_range
from copwalk.analysis.poincare import analyse
from copwalk.analysis.simulate import simulate
from copwalk.cli import main
from copwalk.config import load_config
from copwalk.config.schema import JOINT_NAMES
from copwalk.problem import Problem

SMALL = {"analysis.grid": 200, "analysis.phase_curves": 3, "analysis.map_samples": 10}
SMALL_SET = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")]
KNEE = [None, None, [0.0, 48.0], None, None]  # q3, the swing knee, reaches 50.3 deg on the paper's path
WIDE = [[-10.0, 80.0], [100.0, 200.0], [-10.0, 80.0], [100.0, 200.0], [-30.0, 60.0]]


def _dense(coeffs, n=1_000_001) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    v = np.degrees(np.stack([P.polyval(s, row) for row in np.real(coeffs)]))
    return np.stack([v.min(axis=1), v.max(axis=1)], axis=1)


def _set(limits) -> list[str]:
    return ["--set", "robot.joint_limits=" + json.dumps(limits)]


@pytest.fixture(scope="module")
def paper_coeffs():
    return Problem.from_config(load_config()).reference.coeffs


def test_path_range_is_exact_against_dense_sampling(paper_coeffs):
    exact = path_range(paper_coeffs)
    dense = _dense(paper_coeffs)
    assert np.max(np.abs(exact - dense)) < 1e-9
    # the paper's path has interior extrema (q3 peaks inside the step): the ends alone are not the range
    ends = np.degrees(np.real(paper_coeffs) @ np.ones(paper_coeffs.shape[1]))
    assert exact[2, 1] > max(np.degrees(np.real(paper_coeffs[2, 0])), ends[2]) + 1.0


def test_path_range_random_polynomials():
    rng = np.random.default_rng(24)
    c = rng.normal(size=(5, 7))
    assert np.max(np.abs(path_range(c) - _dense(c))) < 1e-9


def test_largest_violation_is_named():
    rng = np.array([[0.0, 10.0], [0.0, 10.0], [0.0, 10.0], [0.0, 10.0], [0.0, 10.0]])
    lim = np.tile([-np.inf, np.inf], (5, 1))
    lim[1] = [1.0, 20.0]  # q2 below by 1
    lim[3] = [-5.0, 7.5]  # q4 above by 2.5: the largest
    rep = JointReport(rng, lim)
    assert rep.violation == (3, "upper", 10.0, 7.5)
    assert rep.text() == f"q4 ({JOINT_NAMES[3]}) reaches 10 deg > 7.5 deg"
    lim[1] = [4.0, 20.0]  # now q2 below by 4
    assert JointReport(rng, lim).text() == f"q2 ({JOINT_NAMES[1]}) reaches 0 deg < 4 deg"
    assert JointReport(rng, None).text() is None
    assert JointReport(None, lim).text().startswith("not available")


def test_poincare_names_the_violated_joint(paper_coeffs):
    res = CliRunner().invoke(main, ["poincare", "--no-save", *SMALL_SET, *_set(KNEE)])
    assert res.exit_code == 0, res.output
    top = _dense(paper_coeffs)[2, 1]
    assert top > 48.0
    assert f"  joint limits     q3 (swing knee) reaches {top:.4g} deg > 48 deg" in res.stdout.splitlines()


def test_poincare_json_carries_the_violation(paper_coeffs):
    res = CliRunner().invoke(main, ["poincare", "--no-save", "--json", *SMALL_SET, *_set(KNEE)])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    check = data["joint_limits"]
    assert check["within"] is False and check["joint"] == "q3" and check["side"] == "upper"
    assert check["bound"] == 48.0
    assert check["value"] == pytest.approx(_dense(paper_coeffs)[2, 1], abs=1e-9)
    assert np.allclose(data["joint_range"], _dense(paper_coeffs), atol=1e-9, rtol=0)


def test_poincare_within_and_silent_without_limits():
    runner = CliRunner()
    within = runner.invoke(main, ["poincare", "--no-save", *SMALL_SET, *_set(WIDE)])
    assert within.exit_code == 0, within.output
    assert "  joint limits     within robot.joint_limits" in within.stdout.splitlines()
    plain = runner.invoke(main, ["poincare", "--no-save", "--json", *SMALL_SET])
    data = json.loads(plain.stdout)
    assert data["joint_limits"] is None and len(data["joint_range"]) == 5
    text = runner.invoke(main, ["poincare", "--no-save", *SMALL_SET])
    assert "joint limits" not in text.stdout


def test_poincare_read_back_reports_the_same(tmp_path):
    from copwalk.storage.poincare import read_poincare, write_poincare

    result = analyse(load_config(overrides={**SMALL, "robot.joint_limits": KNEE}))
    path = tmp_path / "p.h5"
    write_poincare(path, result, "x")
    back = read_poincare(path)
    assert back.joints.text() == result.joints.text() and "q3" in result.joints.text()
    assert np.array_equal(back.joints.range, result.joints.range)


@pytest.fixture(scope="module")
def walked():
    cfg = load_config(overrides={"sim.steps": 2, "robot.joint_limits": [None, [140.0, 190.0], None, None, None]})
    return simulate(cfg)


def test_simulate_reports_the_recorded_range(walked):
    q = np.degrees(walked.q)
    assert q.shape[0] > 10
    rep = walked.joints
    assert np.array_equal(rep.range, np.stack([q.min(axis=0), q.max(axis=0)], axis=1))
    low = q[:, 1].min()
    assert low < 140.0  # the stance hip starts near 133 deg
    assert rep.text() == f"q2 (stance hip) reaches {low:.4g} deg < 140 deg"
    data = walked.summary()
    assert data["joint_limits"]["joint"] == "q2" and data["joint_limits"]["within"] is False


def test_simulate_cli_lines():
    runner = CliRunner()
    bad = runner.invoke(main, ["simulate", "--no-save", "--steps", "1", *_set([None, [140, 190], None, None, None])])
    assert bad.exit_code == 0, bad.output
    line = [v for v in bad.stdout.splitlines() if v.startswith("  joint limits")]
    assert len(line) == 1 and "q2 (stance hip) reaches" in line[0] and "< 140 deg" in line[0]
    ok = runner.invoke(main, ["simulate", "--no-save", "--steps", "1", *_set(WIDE)])
    assert "  joint limits     within robot.joint_limits" in ok.stdout.splitlines()
    plain = runner.invoke(main, ["simulate", "--no-save", "--steps", "1"])
    assert "joint limits" not in plain.stdout


def test_simulate_without_series_says_not_available():
    sim = simulate(load_config(overrides={"sim.steps": 1, "robot.joint_limits": KNEE}), record=False)
    assert sim.joints.text().startswith("not available")
    data = sim.summary()
    assert data["joint_range"] is None and data["joint_limits"]["within"] is None


def test_recorded_range_ignores_nan_and_needs_rows():
    q = np.array([[0.0, 1, 2, 3, 4], [np.nan, -1, 5, 3, 4], [0.5, 0, 2, 9, 4]])
    r = recorded_range(q)
    assert np.allclose(r, np.degrees([[0, 0.5], [-1, 1], [2, 5], [3, 9], [4, 4]]))
    assert recorded_range(np.zeros((0, 5))) is None


# ---- the full-order cycle (poincare --full-order) and the sweep cells that simulate ------------------


HIP = [None, [140.0, 190.0], None, None, None]  # q2, the stance hip, starts near 133 deg


def test_poincare_full_order_reports_the_cycles_recorded_range(paper_coeffs):
    """The full-order cycle step's recorded range, beside the path's: with no model error the joints
    track q^d(s), so the two agree to the tracking error, and the violated joint is named in both."""
    res = CliRunner().invoke(main, ["poincare", "--no-save", "--full-order", "--json", *SMALL_SET, *_set(HIP)])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["floquet_converged"]
    full = np.array(data["floquet_joint_range"])
    assert full.shape == (5, 2) and not np.array_equal(full, np.array(data["joint_range"]))  # its own range
    np.testing.assert_allclose(full, _dense(paper_coeffs), atol=0.05)  # deg
    check = data["floquet_joint_limits"]
    assert check["joint"] == "q2" and check["side"] == "lower" and check["within"] is False
    assert check["value"] == pytest.approx(full[1, 0], abs=1e-12) and check["bound"] == 140.0
    text = CliRunner().invoke(main, ["poincare", "--no-save", "--full-order", *SMALL_SET, *_set(HIP)])
    line = [v for v in text.stdout.splitlines() if v.startswith("  full-order joints")]
    assert line == [f"  full-order joints q2 (stance hip) reaches {full[1, 0]:.4g} deg < 140 deg "
                    "(the recorded cycle step)"]


def test_poincare_full_order_without_limits_adds_no_line():
    res = CliRunner().invoke(main, ["poincare", "--no-save", "--full-order", *SMALL_SET])
    assert res.exit_code == 0, res.output
    assert "joint" not in res.stdout


def test_sweep_simulate_cells_store_the_recorded_range(tmp_path):
    from copwalk.sweep import load_spec, run_sweep
    from tests.helpers import write_spec

    path = write_spec(tmp_path, f"""\
analysis: simulate
steps: 1
base: {{robot: {{joint_limits: {json.dumps(HIP)}}}}}
axes:
  - {{key: control.law, values: [1, 2]}}
""")
    result = run_sweep(load_spec(path)).result
    for i, law in enumerate((1, 2)):
        sim = simulate(load_config(overrides={"control.law": law, "sim.steps": 1, "robot.joint_limits": HIP}))
        rng = sim.joints.range
        for j in range(5):
            assert result[f"q{j + 1}_min"][i] == rng[j, 0] and result[f"q{j + 1}_max"][i] == rng[j, 1]
        assert result["joint_excess"][i] == 140.0 - rng[1, 0] > 0.0  # q2 below its lower bound
    plain = write_spec(tmp_path, "analysis: simulate\nsteps: 1\naxes:\n  - {key: sim.speed_factor, values: [1.0]}\n",
                       name="plain.yaml")
    out = run_sweep(load_spec(plain)).result
    assert np.isnan(out["joint_excess"][0]) and np.isfinite(out["q3_max"][0])
