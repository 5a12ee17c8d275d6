"""Gait design (copwalk.optimize, docs/optimize.md): the closed-form cycle against the kernels, the
exact gradients against central differences, a short optimisation, the point foot, the command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main
from copwalk.config import load_config
from copwalk.core.biped import dynamics_terms
from copwalk.core.path import path_point
from copwalk.core import zero_dynamics as zd
from copwalk.optimize.design import Design
from copwalk.optimize.gait import Evaluator
from copwalk.optimize.solve import run_start
from copwalk.problem import Problem
from copwalk.problem.reduced import search_cycle

ROOT = Path(__file__).resolve().parents[2]
POINT_FOOT = ROOT / "configs" / "rabbit-point-foot.yaml"
GRID = 60


@pytest.fixture(scope="module", params=["paper", "point_foot"])
def case(request):
    cfg = load_config(None if request.param == "paper" else POINT_FOOT, [f"analysis.grid={GRID}"])
    problem = Problem.from_config(cfg)
    zdyn = problem.zero_dynamics()
    cycle = search_cycle(zdyn)
    step = zdyn.step(cycle.fixed_point / problem.alpha, record=True)
    return cfg, problem, cycle, step, Evaluator(cfg, GRID).gait(cfg)


def test_closed_form_cycle_is_the_kernels_cycle(case):
    cfg, problem, cycle, step, g = case
    assert g.fixed_point == pytest.approx(cycle.fixed_point, rel=1e-12)
    assert g.slope == pytest.approx(cycle.slope, rel=1e-10)
    assert g.duration == pytest.approx(step.duration, rel=1e-12)
    assert np.max(np.abs(g.torque)) == pytest.approx(step.max_torque, rel=1e-10)
    assert np.min(g.rz) == pytest.approx(step.min_rz, rel=1e-6)  # the kernel refines R_z's minimum between points
    assert np.sqrt(2 * g.zeta) == pytest.approx(np.real(step.curve[:, zd.RC_SDOT]), rel=1e-10)
    lo, hi = g.basin  # on the points; the analysis refines the binding s continuously
    assert lo == pytest.approx(cycle.basin_min, rel=1e-4) and hi == pytest.approx(cycle.basin_max, rel=1e-4)


def test_torques_are_the_inverse_dynamics_and_J_the_integral(case):
    cfg, problem, cycle, step, g = case
    coeffs = problem.reference.coeffs
    for r in (0, 40, 91, len(g.s) - 1):
        q, d1, d2 = path_point(coeffs, float(g.s[r]))
        sd = np.sqrt(2 * g.zeta[r])
        M, h, *_ = dynamics_terms(problem.pc, q, d1 * sd)
        assert g.torque[r] == pytest.approx(M @ (d1 * g.sddot[r] + d2 * sd * sd) + h, rel=1e-9, abs=1e-9)
    t = np.real(step.curve[:, zd.RC_TIME])
    ends = np.r_[0, np.arange(2, len(t), 3)]  # interval ends (the middles' times are a plotting estimate)
    integral = np.trapezoid(np.sum(g.torque[ends] ** 2, axis=1), t[ends])
    assert g.J == pytest.approx(integral / problem.reference.step_length, rel=2e-3)


def test_point_foot_tracks_the_ankle():
    cfg = load_config(POINT_FOOT)
    foot = cfg.robot.foot
    assert (foot.height, foot.heel, foot.toe) == (0.0, 0.0, 0.0)
    g = Evaluator(cfg, GRID).gait(cfg)
    assert np.all(g.cop == 0.0)
    # the ankle torque is -l R_z + h_p R_x = 0: the point foot is unactuated
    assert np.max(np.abs(g.torque[:, 4])) < 1e-9 * np.max(np.abs(g.torque))


@pytest.fixture(scope="module")
def design():
    cfg = load_config(None, ["optimize.grid=30", "optimize.free=[path.q_mid, path.alpha, 'path.dq_end[1]', cop.end]",
                             "optimize.max_iter=30"])
    return Design(cfg)


GRADIENT_CASES = {
    "law1-torque": ["optimize.free=[path.q_mid, path.alpha, 'path.dq_end[1]', cop.end]"],
    # law 2 on a foot its CoP never leaves (the free branch everywhere), its target free
    "law2-torque": ["control.law=2", "control.kvs=5", "control.target=2.0", "robot.foot.heel=0.6", "robot.foot.toe=0.8",
                    "optimize.free=[path.q_mid, path.alpha, control.target]"],
    "law1-gsn": ["optimize.objective=gsn", "optimize.free=[path.q_mid, path.alpha, cop.end]"],
    "law1-bounds": ["optimize.gsn_max=20", "optimize.basin_width_min=4", "optimize.free=[path.q_mid, path.alpha]"],
}


@pytest.mark.parametrize("case", list(GRADIENT_CASES))
def test_gradients_are_central_differences(case):
    design = Design(load_config(None, ["optimize.grid=30"] + GRADIENT_CASES[case]))
    x = np.linspace(-0.3, 0.2, len(design.vars))
    grad = design.gradient(x)
    c0 = design.evaluate(x)["c"]
    if case == "law1-bounds":
        assert {"gsn_max", "basin_width"} <= set(design.evaluate(x)["groups"])
    for j in range(len(x)):
        e = np.zeros_like(x)
        e[j] = 1e-5
        fp, fm = design.evaluate(x + e), design.evaluate(x - e)
        assert grad["df"][j] == pytest.approx((fp["f"] - fm["f"]) / 2e-5, rel=1e-6, abs=1e-9)
        fd = (fp["c"] - fm["c"]) / 2e-5
        assert np.allclose(grad["dc"][:, j], fd, rtol=1e-5, atol=1e-7 * max(1.0, np.abs(c0).max()))


def test_a_short_optimisation_lowers_J_and_stays_feasible(design):
    out = run_start(design, np.zeros(len(design.vars)))
    h = out.history
    assert h.objective[0] == 1.0 and out.objective < 0.97
    assert out.max_violation < 1e-6 and all(v[0] == 0.0 for v in h.violations.values())
    assert h.parameters.shape == (len(h.objective), len(design.vars))


def test_optimize_writes_a_config_that_poincare_reproduces(tmp_path):
    runner = CliRunner()
    written, h5 = tmp_path / "opt.yaml", tmp_path / "opt.h5"
    args = ["optimize", str(POINT_FOOT), "--set", "optimize.grid=40", "--set", "optimize.max_iter=6",
            "--set", "optimize.free=[path.q_mid, path.alpha]", "--set", "analysis.grid=100",
            "--write-config", str(written), "-o", str(h5), "--json"]
    res = runner.invoke(main, args)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["verification"]["passed"] and out["after"]["J"] < out["before"]["J"]
    assert max(out["fine_violations"].values()) < 1e-6  # every constraint again on analysis.grid
    p = runner.invoke(main, ["poincare", str(written), "--no-save", "--json"])
    assert p.exit_code == 0, p.output
    pj = json.loads(p.stdout)
    for key in ("fixed_point", "slope", "mean_speed", "max_torque", "basin_min", "basin_max"):
        assert pj[key] == pytest.approx(out["after"][key], rel=1e-12), key
    assert abs(pj["mean_speed"] - out["speed"]) <= 0.005 + 1e-6  # the speed constraint, on analysis.grid
    from copwalk.storage import read_result

    stored = read_result(h5)
    assert stored.gaits["after"]["summary"]["J"] == pytest.approx(out["after"]["J"])
    assert len(stored.histories[0]["objective"]) >= 2
    from copwalk.plots.render import render_files

    figures = render_files([h5], ["convergence", "stick-compare", "torque-compare"], out_dir=tmp_path)
    assert [f.name for f in figures] == ["opt-convergence.png", "opt-stick-compare.png", "opt-torque-compare.png"]


@pytest.mark.parametrize("setting, message", [
    ("optimize.objective=fast", "optimize.objective: unknown objective 'fast'"),
    ("optimize.free=[path.qend]", "did you mean 'path.q_end'?"),
    ("optimize.free=[control.target]", "control.target is free only under law 2"),
    ("optimize.rho_max=1.5", "optimize.rho_max: must be < 1"),
    ("control.law=2", "control.target: the optimiser's law 2 needs a constant target sdot_c (1/s), got 'cyclic'"),
])
def test_bad_settings_are_one_line(setting, message):
    res = CliRunner().invoke(main, ["optimize", "--set", setting, "--no-save"])
    assert res.exit_code == 2 and message in res.output and len(res.output.strip().splitlines()) == 1, res.output


@pytest.mark.slow
def test_point_foot_from_a_perturbed_start_beats_the_paper_path():
    """Issue 11's first acceptance run: every angle of q^d(1), q^d(1/2) 5 deg off, J at the paper
    path's own speed; the optimum meets every constraint and is no worse than the paper path."""
    from copwalk.optimize import design_gait
    from copwalk.optimize.gait import Evaluator

    paper = load_config(POINT_FOOT)
    paper_gait = Evaluator(paper, paper.analysis.grid).gait(paper)
    cfg = load_config(POINT_FOOT, ["path.q_end=[10.73, 190.08, 45.43, 138.33, 30.81]",
                                   "path.q_mid=[24.97, 166.22, 47.51, 159.93, 22.72]"])
    res = design_gait(cfg, speed=float(paper_gait.speed))
    assert res.after is not None and res.verification.passed
    assert res.after.summary["J"] <= paper_gait.J
    assert max(res.after.fine_violations.values()) < 1e-6
    assert abs(res.after.summary["mean_speed"] - paper_gait.speed) <= cfg.optimize.speed_tol + 1e-9


@pytest.mark.parametrize("objective", ["slope", "basin_ratio"])
def test_other_objectives_improve(objective):
    cfg = load_config(None, ["optimize.grid=30", "optimize.free=[path.q_mid, path.alpha]", "optimize.max_iter=15",
                             f"optimize.objective={objective}"])
    design = Design(cfg)
    out = run_start(design, np.zeros(len(design.vars)))
    g0, g1 = design.gait(np.zeros(len(design.vars))), design.gait((out.values - design.x0_values) / design.scales)
    assert out.max_violation < 1e-6
    if objective == "slope":
        assert abs(g1.slope) < abs(g0.slope) - 0.01
    else:
        ratio = lambda g: np.sqrt(g.zeta_bounds[1] / g.zeta_bounds[0])  # noqa: E731 (basin_max / basin_min)
        assert ratio(g1) > ratio(g0) * 1.01
