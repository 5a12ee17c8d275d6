"""Gait design under law 2 and with the gait sensitivity norm (issue 11): law 2's closed-form cycle
against the kernel's RK4, the reduced GSN's pieces against the kernel's exact sensitivities and
against its own series definition, a short law-2 design through the command (their gradients:
test_optimize.py::test_gradients_are_central_differences)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.analysis.sensitivity import sensitivities
from copwalk.cli import main
from copwalk.config import load_config
from copwalk.core import zero_dynamics as zd
from copwalk.optimize.design import Design
from copwalk.optimize.gait import Evaluator, gait_sensitivity, law2_cycle_start
from copwalk.optimize.solve import run_start
from copwalk.problem import Problem
from copwalk.problem.reduced import search_cycle

GRID = 200
# a foot long enough that law 2's CoP never reaches its ends: the kernel then runs the free branch only
BIG_FOOT = ["robot.foot.heel=0.6", "robot.foot.toe=0.8"]


@pytest.fixture(scope="module", params=[(2.0, 2.3), (5.0, 2.0)], ids=["kvs2", "kvs5"])
def law2(request):
    kvs, target = request.param
    cfg = load_config(None, ["control.law=2", f"control.kvs={kvs}", f"control.target={target}",
                             f"analysis.grid={GRID}"] + BIG_FOOT)
    zdyn = Problem.from_config(cfg).zero_dynamics()
    cycle = search_cycle(zdyn)
    step = zdyn.step(cycle.fixed_point / cfg.path.alpha, record=True)
    return cfg, cycle, step, Evaluator(cfg, GRID).gait(cfg)


def test_law2_closed_form_is_the_kernels_cycle(law2):
    """The closed form is exact; the kernel's RK4 and Simpson rule are O(h^4): each difference must be
    small and fall by at least 8x when the kernel's grid is halved (or sit at rounding)."""
    cfg, cycle, step, g = law2
    assert g.law == 2
    fine = dataclasses.replace(cfg, analysis=dataclasses.replace(cfg.analysis, grid=2 * GRID))
    zf = Problem.from_config(fine).zero_dynamics()
    cf = search_cycle(zf)
    for exact, coarse, finer in ((g.fixed_point, cycle.fixed_point, cf.fixed_point), (g.slope, cycle.slope, cf.slope),
                                 (g.duration, step.duration, zf.step(cf.fixed_point / cfg.path.alpha).duration)):
        err, err_fine = abs(coarse - exact), abs(finer - exact)
        assert err < 1e-8 * abs(exact)
        assert err_fine < err / 8 or err_fine < 1e-13 * abs(exact), (exact, err, err_fine)
    curve = np.real(step.curve)
    assert curve.shape[0] == len(g.s)  # no switch of branch: the kernel's points are the table's
    ends = np.sort(np.r_[0:len(g.s):3, 2:len(g.s):3])  # RK4's points (the kernel's middles: its Hermite cubic)
    for exact, kernel, rel in ((np.sqrt(2 * g.zeta), curve[:, zd.RC_SDOT], 1e-8), (g.cop, curve[:, zd.RC_COP], 1e-7),
                               (g.rz, curve[:, zd.RC_RZ], 1e-8)):
        assert exact[ends] == pytest.approx(kernel[ends], rel=rel)
        assert exact == pytest.approx(kernel, rel=100 * rel)
    assert np.max(np.abs(g.torque)) == pytest.approx(step.max_torque, rel=1e-8)


def test_law2_cycle_start_solves_the_cycle_condition():
    kvs, c, alpha = 3.0, 2.2, 1.9
    x0 = law2_cycle_start(kvs, c, alpha)
    # s(sdot) of the free branch, reached at sdot(1) = alpha x0, must be 1
    s1 = ((x0 - alpha * x0) + c * np.log((c - x0) / (c - alpha * x0))) / kvs
    assert s1 == pytest.approx(1.0, rel=1e-13)
    assert np.isnan(law2_cycle_start(kvs, c, 0.9))  # sdot cannot rise towards c: no cycle on this branch


def test_law2_design_keeps_its_cop_inside_the_foot():
    """On the paper's foot, the paper path's law-2 free branch asks for a CoP far outside it: the
    design's cop group says so (and so that start is infeasible, not silently wrong)."""
    cfg = load_config(None, ["control.law=2", "control.kvs=2", "control.target=2.3", "optimize.grid=40",
                             "optimize.free=[path.alpha, control.target]"])
    groups = Design(cfg).evaluate(np.zeros(2))["groups"]
    assert np.min(groups["cop"]) < -5.0  # more than 5 cm outside


@pytest.fixture(scope="module")
def law1():
    cfg = load_config(None, [f"analysis.grid={GRID}"])
    return cfg, Evaluator(cfg, GRID).gait(cfg)


def test_gsn_state_response_is_the_cycles_slope(law1, law2):
    for g in (law1[1], law2[3]):
        r = gait_sensitivity(g)
        assert r["A"] == pytest.approx(g.slope, rel=1e-8)  # law 1: the same affine map; law 2: y(1)/alpha^2


