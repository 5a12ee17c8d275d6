"""The full-order plant with toe roll (copwalk.analysis.toe_contact) against the reduced model of the
toe-rotation sub-phase (copwalk.core.toe, zd_table): the nominal gait pivots at s_r, lands on the
reduced cycle with the foot at q_f^d(1) and the old toe lifting; the return map's slope by central
differences of the full-order plant is the reduced slope."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.analysis.toe_contact import simulate_toe
from copwalk.config import load_config, with_overrides
from copwalk.core import closed_loop as cl
from copwalk.core.biped import P_TOE_ANGLE, P_TOE_START
from copwalk.problem import Problem


@pytest.fixture(scope="module")
def problem():
    # s_r = 0.7, the start these tests' margins were measured at (docs/toe-contact.md; the config's is now 0.65)
    return Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"),
                                              ["sim.speed_factor=1", "path.toe_roll={start: 0.7, angle: 2.0}"]))


def _on_path(problem, sd0):
    q, d1, _ = problem.reference.point(0.0)
    x = np.zeros(cl.N_X)
    x[:5], x[5:10], x[cl.X_SD] = q, d1 * sd0, sd0
    return x


def test_nominal_gait_pivots_at_s_r_on_the_reduced_cycle(problem):
    fp = problem.cycle.fixed_point
    r = simulate_toe(problem, steps=4, rtol=1e-11, atol=1e-12)
    assert r["outcome"] == "completed"
    assert np.allclose(r["sdot_end"], fp, rtol=1e-9, atol=0)
    assert r["start_mode"] == ["at_s_r"] * 4
    assert np.allclose(r["rotation_s"], problem.pc[P_TOE_START], rtol=0, atol=1e-12)
    assert np.all(np.diff(r["rotation_t"]) > 0.3)  # one rotation per step
    assert np.allclose(r["qf_impact"], problem.pc[P_TOE_ANGLE], rtol=1e-9)  # 2 deg at the landing
    assert all(v[1] > 0.1 for v in r["v_toe"])  # the old toe lifts
    # at the config's tolerances too: the controller's switch at s = s_r, located to round-off, is
    # read on the rotation's side (else the foot would stay flat for an instant, "late" by 1e-12)
    assert simulate_toe(problem, steps=4)["start_mode"] == ["at_s_r"] * 4


def test_central_differences_give_the_reduced_slope(problem):
    """sdot_{k+1}(1) against sdot_k(1) on the path: (sdot(1)(+) - sdot(1)(-)) / (2 h sdot(0)) / alpha,
    h = 1e-4 (truncation ~1e-9), equals the reduced slope to 1e-8 (the toe-rotation sub-phase and
    the flat -> pivot switch inside the full-order step)."""
    fp, alpha, h = problem.cycle.fixed_point, problem.alpha, 1e-4
    sd0 = fp / alpha
    ends = [simulate_toe(problem, steps=1, x0=_on_path(problem, sd0 * (1 + k * h)), rtol=1e-12, atol=1e-12)
            for k in (1, -1)]
    assert all(e["start_mode"] == ["at_s_r"] for e in ends)
    slope = (ends[0]["sdot_end"][0] - ends[1]["sdot_end"][0]) / (2 * h * sd0) / alpha
    assert slope == pytest.approx(problem.cycle.slope, abs=1e-8)


def _biased(problem, bias):
    ctrl = problem.ctrl.copy()
    ctrl[cl.K_ANKLE_BIAS], ctrl[cl.K_NOMINAL] = bias, 0.0
    return simulate_toe(problem, steps=1, ctrl=ctrl)


def test_the_plant_decides_where_the_rotation_starts(problem):
    """A model error moves the start: an ankle-torque offset of -40 N m on the plant (the CoP 11 cm
    forward at R_z = 360 N) brings the CoP to the toe before s_r, the plant pivots early; Sect. 6's
    heavier plant (configs/paper-model-error.yaml) at the config's s_r = 0.65 keeps the foot flat past
    s_r under the pivot law until the CoP reaches the toe, late (s = 0.6530). (A positive offset large
    enough to delay it puts the CoP beyond the heel at s = 0: cop_outside there.)"""
    s_r = problem.pc[P_TOE_START]
    early = _biased(problem, -40.0)
    assert early["start_mode"] == ["early"] and early["rotation_s"][0] < s_r - 0.05
    errors = [f"plant_error.{k}" for k in ("torso.mass=0.5", "torso.inertia=0.3", "thigh.mass=0.1",
                                           "thigh.inertia=0.1", "shank.mass=0.3", "shank.inertia=0.3")]
    heavy = Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"), ["sim.speed_factor=1", *errors]))
    late = simulate_toe(heavy, steps=1)
    assert late["start_mode"] == ["late"] and late["rotation_s"][0] > heavy.pc[P_TOE_START] + 2e-3
    assert _biased(problem, 60.0)["outcome"] == "cop_outside" and _biased(problem, 60.0)["t"] == 0.0


@pytest.mark.slow
def test_floquet_multipliers_by_central_differences(problem):
    """The 11 x 11 monodromy of one full-order step with toe roll (the section s = 0 after the toe
    landing), by central differences (h = 1e-5, rtol 1e-12): its dominant multiplier is the reduced
    slope to 1e-8, every other one is zero to the differences' accuracy (the finite-time controller
    settles the transverse errors within the step)."""
    from copwalk.analysis.toe_contact import return_map_jacobian

    x0 = simulate_toe(problem, steps=1, rtol=1e-12, atol=1e-12)["x_end"]
    ev = np.linalg.eigvals(return_map_jacobian(problem, x0, h=1e-5))
    ev = ev[np.argsort(-np.abs(ev))]
    assert abs(ev[0] - problem.cycle.slope) < 1e-8
    assert np.all(np.abs(ev[1:]) < 1e-6)


def test_law_2_converges_with_toe_roll():
    """Law 2 from 1.6 times the cyclic speed (the paper's Sect. 5 start): the full-order plant with toe
    roll is back on the cycle within two steps, rotating at s_r every step (law 2 holds the CoP on
    the toe edge while saturated there: a flat contact, not a rotation)."""
    pr = Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"),
                                              ["control.law=2", "path.toe_roll={start: 0.7, angle: 2.0}"]))
    r = simulate_toe(pr, steps=3)
    fp = pr.cycle.fixed_point
    assert r["outcome"] == "completed" and r["start_mode"] == ["at_s_r"] * 3
    assert abs(r["sdot_end"][0] / fp - 1) > 1e-2
    assert abs(r["sdot_end"][1] / fp - 1) < 1e-5 and abs(r["sdot_end"][2] / fp - 1) < 1e-6


def test_heel_down_is_a_labelled_failure(problem):
    """Pivoting before s_r, where q_f^d = 0: the pivot law brings the foot back flat, the heel lands
    (q_f crosses 0 from above) and the step ends ``heel_down`` there, with the foot flat."""
    from copwalk.core import toe_loop as tl

    s0, sd0 = 0.4, 2.0
    q, d1, _ = problem.reference.point(s0)
    x = np.zeros(tl.N_XT)
    x[:5], x[5:10], x[cl.X_S], x[cl.X_SD] = q, d1 * sd0, s0, sd0
    x[tl.X_QF] = 0.01
    r = simulate_toe(problem, steps=1, x0=x)
    assert r["outcome"] == "heel_down"
    assert r["start_mode"] == ["given"] and r["rotation_s"][0] == s0
    x_end = r["x_end"]
    assert abs(x_end[tl.X_QF]) < 1e-10 and x_end[tl.X_DQF] < 0.0  # the heel lands, moving down
    assert s0 < x_end[cl.X_S] < problem.pc[P_TOE_START]
