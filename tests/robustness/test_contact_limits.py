"""The plant's contact limits (issue 27): the friction cone at the stance foot and at the landing, the
landing impulse's sign, the swing sole against the ground ahead (copwalk.core.footing)."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.analysis.push import _start_state, push_vector, pushed_walk
from copwalk.analysis.simulate import run, simulate
from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core.biped import P_LMAX, P_LMIN
from copwalk.core.events import N_G, guards_at
from copwalk.core.path import path_point
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

STEP_DOWN = ["terrain.distribution=table", "terrain.heights=[-0.006]", "sim.speed_factor=1.0"]
ON_CYCLE = ["sim.speed_factor=1.0"]


def _sim(sets, steps, record=False):
    return simulate(load_config(None, sets), steps=steps, record=record)


def test_no_friction_key_and_a_cone_never_reached_walk_the_same_bit_for_bit():
    free = _sim(STEP_DOWN, 2)
    wide = _sim(STEP_DOWN + ["terrain.friction=100"], 2)
    assert free.outcome == wide.outcome == Outcome.COMPLETED
    assert np.array_equal(free.steps.sdot_end, wide.steps.sdot_end)
    assert np.array_equal(free.steps.t_impact, wide.steps.t_impact)


def test_the_issues_step_down_needs_1_535_and_slips_with_mu_0_7_right_after_the_impact():
    free = _sim(STEP_DOWN, 2)
    assert free.friction_needed == pytest.approx(1.535, abs=5e-4)
    sim = _sim(STEP_DOWN + ["terrain.friction=0.7"], 2, record=True)
    assert sim.outcome == Outcome.SLIPPED
    # the finite-time controller's answer to the off-path post-impact state needs |R_x/R_z| > 0.7 at once
    assert sim.outcome_step == 2 and sim.outcome_s == 0.0
    assert sim.outcome_time == free.steps.t_impact[0]
    rx, rz = sim.reaction[-1]
    assert abs(rx) > 0.7 * rz > 0


def test_the_slip_guard_is_located_where_the_friction_ratio_reaches_mu():
    """On the cycle (flat ground) with mu 0.9 x the largest |R_x/R_z| of the first step: the foot slips
    inside the step, at a state where |R_x|/R_z = mu to the event root's tolerance."""
    free = _sim(ON_CYCLE, 1, record=True)
    mu = 0.9 * free.friction_needed
    sim = _sim(ON_CYCLE + [f"terrain.friction={float(mu)!r}"], 1, record=True)
    assert sim.outcome == Outcome.SLIPPED and sim.outcome_step == 1 and 0.0 < sim.outcome_s < 1.0
    rx, rz = sim.reaction[-1]
    assert abs(rx) / rz == pytest.approx(mu, rel=1e-9)
    # and before it the cone held everywhere the walk went
    before = sim.reaction[:-1]
    assert np.all(np.abs(before[:, 0]) < mu * before[:, 1])


def test_the_landing_impulse_outside_the_cone_is_an_impossible_impact():
    """The cycle's landing impulse |I_x/I_z| is larger than its stance-foot ratio: a mu between the two
    walks the step and fails at the landing."""
    free = _sim(ON_CYCLE, 1)
    ratio = abs(free.steps.impulse_x[0]) / free.steps.impulse_z[0]
    assert ratio > free.friction_needed
    mu = 0.5 * (ratio + free.friction_needed)
    sim = _sim(ON_CYCLE + [f"terrain.friction={float(mu)!r}"], 2)
    assert sim.outcome == Outcome.IMPOSSIBLE_IMPACT and sim.outcome_step == 1
    assert sim.outcome_time == free.steps.t_impact[0] and sim.steps_completed == 0
    assert sim.steps.impulse_x[0] == free.steps.impulse_x[0]  # the row keeps the impulse asked for
    assert _sim(ON_CYCLE + [f"terrain.friction={float(1.01 * ratio)!r}"], 2).outcome == Outcome.COMPLETED


