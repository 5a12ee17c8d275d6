"""The toe-roll plant (copwalk.analysis.toe_contact, copwalk.core.toe_loop) with the paper's model errors
of Sect. 6 (configs/paper-model-error.yaml): the simulated robot has the erroneous masses and inertias
(``problem.pp``), the controller the nominal model (``problem.pc``), in every contact mode.

- a plant error of zero is the nominal run, bit for bit;
- pivoting: the controller's torques are the nominal model's (bit for bit, the same as with a perfect
  plant), and the plant's ddQ and toe reaction are the erroneous robot's, checked against a Pinocchio
  chain rooted at the toe and built from the erroneous parameters (tests/core/test_toe_model.py's), to
  1e-12; the flat mode's ddq is the flat plant's forward dynamics with the erroneous parameters;
- the toe landing is the erroneous robot's impact.
"""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from copwalk.analysis.toe_contact import PIVOT_FAILURES, simulate_toe  # noqa: E402
from copwalk.config import load_config, with_overrides  # noqa: E402
from copwalk.core import closed_loop as cl  # noqa: E402
from copwalk.core import toe_loop as tl  # noqa: E402
from copwalk.core.cop import RIGHT  # noqa: E402
from copwalk.core.biped import P_LMAX, P_TOE_ANGLE, P_TOE_START, forward_dynamics  # noqa: E402
from copwalk.core.laws import MODE_NATURAL  # noqa: E402
from copwalk.core.toe import FA_D1, FA_Q, FA_SIZE, foot_angle_into  # noqa: E402
from copwalk.core.toe_impact import FOOT_RATE_KEPT, toe_impact  # noqa: E402
from copwalk.problem import Problem  # noqa: E402
from tests.core.test_toe_model import P0, P_MAP, build_chain  # noqa: E402

TOL = 1e-12
PAPER_ERROR = ["plant_error.torso.mass=0.5", "plant_error.torso.inertia=0.3", "plant_error.thigh.mass=0.1",
               "plant_error.thigh.inertia=0.1", "plant_error.shank.mass=0.3", "plant_error.shank.inertia=0.3"]
ZERO_ERROR = [k.split("=")[0] + "=0.0" for k in PAPER_ERROR]


def _problem(extra=(), law=1, build=False):
    cfg = with_overrides(load_config("configs/toe-roll.yaml"), ["sim.speed_factor=1", f"control.law={law}", *extra])
    return Problem.build(cfg) if build else Problem.from_config(cfg)


@pytest.fixture(scope="module")
def nominal():
    return _problem()


@pytest.fixture(scope="module")
def heavy():
    return _problem(PAPER_ERROR)


def test_the_paper_error_config_is_the_one_used_here(heavy):
    """The keys set here are configs/paper-model-error.yaml's."""
    pe = load_config("configs/paper-model-error.yaml").plant_error
    assert heavy.config.plant_error == pe
    assert not heavy.nominal and np.array_equal(heavy.pc, _problem().pc)


@pytest.mark.parametrize("law", [1, 2])
def test_zero_plant_error_is_the_nominal_run_bit_for_bit(law):
    """Every plant_error key given as 0 (a config of its own, built uncached): the same plant vector, and
    two steps of the contact-mode plant with the same numbers, bit for bit."""
    nom, zero = _problem(law=law, build=True), _problem(ZERO_ERROR, law=law, build=True)
    assert zero.config.plant_error.torso.mass == 0.0 and zero is not nom
    assert np.array_equal(zero.pp, nom.pp) and zero.nominal
    a, b = simulate_toe(nom, steps=2), simulate_toe(zero, steps=2)
    assert a["outcome"] == b["outcome"] == "completed"
    for key in ("sdot_end", "rotation_s", "rotation_t", "qf_impact", "x_end"):
        assert np.array_equal(a[key], b[key]), key
    assert a["start_mode"] == b["start_mode"] and a["nfev"] == b["nfev"]


