"""The optimiser's contracts of issue 24: the "before" gait is the one walked (law 2 saturated), a
candidate with no cycle has finite, smooth values, the full-order check covers friction and a failed
check or no optimum has its own exit status, a speed family writes one config per member, and the
benchmark runs from any folder."""

from __future__ import annotations

import importlib.util
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main
from copwalk.config import load_config
from copwalk.core import zero_dynamics as zd
from copwalk.core.biped import dynamics_terms
from copwalk.core.path import path_point
from copwalk.optimize import gait as og
from copwalk.optimize.design import Design
from copwalk.optimize.report import report, verify
from copwalk.optimize.solve import start_points
from copwalk.problem import Problem

ROOT = Path(__file__).resolve().parents[2]
POINT_FOOT = ROOT / "configs" / "rabbit-point-foot.yaml"
ROBUST = ROOT / "configs" / "optimized" / "paper-robust.yaml"
# one cheap design from the basin optimum: its cycle needs mu = 0.7 exactly, its transient 0.726
CHEAP = ["--set", "optimize.free=[cop.end]", "--set", "optimize.max_iter=1", "--set", "optimize.objective=torque",
         "--set", "optimize.j_max=null"]


def test_law2_before_is_the_saturated_cycle_the_robot_walks():
    """The paper's path under law 2 with sdot_c = 3.5: the free branch's CoP leaves the foot, so the
    start's speed, J and curves are the kernels' saturated cycle's (issue 24: not 1.48365 m/s, J 30922.7)."""
    from copwalk.analysis.poincare import analyse

    cfg = load_config(None, ["control.law=2", "control.target=3.5", "analysis.grid=100", "optimize.grid=100"])
    design = Design(cfg)
    poincare = analyse(cfg)
    assert design.speed == pytest.approx(poincare.mean_speed, rel=1e-12)
    rep = report(cfg, design)
    assert rep.summary["mean_speed"] == pytest.approx(design.speed, rel=1e-12)
    problem = Problem.from_config(cfg)
    zdyn = problem.zero_dynamics(100)
    step = zdyn.step(poincare.fixed_point / zdyn.alpha, record=True)
    curve = np.real(step.curve)
    assert rep.curves["sdot"] == pytest.approx(curve[:, zd.RC_SDOT], rel=1e-12)
    assert rep.curves["rz"] == pytest.approx(curve[:, zd.RC_RZ], rel=1e-9)
    foot = cfg.robot.foot
    assert rep.curves["cop"].min() == pytest.approx(-foot.heel) and rep.curves["cop"].max() == pytest.approx(foot.toe)
    # J of that motion, independently: the inverse dynamics M q'' + h at the interval ends, in time
    ends = np.r_[0, np.arange(2, len(curve), 3)]
    g2 = []
    for r in ends:
        q, d1, d2 = path_point(problem.reference.coeffs, float(curve[r, zd.RC_S]))
        sd, sdd = curve[r, zd.RC_SDOT], curve[r, zd.RC_SDDOT]
        M, h, *_ = dynamics_terms(problem.pc, q, d1 * sd)
        torque = M @ (d1 * sdd + d2 * sd * sd) + h
        assert rep.curves["torque"][r] == pytest.approx(torque, rel=1e-9, abs=1e-9)
        g2.append(np.sum(torque ** 2))
    J = np.trapezoid(g2, curve[ends, zd.RC_TIME]) / problem.reference.step_length
    assert rep.summary["J"] == pytest.approx(J, rel=5e-3)
    assert "cop" in rep.active  # the start is on the heel / the toe: the design's cop group is active


@pytest.fixture(scope="module")
def no_cycle():
    """Start 2 of the issue's run: the point foot, every angle perturbed by up to 5 deg: zeta_c(1) < 0."""
    cfg = load_config(POINT_FOOT, ["optimize.starts=4", "optimize.perturb=5", "optimize.grid=60"])
    design = Design(cfg)
    return design, start_points(design)[2]