def test_a_step_up_landed_with_a_negative_normal_impulse_is_impossible_without_friction():
    sim = _sim(["terrain.distribution=table", "terrain.heights=[0.045]", "sim.speed_factor=1.0"], 1)
    assert sim.outcome == Outcome.IMPOSSIBLE_IMPACT and sim.steps.impulse_z[0] <= 0.0
    ok = _sim(["terrain.distribution=table", "terrain.heights=[0.04]", "sim.speed_factor=1.0"], 1)
    assert ok.outcome == Outcome.COMPLETED and ok.steps.impulse_z[0] > 0.0


def test_a_step_up_above_the_sole_stubs_the_toe_on_the_edge():
    cfg = load_config(None, ["terrain.distribution=table", "terrain.heights=[0.06]", "sim.speed_factor=1.0"])
    problem = Problem.from_config(cfg)
    sim = simulate(cfg, steps=1, record=True)
    assert sim.outcome == Outcome.STUBBED and sim.outcome_step == 1
    # at the event (the last recorded point) the toe is on the step's face: at the edge, below its top
    x = np.zeros(cl.N_X)
    x[cl.X_Q : cl.X_Q + 5] = sim.q[-1]
    x[cl.X_DQ : cl.X_DQ + 5] = sim.dq[-1]
    x[cl.X_S] = sim.s[-1]
    x[cl.X_SD] = sim.ds[-1]
    _, aux, _ = cl.closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
                               problem.closed_loop_lp, problem.ctrl, 0)
    assert aux[cl.A_SOLE_TOE] == pytest.approx(problem.ctrl[cl.K_EDGE_X], abs=1e-9)
    assert aux[cl.A_SWING] - problem.ctrl[cl.K_IMPACT_H] < 0.06


def test_the_sole_points_and_the_flat_contact_guard():
    """At q^d(1) the swing heel and toe are l_min behind and l_max ahead of the landing ankle; on level
    ground the contact guard is the swing-height guard itself, bit for bit."""
    problem = Problem.from_config(load_config())
    q1, d1, _ = path_point(problem.reference.coeffs, 1.0)
    x = np.zeros(cl.N_X)
    x[cl.X_Q : cl.X_Q + 5] = q1
    x[cl.X_DQ : cl.X_DQ + 5] = 2.0 * d1
    x[cl.X_S] = 1.0
    x[cl.X_SD] = 2.0
    _, aux, _ = cl.closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
                               problem.closed_loop_lp, problem.ctrl, 0)
    length = problem.reference.step_length
    assert aux[cl.A_SOLE_HEEL] == pytest.approx(length - problem.pc[P_LMIN], abs=1e-12)
    assert aux[cl.A_SOLE_TOE] == pytest.approx(length + problem.pc[P_LMAX], abs=1e-12)
    g = np.empty(N_G)
    guards_at(x, aux, problem.ctrl, g, 0.0, 2.0)
    assert g[cl.E_IMPACT] == aux[cl.A_SWING] - problem.ctrl[cl.K_IMPACT_H]
    # the default edge: midway between the stance toe and the nominal landing heel
    edge = problem.ctrl[cl.K_EDGE_X]
    assert edge - problem.pc[P_LMAX] == pytest.approx(length - problem.pc[P_LMIN] - edge, abs=1e-15)


def test_a_push_whose_impulsive_reaction_leaves_the_cone_slips_at_the_push():
    """At s = 0.98 a horizontal hip push's impulsive ground reaction has |I_Rx / I_Rz| = 0.434 whatever
    its size (it is linear in the impulse): with mu = 0.42 (the cycle's landing needs 0.412) a 2 N s
    backward push slips the foot at the push, which the walk without the push and the same push
    without a cone survive."""
    tight = Problem.from_config(load_config(None, ["terrain.friction=0.42"]))
    x0 = _start_state(tight)
    code, _ = pushed_walk(tight, x0, 0.98, 0.0, -1.0)
    assert Outcome(code) == Outcome.COMPLETED
    free = Problem.from_config(load_config())
    code, _ = pushed_walk(free, _start_state(free), 0.98, 2.0, -1.0)
    assert Outcome(code) == Outcome.COMPLETED
    sim = run(tight, 2, record=False, x0=x0, push=push_vector(0.98, -2.0, 0.0, "hip"))
    assert sim.outcome == Outcome.SLIPPED and sim.outcome_step == 1
    assert sim.outcome_s == pytest.approx(0.98, abs=1e-12)
