"""The exact monodromy of one toe-roll step (copwalk.analysis.toe_monodromy, copwalk.core.toe_jacobian):
the complex-step Jacobians against differences of the kernels (with a finite push's force and the
actuator limit too), the dominant multiplier against the
reduced slope (both laws, 1e-8), the monodromy against central differences of the contact-mode
simulator, on the cycle and with a plant error that starts the rotation early or late."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.analysis import toe_monodromy as tm
from copwalk.analysis.toe_contact import _flat_plant_pivot_law
from copwalk.analysis.toe_monodromy import _fd_map, impact_jacobian, impact_section, toe_monodromy
from copwalk.config import load_config, with_overrides
from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.core.biped import P_LMAX
from copwalk.core.resets import PUSH_HIP, PUSH_TORSO
from copwalk.core.toe_jacobian import cop_guard_gradient, pivot_jacobian, swing_height_gradient
from copwalk.problem import Problem


PAPER_ERROR = ("plant_error.torso.mass=0.5", "plant_error.torso.inertia=0.3", "plant_error.thigh.mass=0.1",
               "plant_error.thigh.inertia=0.1", "plant_error.shank.mass=0.3", "plant_error.shank.inertia=0.3")


def _problem(law, *sets):
    return Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"),
                                              ["sim.speed_factor=1", f"control.law={law}", *sets]))


@pytest.fixture(scope="module")
def problem():
    return _problem(1)


def _cycle_z(problem):
    q0, d1, _ = problem.reference.point(0.0)
    return np.concatenate([q0, d1 * problem.cycle.fixed_point / problem.alpha])


def _off_path(problem, s):
    """A pivoting state 0.02 rad and 0.1 rad/s off the path (|e| >> delta: differences of the kernel
    are accurate there)."""
    q, d1, _ = problem.reference.point(s)
    x = np.zeros(tl.N_XT)
    x[:5], x[5:10] = q + 0.02 * np.arange(5), d1 * 3.0 + 0.1
    x[cl.X_S], x[cl.X_SD], x[tl.X_QF], x[tl.X_DQF] = s, 3.0, 0.01, 0.05
    return x


def richardson(fun, x, h, forward=()):
    """d fun / dx by fourth-order central differences (step h max(1, |x_j|)); the columns in
    ``forward`` by the fourth-order forward stencil (a kink behind x)."""
    cols = []
    for j in range(len(x)):
        hj = h * max(1.0, abs(x[j]))

        def at(t, j=j):
            xx = x.copy()
            xx[j] += t
            return np.asarray(fun(xx), dtype=float)
        if j in forward:
            f = [at(k * hj) for k in range(5)]
            cols.append((-25.0 * f[0] + 48.0 * f[1] - 36.0 * f[2] + 16.0 * f[3] - 3.0 * f[4]) / (12.0 * hj))
        else:
            cols.append((8.0 * (at(hj) - at(-hj)) - (at(2 * hj) - at(-2 * hj))) / (12.0 * hj))
    return np.array(cols).T


def _ctrl(problem, bias):
    c = problem.ctrl.copy()
    c[cl.K_ANKLE_BIAS], c[cl.K_NOMINAL] = bias, 0.0
    return c


@pytest.mark.parametrize("s", [0.8, 0.65])
def test_pivot_jacobian_is_the_kernels_derivative(problem, s):
    """Complex step: the field is pivot_rhs to the bit, the Jacobian the kernel's differences (measured
    5.5e-11 of |J|, their own error); at s = s_r (0.65) the s column is the rotation's side's."""
    args = (problem.pc, problem.pp, problem.reference.coeffs, problem.ctrl)
    x = _off_path(problem, s)
    J, f = pivot_jacobian(x, *args, 0)
    assert np.array_equal(f, tl.pivot_closed_loop(x, *args)[0])
    Jk = richardson(lambda xx: tl.pivot_closed_loop(xx, *args)[0], x, 3e-6, forward=(cl.X_S,) if s == 0.65 else ())
    assert np.max(np.abs(J - Jk)) < 1e-9 * np.max(np.abs(J)), np.max(np.abs(J - Jk)) / np.max(np.abs(J))
    assert np.all(J[:, cl.X_W] == 0.0)


def _varied(problem, ctrl, case):
    """ctrl with a finite push's force on the hip or the torso, or a 300 N m actuator limit (at the
    states below it clips two joints' torques, the others 30 N m or more inside it)."""
    c = ctrl.copy()
    if case == "saturated":
        c[cl.K_TQ_LIMIT] = 300.0
    elif case != "plain":
        c[cl.K_PUSH_FX], c[cl.K_PUSH_FZ] = -80.0, 30.0
        c[cl.K_PUSH_POINT] = PUSH_TORSO if case == "torso" else PUSH_HIP
    return c