def _pivot_states(problem, n=5, seed=7):
    """States pivoting on the toe near the path in the rotation sub-phase (q_f near q_f^d(s))."""
    rng = np.random.default_rng(seed)
    pc, out = problem.pc, []
    for s in np.linspace(0.7, 0.95, n):
        q, d1, _ = problem.reference.point(s)
        sd = rng.uniform(2.5, 3.5)
        fa = np.zeros(FA_SIZE)
        foot_angle_into(pc[P_TOE_START], pc[P_TOE_ANGLE], s, RIGHT, fa, 0)
        x = np.zeros(tl.N_XT)
        x[:5] = q + rng.uniform(-0.02, 0.02, 5)
        x[5:10] = d1 * sd + rng.uniform(-0.2, 0.2, 5)
        x[cl.X_S], x[cl.X_SD] = s, sd
        x[tl.X_QF] = fa[FA_Q] + rng.uniform(-0.003, 0.003)
        x[tl.X_DQF] = fa[FA_D1] * sd + rng.uniform(-0.05, 0.05)
        out.append(x)
    return out


def _pinocchio_pivot(p, x, torque):
    """ddQ (Q = (q_f, q_1..q_4, q_5 - q_f)) of the robot of parameters p turning about its toe under
    (0, torque), from Pinocchio's ABA, and the toe's reaction m r_G'' + m g e_z at that ddQ."""
    Q = np.concatenate([[x[tl.X_QF]], x[:5]])
    dQ = np.concatenate([[x[tl.X_DQF]], x[5:10]])
    Q[5] -= Q[0]
    dQ[5] -= dQ[0]
    model = build_chain(p, floating=False)
    tau = np.linalg.solve(P_MAP.T, np.concatenate([[0.0], torque]))
    ddQ = np.linalg.solve(P_MAP, pin.aba(model, model.createData(), P_MAP @ Q + P0, P_MAP @ dQ, tau))
    return ddQ, _pinocchio_reaction(p, Q, dQ, ddQ)


def _pinocchio_reaction(p, Q, dQ, ddQ):
    model = build_chain(p, floating=False)
    data = model.createData()
    pin.centerOfMass(model, data, P_MAP @ Q + P0, P_MAP @ dQ, P_MAP @ ddQ)
    return data.mass[0] * np.array([data.acom[0][0], data.acom[0][2] - model.gravity.linear[2]])


def _pivot_outputs(problem, x, ctrl=None):
    ctrl = problem.ctrl if ctrl is None else ctrl
    dx, aux, code = tl.pivot_closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, ctrl)
    assert code == 0
    ddQ = np.concatenate([[aux[tl.A_DDQF]], aux[cl.A_DDQ:cl.A_DDQ + 5]])
    ddQ[5] -= ddQ[0]
    return aux[cl.A_TQ:cl.A_TQ + 5].copy(), ddQ, aux[[cl.A_RX, cl.A_RZ]].copy(), dx


