"""copwalk optimize on a gait with a toe-rotation sub-phase (docs/toe-rotation.md, law 1): the
optimiser's closed form on the toe-roll tables against the reduced kernels' step and the 6-DoF
dynamics about the toe (copwalk.core.toe_model), its constraints through the rotation, the gradients
in path.toe_roll.start and .angle against central differences."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.core import zero_dynamics as zd
from copwalk.core.biped import P_HP, P_LMAX, P_TOE_START, dynamics_terms, joint_positions
from copwalk.core.path import path_point
from copwalk.core.toe import foot_angle
from copwalk.core.toe_model import N_Y, TT_H, TT_M, TT_SIZE, Y_DQ, Y_DQF, Y_Q, Y_QF, toe_terms
from copwalk.optimize.design import Design
from copwalk.optimize.gait import Evaluator
from copwalk.problem import Problem, ProblemError
from copwalk.problem.reduced import search_cycle

GRID = 100  # s_r = 0.65 a knot of the uniform grid: the optimiser's and the kernels' tables share their points
TOE = "configs/toe-roll.yaml"


@pytest.fixture(scope="module")
def case():
    cfg = load_config(TOE, [f"analysis.grid={GRID}"])
    problem = Problem.from_config(cfg)
    zdyn = problem.zero_dynamics()
    cycle = search_cycle(zdyn, basin=False)
    step = zdyn.step(cycle.fixed_point / problem.alpha, record=True)
    return cfg, problem, cycle, step, Evaluator(cfg, GRID).gait(cfg)


def _torque_and_moment(problem, s, sd, sdd, end):
    """(Gamma, the unactuated row's residual) from the full dynamics on the path at (s, sdot, sddot):
    flat (5-DoF, every joint actuated) before s_r, the 6-DoF chain about the toe after it (at s_r the
    interval ending there is flat, the one starting there turns: ``end``)."""
    q, d1, d2 = path_point(problem.reference.coeffs, float(s))
    dq, ddq = d1 * sd, d1 * sdd + d2 * sd * sd
    s_r = float(problem.pc[P_TOE_START])
    if s < s_r or (s == s_r and end):
        M, h, *_ = dynamics_terms(problem.pc, q, dq)
        return M @ ddq + h, 0.0
    qf, f1, f2, _ = foot_angle(problem.pc, float(s), 0)
    y = np.zeros(N_Y)
    y[Y_QF], y[Y_DQF] = qf, f1 * sd
    y[Y_Q:Y_Q + 5], y[Y_DQ:Y_DQ + 5] = q, dq
    y[Y_Q + 4] -= qf  # the stance ankle joint's angle: q5 is the shank's absolute one
    y[Y_DQ + 4] -= f1 * sd
    w = np.zeros(TT_SIZE)
    toe_terms(problem.pc, y, 0, w, 0)
    ddQ = np.concatenate([[f1 * sdd + f2 * sd * sd], ddq])
    ddQ[5] -= ddQ[0]
    r = w[TT_M:TT_M + 36].reshape(6, 6) @ ddQ + w[TT_H:TT_H + 6]
    return r[1:], r[0]


def test_closed_form_is_the_kernels_step_through_the_rotation(case):
    cfg, problem, cycle, step, g = case
    assert np.count_nonzero(np.real(g.cop) == cfg.robot.foot.toe) > GRID // 4  # the CoP at the toe from s_r
    assert g.fixed_point == pytest.approx(cycle.fixed_point, rel=1e-12)
    assert g.slope == pytest.approx(cycle.slope, rel=1e-10)
    assert g.duration == pytest.approx(step.duration, rel=1e-12)
    c = np.real(step.curve)
    assert g.rz == pytest.approx(c[:, zd.RC_RZ], rel=1e-9, abs=1e-9)
    assert g.rx == pytest.approx(c[:, zd.RC_RX], rel=1e-9, abs=1e-9)
    assert g.speed == pytest.approx(problem.reference.step_length / step.duration, rel=1e-12)  # toe to toe


def test_J_and_torques_are_the_full_dynamics_integrated(case):
    cfg, problem, cycle, step, g = case
    c = np.real(step.curve)
    torques, moments = [], []
    for r in range(len(c)):
        tq, moment = _torque_and_moment(problem, c[r, zd.RC_S], c[r, zd.RC_SDOT], c[r, zd.RC_SDDOT], r % 3 == 2)
        torques.append(tq)
        moments.append(moment)
    torques = np.array(torques)
    assert np.max(np.abs(moments)) < 1e-9 * np.max(np.abs(torques))  # the unactuated row: the toe's moment balance
    assert g.torque == pytest.approx(torques, rel=1e-9, abs=1e-9)
    # J: the 6-DoF torques integrated in time (the trapezoid on the interval ends of a 10x finer step of
    # the kernels), against the closed form's Simpson rule on its own points
    fine = Problem.from_config(load_config(TOE, [f"analysis.grid={10 * GRID}"])).zero_dynamics()
    cf = np.real(fine.step(cycle.fixed_point / problem.alpha, record=True).curve)
    # each interval by its own ends (the torques jump at s_r with q_f^d''; the middles' times are estimates)
    rows = [r for r in range(len(cf)) if r % 3 != 1]
    g2 = np.array([np.sum(_torque_and_moment(problem, *cf[r, [zd.RC_S, zd.RC_SDOT, zd.RC_SDDOT]], r % 3 == 2)[0] ** 2)
                   for r in rows]).reshape(-1, 2)
    t = cf[rows, zd.RC_TIME].reshape(-1, 2)
    integral = np.sum(0.5 * (g2[:, 0] + g2[:, 1]) * (t[:, 1] - t[:, 0]))
    assert g.J == pytest.approx(integral / problem.reference.step_length, rel=2e-4)


def test_constraints_read_the_rotation_sub_phase(case):
    cfg, problem, cycle, step, g = case
    design = Design(load_config(TOE, ["optimize.free=[path.alpha, path.toe_roll.start, path.toe_roll.angle]",
                                      f"optimize.grid={GRID}", "robot.joint_limits=[null, null, null, null, "
                                      "[-40, 40]]"]))
    g = design.evaluator.gait(design.cfg)  # the same points, with the path's angles for the joint limits
    groups = design.terms(g, safe=False)[1]
    mg = design.mg
    toe = np.real(g.s) > float(problem.pc[P_TOE_START])
    # R_z and friction in the rotation: the reduced step's own reactions
    c = np.real(step.curve)
    assert groups["rz"][toe] == pytest.approx((c[toe, zd.RC_RZ] - design.opt.rz_margin) / mg, rel=1e-9)
    mu = design.opt.mu
    assert groups["friction"][toe] == pytest.approx((mu ** 2 * c[toe, zd.RC_RZ] ** 2 - c[toe, zd.RC_RX] ** 2) / mg ** 2,
                                                    rel=1e-9, abs=1e-12)
    assert groups["torque"].size == 5 * len(g.s)
    # clearance from the ground: the swing sole from the joint positions, the stance ankle a_z above the toe
    for k in np.flatnonzero(g.clearance_s > float(problem.pc[P_TOE_START]))[::20]:
        sk = float(g.clearance_s[k])
        qf = foot_angle(problem.pc, sk, 0)[0]
        az = problem.pc[P_LMAX] * np.sin(qf) + problem.pc[P_HP] * np.cos(qf)
        sole = joint_positions(problem.pc, problem.reference.q(sk)[0])[5, 1] + az - problem.pc[P_HP]
        assert g.swing_height[k] == pytest.approx(sole, abs=1e-12)
    # the stance ankle joint is q5 - q_f: at s = 1 the path's q5 minus the 2 deg roll
    q1 = problem.reference.q(1.0)[0]
    assert g.joints[-1, 4] == pytest.approx(q1[4] - np.radians(cfg.path.toe_roll.angle), abs=1e-12)
    assert g.old_foot_vz > 0 and abs(g.impact_height) < 1e-12  # landing flat on the ground, the old toe lifting


def test_gradients_in_the_toe_roll_are_central_differences():
    design = Design(load_config(TOE, ["optimize.grid=40", "robot.joint_limits=[null, null, null, null, [-40, 40]]",
                                      "optimize.free=[path.alpha, 'path.q_mid[0]', path.toe_roll.start, "
                                      "path.toe_roll.angle]"]))
    x = np.array([0.1, -0.2, 0.3, 0.25])
    grad = design.gradient(x)
    c0 = design.evaluate(x)["c"]
    for j in range(len(x)):
        e = np.zeros_like(x)
        e[j] = 1e-5
        fp, fm = design.evaluate(x + e), design.evaluate(x - e)
        assert grad["df"][j] == pytest.approx((fp["f"] - fm["f"]) / 2e-5, rel=1e-6, abs=1e-9), j
        fd = (fp["c"] - fm["c"]) / 2e-5
        assert np.allclose(grad["dc"][:, j], fd, rtol=1e-5, atol=1e-7 * max(1.0, np.abs(c0).max())), j


def test_law_2_and_a_flat_gait_refuse_the_toe_keys():
    with pytest.raises(ProblemError, match="law 1 only"):
        Evaluator(load_config(TOE, ["control.law=2"]), GRID)
    with pytest.raises(ValueError, match="needs a path.toe_roll section"):
        Design(load_config(None, ["optimize.free=[path.alpha, path.toe_roll.start]"]))


def test_the_full_order_needs_are_the_reduced_cycles():
    """simulate_toe's torque and friction needs (the optimiser's full-order check) on the cycle: the
    reduced analysis's, through both contact modes."""
    from copwalk.analysis.poincare import analyse
    from copwalk.analysis.toe_contact import simulate_toe
    from copwalk.config import with_overrides

    cfg = with_overrides(load_config(TOE), ["sim.speed_factor=1"])
    r = simulate_toe(Problem.from_config(cfg), steps=2, rtol=1e-10, atol=1e-11, needs=True)
    assert r["outcome"] == "completed"
    pr = analyse(cfg)
    assert r["max_torque"] == pytest.approx(pr.max_torque, rel=1e-4)  # sampled, not refined between samples
    assert r["friction_needed"] == pytest.approx(pr.max_friction, rel=1e-4)


def test_the_pivoting_foot_slips_out_of_its_friction_cone():
    """The pivoting loop's slip guard (terrain.friction at the toe): the cycle needs 0.2563, so with
    mu = 0.24 the toe slips in the rotation sub-phase, where |R_x/R_z| reaches mu."""
    from copwalk.analysis.toe_contact import simulate_toe
    from copwalk.config import with_overrides

    cfg = with_overrides(load_config(TOE), ["sim.speed_factor=1", "terrain.friction=0.24"])
    problem = Problem.from_config(cfg)
    r = simulate_toe(problem, steps=2, needs=True)
    assert r["outcome"] == "slipped"
    assert r["x_end"][10] > float(problem.pc[P_TOE_START]) and len(r["rotation_s"]) == 1  # pivoting
    assert r["friction_needed"] == pytest.approx(0.24, rel=1e-9)