@pytest.mark.parametrize("case", ["hip", "torso", "saturated"])
def test_pivot_jacobian_with_a_finite_push_or_saturation_is_the_loops_derivative(problem, case):
    """A finite push's force (K_PUSH_*) and the actuator limit reach the complex-step field as the
    loop: the field is pivot_rhs to the bit, the Jacobian the loop's differences (measured 5.8e-11 of
    |J|), and the push's or the clip's term in it is far above the differences' error (2.5e6 times
    it: the push, 1e11: the clip)."""
    c = _varied(problem, problem.ctrl, case)
    args = (problem.pc, problem.pp, problem.reference.coeffs, c)
    x = _off_path(problem, 0.8)
    J, f = pivot_jacobian(x, *args, 0)
    dx, aux, _ = tl.pivot_closed_loop(x, *args)
    assert np.array_equal(f, dx)
    assert (aux[cl.A_SAT] == 0b1010) == (case == "saturated")
    Jk = richardson(lambda xx: tl.pivot_closed_loop(xx, *args)[0], x, 3e-6)
    assert np.max(np.abs(J - Jk)) < 1e-9 * np.max(np.abs(J)), np.max(np.abs(J - Jk)) / np.max(np.abs(J))
    J0 = pivot_jacobian(x, problem.pc, problem.pp, problem.reference.coeffs, problem.ctrl, 0)[0]
    assert np.max(np.abs(J - J0)) > 1e3 * np.max(np.abs(J - Jk))


@pytest.mark.parametrize("case", ["plain", "hip", "torso", "saturated"])
def test_late_mode_jacobian_is_the_flat_plants_under_the_pivot_law(problem, case):
    """The late mode (the flat plant under the pivot law), with a plant error, and a finite push's
    force or the actuator limit: field to the bit, the Jacobian the differences of the simulator's
    late field (copwalk.analysis.toe_contact; measured 6.5e-11 of |J|), the push's or the clip's term
    far above their error (4.4e5 times it, 9e10)."""
    c0 = _ctrl(problem, 22.0)
    c = _varied(problem, c0, case)
    args = (problem.pc, problem.pp, problem.reference.coeffs, c)
    x = _off_path(problem, 0.7)[:cl.N_X]
    J, f = pivot_jacobian(x, *args, 1)
    assert np.array_equal(f, _flat_plant_pivot_law(problem, x, c)[0])
    Jk = richardson(lambda xx: _flat_plant_pivot_law(problem, xx, c)[0], x, 3e-6)
    assert np.max(np.abs(J - Jk)) < 1e-9 * np.max(np.abs(J)), np.max(np.abs(J - Jk)) / np.max(np.abs(J))
    if case != "plain":
        J0 = pivot_jacobian(x, problem.pc, problem.pp, problem.reference.coeffs, c0, 1)[0]
        assert np.max(np.abs(J - J0)) > 1e3 * np.max(np.abs(J - Jk))


def test_guard_gradients_and_impact_jacobian(problem):
    """The CoP guard at the toe (flat loop's A_TOE, its value and gradient), the swing sole's height
    and the toe landing's map against fourth-order differences."""
    c = _ctrl(problem, -30.0)
    loop = tm._Loop(problem, c)
    x = _off_path(problem, 0.5)[:cl.N_X]
    f, J = loop.flat_f(x), loop.flat_j(x)
    grad, value = cop_guard_gradient(problem.pp, x, f[cl.X_DQ:cl.X_DQ + 5].copy(),
                                     np.ascontiguousarray(J[cl.X_DQ:cl.X_DQ + 5]), loop.lever)
    g = loop.flat_g(x)[cl.E_TOE]
    assert value == pytest.approx(g, rel=1e-12, abs=1e-12)
    gk = richardson(lambda xx: [loop.flat_g(xx)[cl.E_TOE]], x, 1e-5)[0]
    assert np.max(np.abs(grad - gk)) < 1e-8 * np.max(np.abs(grad))
    xp = _off_path(problem, 0.9)
    gk = richardson(lambda xx: [loop.pivot_g(xx)[cl.E_IMPACT]], xp, 1e-4)[0]
    assert np.max(np.abs(swing_height_gradient(problem.pc, xp, 1) - gk)) < 1e-10
    gk = richardson(lambda xx: [loop.flat_g(xx[:cl.N_X])[cl.E_IMPACT]], xp, 1e-4)[0]
    xf = xp.copy()
    xf[tl.X_QF:] = 0.0
    assert np.max(np.abs(swing_height_gradient(problem.pc, xf, 0)[:cl.N_X] - gk[:cl.N_X])) < 1e-10
    D = impact_jacobian(problem, xp)
    Dk = richardson(lambda xx: impact_section(problem, xx), xp, 1e-4)
    assert np.max(np.abs(D - Dk)) < 1e-9 * np.max(np.abs(D))