def test_gsn_disturbance_columns_are_the_kernels_cop_sensitivities(law1):
    """A CoP offset d over the step is, for law 1, the shift of l^d's two ends: the kernel's exact
    derivatives of the fixed point and of the step time at the cycle (copwalk.analysis.sensitivity,
    complex step and the implicit function theorem) must follow from the GSN's (A, B, C, D)."""
    cfg, g = law1
    r = gait_sensitivity(g)
    sens = sensitivities(cfg, ["cop.start", "cop.end"])
    d = {q: sens.derivatives["cop.start"][q] + sens.derivatives["cop.end"][q] for q in ("fixed_point", "step_duration")}
    dz0 = r["B"] / (1.0 - r["A"])  # d zeta*(0) / d offset
    sdot0 = g.fixed_point / g.alpha
    assert g.alpha * dz0 / sdot0 == pytest.approx(d["fixed_point"], rel=1e-6)
    assert r["C"][1] * dz0 + r["D"][1] == pytest.approx(d["step_duration"], rel=1e-6)
    # and the first indicator is sdot_k(1) itself: C, D of its row are alpha^2 / sdot(1) times A, B
    assert r["C"][0] == pytest.approx(g.alpha ** 2 * r["A"] / g.fixed_point, rel=1e-12)


def test_gsn_is_the_sum_of_squared_indicators_after_one_disturbance(law1):
    """H&W's definition: after a unit disturbance in step 0, sum over k of |y_k|^2 (the Lyapunov
    solution is its closed form)."""
    r = gait_sensitivity(law1[1])
    z, total = 0.0, 0.0
    for k in range(400):
        dk = 1.0 if k == 0 else 0.0
        y = r["C"] * z + r["D"] * dk
        total += float(np.sum(y * y))
        z = r["A"] * z + r["B"] * dk
    assert np.sqrt(total) == pytest.approx(r["gsn"], rel=1e-12)


def test_gsn_objective_lowers_the_gsn():
    cfg = load_config(None, ["optimize.grid=30", "optimize.objective=gsn", "optimize.max_iter=20"])
    design = Design(cfg)
    out = run_start(design, np.zeros(len(design.vars)))
    g0, g1 = design.gait(np.zeros(len(design.vars))), design.gait((out.values - design.x0_values) / design.scales)
    assert out.max_violation < 1e-6
    assert gait_sensitivity(g1)["gsn"] < 0.7 * gait_sensitivity(g0)["gsn"]


def test_a_law2_design_runs_through_the_command_and_poincare_reproduces_it(tmp_path):
    runner = CliRunner()
    written = tmp_path / "law2.yaml"
    args = ["optimize", "--set", "control.law=2", "--set", "control.kvs=5", "--set", "control.target=2.0",
            "--set", "optimize.free=[path.q_end, path.dq_end, path.q_mid, path.alpha, control.target]",
            "--set", "optimize.grid=60", "--set", "analysis.grid=200", "--speed", "1.0",
            "--write-config", str(written), "--no-save", "--json"]
    res = runner.invoke(main, args)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["verification"]["passed"] and out["after"]["J"] < out["before"]["J"]
    assert abs(out["after"]["mean_speed"] - 1.0) <= 0.005 + 1e-3  # the optimiser's grid is coarser than analysis'
    assert max(out["fine_violations"].values()) < 1e-6  # the CoP inside the foot on analysis.grid too
    optimum = load_config(written)
    assert optimum.control.law == 2 and optimum.control.target != 2.0
    g = Evaluator(optimum, 200).gait(optimum)  # closed form of the written gait, on analysis' grid
    p = json.loads(runner.invoke(main, ["poincare", str(written), "--no-save", "--json"]).stdout)
    assert p["fixed_point"] == pytest.approx(out["after"]["fixed_point"], rel=1e-12)
    assert p["fixed_point"] == pytest.approx(g.fixed_point, rel=1e-8)  # the free branch is law 2's motion
    assert p["slope"] == pytest.approx(g.slope, rel=1e-6)


@pytest.mark.parametrize("settings, message", [
    (["control.law=2"], "control.target: the optimiser's law 2 needs a constant target"),
    (["control.law=2", "control.target=2", "optimize.objective=basin"], "is law 1's basin; under law 2"),
    (["control.law=2", "control.target=2", "optimize.free=[cop.end]"], "has no effect under law 2"),
    (["control.law=2", "control.target=2", "optimize.objective=gsn"], "the reduced GSN is law 1's"),
    (["optimize.gsn_max=-1"], "optimize.gsn_max: -1.0: a bound must be > 0"),
])
def test_bad_law2_and_bound_settings_are_one_line(settings, message):
    args = ["optimize", "--no-save"] + [a for s in settings for a in ("--set", s)]
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 2 and message in res.output and len(res.output.strip().splitlines()) == 1, res.output