def test_pivoting_plant_is_the_erroneous_robot_and_the_controller_the_nominal_one(nominal, heavy):
    """While pivoting: the torques are the nominal controller's (the same bits as with a perfect plant);
    the plant's ddQ and toe reaction are Pinocchio's for the erroneous robot under those torques, to
    1e-12; and they are not the nominal robot's (the comparison can fail)."""
    for x in _pivot_states(heavy):
        tq, ddQ, R, dx = _pivot_outputs(heavy, x)
        tq_nom, ddQ_nom, _, _ = _pivot_outputs(nominal, x)
        assert np.array_equal(tq, tq_nom)
        ddQ_ref, R_ref = _pinocchio_pivot(heavy.pp, x, tq)
        scale = max(1.0, float(np.max(np.abs(ddQ_ref))))
        assert np.max(np.abs(ddQ - ddQ_ref)) <= TOL * scale, np.max(np.abs(ddQ - ddQ_ref))
        assert np.max(np.abs(R - R_ref)) <= TOL * float(np.max(np.abs(R_ref))), (R, R_ref)
        # the state's derivative carries them (q5 the shank's absolute angle)
        assert dx[tl.X_DQF] == ddQ[0] and dx[cl.X_DQ + 4] == ddQ[5] + ddQ[0]
        # not vacuous: the nominal robot under the same torques accelerates otherwise
        ddQ_n, _ = _pinocchio_pivot(nominal.pp, x, tq)
        assert np.max(np.abs(ddQ_n - ddQ_ref)) > 1e-2 * scale
        Q = np.concatenate([[x[tl.X_QF]], x[:4], [x[4] - x[tl.X_QF]]])
        dQ = np.concatenate([[x[tl.X_DQF]], x[5:9], [x[9] - x[tl.X_DQF]]])
        assert np.max(np.abs(_pinocchio_reaction(nominal.pp, Q, dQ, ddQ) - R_ref)) > 10.0  # the mass counts
        # and a controller with the plant's model would ask other torques
        tq_pp = tl.pivot_closed_loop(x, heavy.pp, heavy.pp, heavy.reference.coeffs, heavy.ctrl)[1][cl.A_TQ:cl.A_TQ + 5]
        assert np.max(np.abs(tq_pp - tq)) > 1.0
        assert np.max(np.abs(ddQ_nom - ddQ)) > 1e-2 * scale


def test_flat_mode_plant_is_the_erroneous_flat_robot(nominal, heavy):
    """Foot flat (the mode before the rotation): the flat loop's ddq is the flat plant's forward dynamics
    with the erroneous parameters under the nominal controller's torques, to 1e-12."""
    rng = np.random.default_rng(11)
    for s in (0.1, 0.3, 0.5):
        q, d1, _ = heavy.reference.point(s)
        x = np.zeros(cl.N_X)
        x[:5], x[5:10] = q + rng.uniform(-0.02, 0.02, 5), d1 * 3.0 + rng.uniform(-0.2, 0.2, 5)
        x[cl.X_S], x[cl.X_SD] = s, 3.0
        _, aux = cl.closed_loop(x, heavy.pc, heavy.pp, heavy.reference.coeffs, heavy.cop, heavy.lp, heavy.ctrl,
                                MODE_NATURAL)[:2]
        _, aux_n = cl.closed_loop(x, nominal.pc, nominal.pp, nominal.reference.coeffs, nominal.cop, nominal.lp,
                                  nominal.ctrl, MODE_NATURAL)[:2]
        tq = aux[cl.A_TQ:cl.A_TQ + 5]
        assert np.array_equal(tq, aux_n[cl.A_TQ:cl.A_TQ + 5])
        ref = forward_dynamics(heavy.pp, x[:5].copy(), x[5:10].copy(), tq.copy())
        ddq = aux[cl.A_DDQ:cl.A_DDQ + 5]
        assert np.max(np.abs(ddq - ref)) <= TOL * max(1.0, float(np.max(np.abs(ref))))
        assert np.max(np.abs(ddq - aux_n[cl.A_DDQ:cl.A_DDQ + 5])) > 1e-2


def test_toe_landing_is_the_erroneous_robots_impact(heavy):
    """One step of the heavier plant: the state after the toe landing is the erroneous robot's impact
    map of the state before it (bit for bit), and differs from the nominal robot's."""
    r = simulate_toe(heavy, steps=1)
    assert r["outcome"] == "completed" and r["start_mode"][0] in ("early", "at_s_r", "late")
    x = r["x_impact"][0]
    Q = np.concatenate([[x[tl.X_QF]], x[:5]])
    dQ = np.concatenate([[x[tl.X_DQF]], x[5:10]])
    Q[5] -= Q[0]
    dQ[5] -= dQ[0]
    dq_pp = toe_impact(heavy.pp, Q.copy(), dQ.copy(), FOOT_RATE_KEPT)[1]
    dq_pc = toe_impact(heavy.pc, Q.copy(), dQ.copy(), FOOT_RATE_KEPT)[1]
    assert np.array_equal(r["x_end"][5:10], dq_pp)
    assert np.max(np.abs(dq_pp - dq_pc)) > 1e-3


