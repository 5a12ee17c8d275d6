"""The exact monodromy of one toe-roll step (copwalk.analysis.toe_monodromy): the pivot law's Jacobian
against differences of the kernel, the dominant multiplier against the reduced slope (both laws, 1e-8),
the monodromy against central differences of the contact-mode simulator."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.analysis.toe_monodromy import _fd_map, toe_monodromy
from copwalk.analysis.toe_tangents import finite_time_terms, pivot_field, pivot_jacobian, richardson
from copwalk.config import load_config, with_overrides
from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.problem import Problem


def _problem(law):
    return Problem.from_config(with_overrides(load_config("configs/toe-roll.yaml"),
                                              ["sim.speed_factor=1", f"control.law={law}"]))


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


def test_pivot_field_is_the_kernel_and_its_jacobian_the_kernels_differences(problem):
    args = (problem.pc, problem.pp, problem.reference.coeffs, problem.ctrl)
    x = _off_path(problem, 0.8)
    psi, _ = finite_time_terms(x, problem.pc, problem.reference.coeffs, problem.ctrl)
    f = tl.pivot_closed_loop(x, *args)[0]
    assert np.max(np.abs(pivot_field(x, psi, *args[:3], problem.ctrl) - f)) < 1e-14 * np.max(np.abs(f)) * 10
    J = pivot_jacobian(x, *args)
    Jk = richardson(lambda xx: tl.pivot_closed_loop(xx, *args)[0], x, 3e-6)
    assert np.max(np.abs(J - Jk)) < 1e-9 * np.max(np.abs(J))  # measured 5.5e-11
    # the smooth part's step: halving it changes J by round-off and h^4
    assert np.max(np.abs(pivot_jacobian(x, *args, h=5e-4) - J)) < 1e-10 * np.max(np.abs(J))


@pytest.mark.parametrize("law", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_dominant_multiplier_is_the_reduced_slope(law):
    """With the plant the model the zero dynamics is invariant: the dominant multiplier of the exact
    monodromy (the flat -> pivot switch's saltation and the toe landing's inside) is the reduced
    slope to 1e-8 (measured: 8.7e-12 law 1, 1.3e-11 law 2), the others ~0."""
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


@pytest.mark.slow
def test_monodromy_against_central_differences_of_the_simulator(problem):
    """D v against (P(z + h v) - P(z - h v)) / 2h of the contact-mode simulator (RK45, rtol 1e-12)
    along the cycle's speed (the reduced slope's direction) and a joint-velocity error."""
    z = _cycle_z(problem)
    _, D, _ = toe_monodromy(problem, z)
    q0, d1, _ = problem.reference.point(0.0)
    for v, h, tol in ((np.concatenate([np.zeros(5), d1]), 1e-4, 5e-9), (np.eye(10)[7], 1e-4, 1e-8)):  # measured 6.3e-10, 1.4e-9 (h^2)
        ends = [_fd_map(problem, z + sign * h * v, 1e-12, 1e-12)[1] for sign in (1.0, -1.0)]
        fd = (ends[0] - ends[1]) / (2.0 * h)
        assert np.max(np.abs(D @ v - fd)) < tol * max(1.0, np.max(np.abs(fd))), np.max(np.abs(D @ v - fd))