def test_a_candidate_with_no_cycle_has_finite_smooth_values(no_cycle):
    design, x = no_cycle
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning
        g = design.gait(x)
        e = design.evaluate(x)
        grad = design.gradient(x)
    assert np.real(g.zeta).min() < 0.0  # no motion: the step falls back
    for v in (g.J, g.speed, g.duration, g.fixed_point, e["f"]):
        assert np.isfinite(v)
    assert np.all(np.isfinite(e["c"])) and np.all(np.isfinite(grad["df"])) and np.all(np.isfinite(grad["dc"]))
    assert g.J > design.start.J and 0 < g.speed < design.start.speed  # worse, not the J = 0 of a broken value
    assert design.violations(x)["zeta"] > 0  # and infeasible
    for j in range(len(x)):  # smooth: the complex-step gradient is the central difference there
        step = np.zeros_like(x)
        step[j] = 1e-6
        fd = (design.evaluate(x + step)["f"] - design.evaluate(x - step)["f"]) / 2e-6
        assert grad["df"][j] == pytest.approx(fd, rel=1e-5)


def test_the_basin_objective_is_finite_and_smooth_where_no_zeta_walks():
    """A trial point of the basin objective whose take-off bound on zeta(0) is negative (start 3 of the
    point-foot run, 1.5 times as far out; tools/pareto_bezier.py's solver meets such points): the width
    is finite with no RuntimeWarning (the root of the bound continued as _sdot is), and smooth there."""
    cfg = load_config(POINT_FOOT, ["optimize.starts=4", "optimize.perturb=5", "optimize.grid=60",
                                   "optimize.objective=basin"])
    design = Design(cfg)
    x = 1.5 * start_points(design)[3]
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        lo, hi = design.gait(x).zeta_bounds
        e = design.evaluate(x)
        grad = design.gradient(x)
        assert np.real(hi) < 0.0 < np.real(lo)  # no zeta(0) walks
        assert np.isfinite(e["f"]) and e["f"] > design.evaluate(start_points(design)[3])["f"]  # worse
        assert np.all(np.isfinite(grad["df"]))
        for j in range(len(x)):  # the complex-step gradient is the central difference there
            step = np.zeros_like(x)
            step[j] = 1e-6
            fd = (design.evaluate(x + step)["f"] - design.evaluate(x - step)["f"]) / 2e-6
            assert grad["df"][j] == pytest.approx(fd, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("fn, z0", [(lambda z: og._inv_sdot(z)[0], og.ZETA_CONTINUE), (og._sdot, og.ZETA_CONTINUE),
                                    (lambda d: og._cycle_denominator(d, 0.025), 0.025)])
def test_continuations_join_with_value_and_slope(fn, z0):
    eps = 1e-7 * z0
    below, at, above = (float(np.real(fn(np.array(z0 + k * eps)))) for k in (-1, 0, 1))
    assert below == pytest.approx(at, rel=1e-5) and above == pytest.approx(at, rel=1e-5)
    assert (at - below) == pytest.approx(above - at, rel=1e-3)  # the same slope on both sides
    far = np.real(fn(np.array([-1e3, -1.0, 0.0])))
    assert np.all(np.isfinite(far)) and np.all(far > 0)


def test_the_full_order_check_covers_friction():
    """configs/optimized/paper-robust.yaml walks its cycle at |R_x/R_z| = 0.7 = mu; its transient
    from 1.1 x the cyclic sdot(0) needs more: the check fails, and passes with mu = 0.8."""
    cfg = load_config(ROBUST)
    v = verify(cfg)
    assert v.outcome == "completed" and v.converged_from is not None and v.max_torque <= 150.0
    assert v.friction_needed > cfg.optimize.mu and not v.passed and "R_x/R_z" in v.message
    assert verify(load_config(ROBUST, ["optimize.mu=0.8"])).passed


def test_a_failed_check_and_no_optimum_have_their_own_exit_status(tmp_path):
    runner = CliRunner()
    res = runner.invoke(main, ["optimize", str(ROBUST), *CHEAP, "--no-save", "--json"])
    assert res.exit_code == 3, res.output
    out = json.loads(res.stdout)
    assert out["outcome"] == "unverified" and not out["verification"]["passed"] and out["after"] is not None
    h5 = tmp_path / "none.h5"
    res = runner.invoke(main, ["optimize", str(ROBUST), *CHEAP, "--set", "optimize.speed=3.0", "-o", str(h5), "--json"])
    assert res.exit_code == 4, res.output
    assert json.loads(res.stdout)["outcome"] == "infeasible" and h5.exists()  # a result: stored


def test_a_speed_family_writes_one_config_per_member(tmp_path):
    """One iteration per member: 1.1 m/s ends unverified (the friction above), 1.105 m/s, warm-started
    from it, without a feasible iterate: one config for the member with an optimum, none for the other,
    and the family's exit status is its worst member's."""
    runner = CliRunner()
    target = tmp_path / "opt.yaml"
    res = runner.invoke(main, ["optimize", str(ROBUST), *CHEAP, "--speeds", "1.1,1.105", "--write-config",
                               str(target), "--no-save", "--json"])
    assert res.exit_code == 4, res.output
    rows = json.loads(res.stdout)["family"]
    assert [r["outcome"] for r in rows] == ["unverified", "infeasible"]
    written = tmp_path / "opt-v1.1.yaml"
    assert rows[0]["config_written"] == str(written) and written.exists() and rows[1]["config_written"] is None
    assert "at 1.1 m/s" in written.read_text().splitlines()[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["opt-v1.1.yaml"]
    p = runner.invoke(main, ["poincare", str(written), "--no-save", "--json"])
    assert p.exit_code == 0 and json.loads(p.stdout)["mean_speed"] == pytest.approx(rows[0]["mean_speed"], rel=1e-12)


def test_the_benchmark_finds_its_configs_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = importlib.util.spec_from_file_location("bench_optimize", ROOT / "benchmarks" / "bench_optimize.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    for path, sets in bench.CASES.values():
        assert load_config(path, sets).source  # found, from a folder without configs/


class _Robot:
    """cfg.robot with joint_limits, for a tree whose config has no robot.joint_limits key yet (the
    optimiser reads it with getattr; the key itself is the config's)."""

    def __init__(self, robot, limits):
        self._robot, self.joint_limits = robot, limits

    def __getattr__(self, name):
        return getattr(self._robot, name)


def _with_limits(cfg, limits):
    import dataclasses

    try:
        return dataclasses.replace(cfg, robot=dataclasses.replace(cfg.robot, joint_limits=limits))
    except TypeError:
        return dataclasses.replace(cfg, robot=_Robot(cfg.robot, limits))


SWING_KNEE_48 = (None, None, (0.0, 48.0), None, None)  # the paper path's swing knee reaches 50.31 deg


def test_joint_limits_bound_the_path_and_the_active_one_is_named():
    from copwalk.optimize.design import JOINT_SCALE
    from copwalk.optimize.report import active_joint_limits
    from copwalk.optimize.solve import run_start

    base = load_config(POINT_FOOT, ["optimize.grid=40", "optimize.max_iter=40", "optimize.free=[path.q_mid, path.alpha]"])
    plain = Design(base)
    assert "joint_limits" not in plain.evaluate(np.zeros(len(plain.vars)))["groups"]  # none by default
    design = Design(_with_limits(base, SWING_KNEE_48))
    x0 = np.zeros(len(design.vars))
    # the group is 48 deg - q3^d(s), independently from the path polynomial, at s = 0, 199 points, 1
    coeffs = Problem.from_config(base).reference.coeffs
    q3 = np.array([path_point(coeffs, float(s))[0][2] for s in design.start.joint_s])
    group = design.evaluate(x0)["groups"]["joint_limits"]
    expected = np.concatenate([q3 - 0.0, np.radians(48.0) - q3]) / JOINT_SCALE  # q3 >= 0, q3 <= 48 deg
    assert group == pytest.approx(expected, rel=1e-10, abs=1e-12)
    assert np.degrees(q3.max()) > 48.0  # the start violates the upper one
    grad = design.gradient(x0)["dc"]
    out = run_start(design, x0)
    x = (out.values - design.x0_values) / design.scales
    assert out.feasible and np.degrees(design.gait(x).joints[:, 2].max()) <= 48.0 + 1e-6
    assert active_joint_limits(design, design.evaluate(x)["groups"]) == ("joint limit q3 (swing knee) <= 48 deg",)
    assert np.all(np.isfinite(grad))


@pytest.fixture(scope="module")
def law2_file(tmp_path_factory):
    """A stored design whose start is law 2 saturated (the paper's path, sdot_c = 3.5)."""
    h5 = tmp_path_factory.mktemp("law2") / "law2.h5"
    res = CliRunner().invoke(main, ["optimize", "--set", "control.law=2", "--set", "control.target=3.5",
                                    "--set", "optimize.free=[path.q_mid, path.alpha]", "--set", "optimize.max_iter=2",
                                    "--set", "optimize.grid=100", "--set", "analysis.grid=100", "-o", str(h5), "--json"])
    assert res.exit_code in (0, 3, 4), res.output
    from copwalk.storage import read_result

    return read_result(h5), json.loads(res.stdout)


def test_the_stored_before_is_the_walked_cycle(law2_file):
    stored, out = law2_file
    before = stored.gaits["before"]
    assert before["summary"]["mean_speed"] == pytest.approx(stored.speed, rel=1e-12)  # the default target
    assert before["cop"].min() == pytest.approx(-0.06) and before["cop"].max() == pytest.approx(0.2)  # saturated
    assert before["summary"]["J"] == pytest.approx(out["before"]["J"])


def test_the_design_figures_say_what_they_show(law2_file):
    import matplotlib.pyplot as plt

    from copwalk.optimize.design import JOINT_NAMES
    from copwalk.plots.optimize import plot_convergence, plot_stick_compare, plot_torque_compare

    stored, _ = law2_file
    left = plot_torque_compare(stored)
    right = [a for a in left.figure.axes if a is not left][0]
    flat = sorted(float(l.get_ydata()[0]) for l in right.get_lines() if len(set(l.get_ydata())) == 1)
    assert flat == pytest.approx([-0.06, 0.2])  # heel and toe
    assert "CoP reached" in right.get_ylabel() and "l^d" in right.get_ylabel()
    assert [t.get_text() for t in left.get_legend().get_texts()] == [f"$\\Gamma_{i + 1}$ {n}" for i, n in
                                                                    enumerate(JOINT_NAMES)]
    plt.close(left.figure)
    import dataclasses

    before = stored.gaits["before"]  # both panels (this start has no optimum: before twice)
    ax = plot_stick_compare(dataclasses.replace(stored, gaits={"before": before, "after": before}))
    axes = ax.figure.axes
    assert f"{before['summary']['mean_speed']:.4f} m/s" in axes[0].get_title()
    assert len(axes) == 2 and axes[0].get_shared_x_axes().joined(axes[0], axes[1])
    assert axes[0].get_shared_y_axes().joined(axes[0], axes[1])
    labels = [l.get_label() for l in axes[0].get_lines()]
    assert "swing ankle" in labels and any(l.startswith("clearance 0.05 m") for l in labels)
    plt.close(ax.figure)
    ax = plot_convergence(stored)
    twin = [a for a in ax.figure.axes if a is not ax][0]
    assert any(np.all(np.asarray(l.get_ydata()) == 1e-6) for l in twin.get_lines())  # FEAS_TOL
    assert "J / J at the start" in ax.get_ylabel() and "scaled to 1" not in ax.get_ylabel()
    plt.close(ax.figure)


def test_check_only_reanalyses_a_config_without_optimising(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    res = runner.invoke(main, ["optimize", str(ROBUST), "--check-only", "--json"])
    assert res.exit_code == 3, res.output  # the friction of the transient (above)
    out = json.loads(res.stdout)
    assert not out["verification"]["passed"] and out["verification"]["friction_needed"] > 0.7
    assert "friction" in out["active"] and "bound cop.end" in out["active"]  # the cycle itself needs mu = 0.7
    assert out["summary"]["J"] == pytest.approx(load_config(ROBUST).optimize.j_max, rel=1e-6)  # its J bound, active
    res = runner.invoke(main, ["optimize", str(ROBUST), "--check-only", "--set", "optimize.mu=0.8"])
    assert res.exit_code == 0, res.output
    assert list(tmp_path.iterdir()) == []  # writes nothing
    res = runner.invoke(main, ["optimize", str(ROBUST), "--check-only", "--write-config", "x.yaml"])
    assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1 and "--write-config" in res.output