def test_work_of_the_torques_is_the_erroneous_robots_energy_change(heavy):
    """Over one single support of the heavier plant (flat, then pivoting): the work of the torques (the
    state W) equals the change of the erroneous robot's mechanical energy (rotors included), to 1e-9 of
    it; the nominal robot's energy misses it by far (every mode's plant is the erroneous robot)."""
    x0 = heavy.initial_state()
    r = simulate_toe(heavy, steps=1, x0=x0, rtol=1e-11, atol=1e-12)
    assert r["outcome"] == "completed" and r["start_mode"][0] in ("early", "at_s_r", "late")
    x1 = r["x_impact"][0]

    def energy(p, x):
        k, v = tl.pivot_energy(p, np.concatenate([x[:cl.N_X], x[cl.N_X:], np.zeros(tl.N_XT - len(x))]))
        return k + v

    work = x1[cl.X_W] - x0[cl.X_W]
    d_pp = energy(heavy.pp, x1) - energy(heavy.pp, x0)
    d_pc = energy(heavy.pc, x1) - energy(heavy.pc, x0)
    assert abs(work - d_pp) <= 1e-9 * abs(energy(heavy.pp, x0)), (work, d_pp)
    assert abs(work - d_pc) > 1.0, (work, d_pc)


LIGHTER = [k.split("=")[0] + "=" + repr(-float(k.split("=")[1])) for k in PAPER_ERROR]


def test_a_guard_violated_at_a_step_start_ends_the_run_there_as_the_flat_plant_does():
    """The paper's errors with the opposite sign (a lighter plant): its CoP is beyond the heel (-0.082 m,
    l_min = 0.06 m, where the paper's l^d starts) on the path at s = 0. The flat plant (the numba loop,
    core.events.violated) ends ``cop_outside`` at t = 0; so does the contact-mode plant, instead of integrating a foot that would
    tip about its heel (solve_ivp's events see crossings only)."""
    from copwalk.analysis.simulate import simulate
    from copwalk.outcomes import Outcome

    flat = simulate(with_overrides(load_config(), LIGHTER), 2, record=False)
    assert flat.outcome == Outcome.COP_OUTSIDE and flat.outcome_time == 0.0 and len(flat.sdot_end) == 0
    r = simulate_toe(_problem(LIGHTER), steps=2)
    assert r["outcome"] == "cop_outside" and r["t"] == 0.0 and len(r["sdot_end"]) == 0 and r["nfev"] == 0


def test_a_cop_beyond_the_toe_at_a_step_start_pivots_at_once(nominal):
    """An ankle-torque offset of -150 N m on the plant puts the flat contact's CoP beyond the toe at s = 0:
    the plant pivots there (early, at the start's s) and the step fails while pivoting (q_f^d = 0 before
    s_r; with this offset the robot falls back)."""
    ctrl = nominal.ctrl.copy()
    ctrl[cl.K_ANKLE_BIAS], ctrl[cl.K_NOMINAL] = -150.0, 0.0
    x0 = nominal.initial_state()
    aux = cl.closed_loop(x0, nominal.pc, nominal.pp, nominal.reference.coeffs, nominal.cop, nominal.lp, ctrl,
                         MODE_NATURAL)[1]
    assert aux[cl.A_COP] > nominal.pp[P_LMAX] + 0.05  # the premise
    r = simulate_toe(nominal, steps=1, x0=x0, ctrl=ctrl)
    assert r["start_mode"] == ["early"] and r["rotation_s"][0] == x0[cl.X_S] and r["rotation_t"][0] == 0.0
    assert r["outcome"] in PIVOT_FAILURES.values() and len(r["x_end"]) == tl.N_XT  # failed pivoting