@pytest.mark.parametrize("law", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_dominant_multiplier_is_the_reduced_slope(law):
    """With the plant the model the zero dynamics is invariant: the dominant multiplier of the exact
    monodromy (the flat -> pivot switch's saltation and the toe landing's inside) is the reduced
    slope to 1e-8 (measured: 3.2e-12 law 1), the others ~0."""
    p = _problem(law)
    z = _cycle_z(p)
    pz, D, info = toe_monodromy(p, z)
    assert info["start_mode"] == "at_s_r" and info["rotation_s"] == pytest.approx(0.65, abs=1e-12)
    assert np.max(np.abs(pz - z)) < 1e-9  # on the cycle
    ev = np.linalg.eigvals(D)
    ev = ev[np.argsort(-np.abs(ev))]
    assert abs(ev[0].imag) < 1e-12
    assert ev[0].real == pytest.approx(p.cycle.slope, abs=1e-8)
    assert abs(ev[1]) < 1e-7


def _against_differences(problem, z, D, ctrl, directions):
    for v, h, tol in directions:
        ends = [_fd_map(problem, z + sign * h * v, 1e-12, 1e-12, ctrl)[1] for sign in (1.0, -1.0)]
        fd = (ends[0] - ends[1]) / (2.0 * h)
        assert np.max(np.abs(D @ v - fd)) < tol * max(1.0, np.max(np.abs(fd))), np.max(np.abs(D @ v - fd))


@pytest.mark.slow
def test_monodromy_against_central_differences_of_the_simulator(problem):
    """D v against (P(z + h v) - P(z - h v)) / 2h of the contact-mode simulator (RK45, rtol 1e-12)
    along the cycle's speed (the reduced slope's direction) and a joint-velocity error."""
    z = _cycle_z(problem)
    _, D, _ = toe_monodromy(problem, z)
    d1 = problem.reference.point(0.0)[1]
    _against_differences(problem, z, D, None, ((np.concatenate([np.zeros(5), d1]), 1e-4, 5e-9),
                                               (np.eye(10)[7], 1e-4, 1e-8)))  # measured 6.3e-10, 1.4e-9 (h^2)


@pytest.mark.parametrize("case", ["early", "late"])
def test_early_and_late_rotation_against_central_differences(case):
    """A plant error moves the rotation's start: a -40 N m ankle-torque offset at s_r = 0.7 starts it
    early (s = 0.605: the flat plant's CoP at the toe; the pivot law's q_f^d'' then jumps at s_r while
    pivoting), Sect. 6's heavier plant (configs/paper-model-error.yaml) at s_r = 0.65 late (s = 0.6530:
    the flat plant under the pivot law until its CoP reaches the toe; a positive ankle offset instead
    puts the CoP behind the heel at s = 0, a run that ends there). D v against central differences of
    the simulator along the cycle's speed (measured 8.4e-9 early, 1.4e-9 late at h = 1e-4) and a
    joint-velocity error (4.3e-9, 1.1e-9)."""
    if case == "early":
        p = _problem(1, "path.toe_roll={start: 0.7, angle: 2.0}")
        c = _ctrl(p, -40.0)
    else:
        p = _problem(1, *PAPER_ERROR)
        c = None
    z = _cycle_z(p)
    _, D, info = toe_monodromy(p, z, ctrl=c)
    assert info["start_mode"] == case
    assert info["rotation_s"] == pytest.approx(0.605050 if case == "early" else 0.652974, abs=1e-6)
    d1 = p.reference.point(0.0)[1]
    _against_differences(p, z, D, c, ((np.concatenate([np.zeros(5), d1]), 1e-4, 5e-8), (np.eye(10)[7], 1e-4, 5e-8)))
