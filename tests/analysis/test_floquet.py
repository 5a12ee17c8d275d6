"""Exact stability numbers of the full-order loop (issue 10): the monodromy from the variational
equations with saltation matrices, against the reduced model's slope and law 2's closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from copwalk.analysis.floquet import floquet, monodromy, sorted_eig
from copwalk.analysis.poincare import analyse
from copwalk.config import load_config
from copwalk.core.biped import P_INERTIA, T_MATRIX, dynamics_terms
from copwalk.problem import Problem

KVS = (2.0, 5.0, 20.0)


def law2(kvs):
    return load_config(None, ["control.law=2", f"control.kvs={kvs:g}"])


def closed_form(kvs, period, alpha):
    """Away from the CoP limits law 2's speed error obeys d/dt (sdot - sdot_c(s)) = -K_vs (sdot - sdot_c(s))."""
    return math.exp(-kvs * period) / alpha


@pytest.fixture(scope="module")
def law1_floquet():
    return floquet(load_config())


def test_law1_dominant_multiplier_equals_the_reduced_slope(law1_floquet):
    fl = law1_floquet
    assert fl.converged and fl.residual < 1e-9 and fl.method == "monodromy"
    assert fl.sdot_end == pytest.approx(fl.reduced_fixed_point, rel=1e-9)
    assert fl.dominant.real == pytest.approx(fl.reduced_slope, rel=1e-9)
    assert abs(fl.dominant.imag) == 0.0
    assert np.all(np.abs(fl.multipliers[1:]) < 1e-10)  # the tracking errors die within the step
    assert fl.multiplier_error[0] < 1e-7  # the accuracy estimate is reported, and small


@pytest.mark.parametrize("kvs", KVS)
def test_law2_full_order_slope_is_the_closed_form(kvs):
    """Within the multiplier's own accuracy estimate (its change from the monodromy at the asked
    tolerances, the reported one being at 10x tighter), which is what the user is shown: at K_vs = 20
    the multiplier is 1.2e-4 and the integrator's absolute error is about 1e-6 of it at rtol 1e-12.
    (With the estimate taken towards a 10x looser run instead, the error at 1e-12, 4.6e-11 on an AMD
    EPYC, came out above that estimate, 4.2e-11: the change towards a looser run is no bound.)"""
    problem = Problem.from_config(law2(kvs))
    fl = floquet(problem)
    assert fl.converged
    assert abs(fl.dominant.real - closed_form(kvs, fl.period, problem.alpha)) <= fl.multiplier_error[0]
    assert fl.multiplier_error[0] < 1e-5 * abs(fl.dominant)  # and the estimate is small


@pytest.mark.parametrize("kvs", KVS)
def test_law2_reduced_slope_is_the_closed_form_at_the_default_grid(kvs):
    problem = Problem.from_config(law2(kvs))
    r = analyse(problem)
    assert r.slope == pytest.approx(closed_form(kvs, r.step_duration, problem.alpha), rel=1e-8)


def test_kvs_is_pinned():
    """A K_vs scaled by 0.9 inside the law moves the slope by exp(0.1 K_vs T): 8.7 % at K_vs = 2."""
    r2 = analyse(law2(2.0))
    r18 = analyse(law2(1.8))
    assert r2.slope == pytest.approx(0.2199559, rel=1e-6)  # the value, from T = 0.4156157 s
    assert r18.slope / r2.slope == pytest.approx(math.exp(0.2 * r2.step_duration), rel=1e-6)


def test_multipliers_converge_with_the_tolerance_within_their_error_estimate(law1_floquet):
    """No difference step: the monodromy's only approximation is the integrator's tolerance, and each
    run's accuracy estimate bounds its distance to a much tighter run. The loose run is at 1e-10, where
    the integrator's error (3e-8 in the dominant multiplier) dominates: from 1e-11 down, the floor of
    ~1e-10 (Newton's residual 1e-9 on z*, round-off over the step) is reached and the distances no
    longer order with the tolerance (1e-11: 7e-11, 3e-12: 3e-10, 1e-12: 1.4e-10, 1e-13: 2e-12 from the
    reduced Delta)."""
    tight = floquet(load_config(), rtol=1e-13, atol=1e-13)
    loose = floquet(load_config(), rtol=1e-10, atol=1e-10)
    for fl in (loose, law1_floquet):
        assert np.all(np.abs(fl.multipliers[:3] - tight.multipliers[:3]) <= fl.multiplier_error[:3])
    assert abs(law1_floquet.dominant - tight.dominant) < abs(loose.dominant - tight.dominant)
    assert abs(law1_floquet.dominant - tight.dominant) < 1e-9 * abs(tight.dominant)


@pytest.mark.parametrize("sets,rtol", [(["control.law=2", "control.kvs=20"], 1e-11),
                                       (["control.law=2", "control.kvs=2", "control.epsilon=0.1"], 1e-11)])
def test_multiplier_error_estimate_covers_the_error(sets, rtol):
    """The dominant multiplier's distance from the monodromy's at 1e-14 is within its accuracy estimate
    (the larger change of DP over the two decades looser than the reported run, through the condition
    number). The first case is where one decade's change fell short, 0.94x the error; the second is the
    smallest margin of the two-decade estimate that tools/estimate_scan.py found, 2.6x."""
    problem = Problem.from_config(load_config(None, sets))
    fl = floquet(problem, rtol=rtol, atol=rtol)
    assert fl.converged
    ref = sorted_eig(monodromy(problem, fl.fixed_state, 1e-14, 1e-14)[0])[0][0]
    assert abs(fl.dominant - ref) <= fl.multiplier_error[0], (abs(fl.dominant - ref), fl.multiplier_error[0])


def test_finite_differences_are_a_cross_check_only(law1_floquet):
    """Law 1 is smooth where the cycle sits, so its differences agree; law 2's cross the heel-limit
    clamp and depend on their step (the reason for the monodromy)."""
    fd = floquet(load_config(), method="fd")
    assert fd.method == "fd"
    assert fd.dominant.real == pytest.approx(law1_floquet.dominant.real, rel=1e-4)
    with pytest.raises(ValueError, match="method"):
        floquet(load_config(), method="nope")


# ---- the plant error: a mass error is not an inertia error ---------------------------------------------------


def plant_terms(sets, q, dq):
    p = Problem.from_config(load_config(None, sets))
    return dynamics_terms(p.pp, q, dq)[:2], dynamics_terms(p.pc, q, dq)[:2], p


@pytest.mark.parametrize("link,index", [("thigh", (1, 3)), ("shank", (0, 4)), ("torso", (2,))])
def test_an_inertia_error_is_a_constant_rotational_term(link, index):
    """(1 + e) times a link's inertia about its joint adds e I_j t_j t_j^T to M (t_j the row of T
    giving the link's absolute angle), the same at every q, and leaves gravity unchanged."""
    rng = np.random.default_rng(1)
    sets = [f"plant_error.{link}.inertia=0.1"]
    diffs = []
    for _ in range(3):
        q = rng.uniform(-1, 1, 5) + np.array([0.1, 2.9, 0.7, 2.4, 0.4])
        (Mp, hp), (Mc, hc), p = plant_terms(sets, q, np.zeros(5))
        np.testing.assert_allclose(hp, hc, rtol=0, atol=1e-12)  # gravity: masses and centres unchanged
        diffs.append(Mp - Mc)
    expected = sum(0.1 * p.pc[P_INERTIA + j] * np.outer(T_MATRIX[j], T_MATRIX[j]) for j in index)
    for d in diffs:
        np.testing.assert_allclose(d, expected, rtol=0, atol=1e-12)
    assert np.max(np.abs(expected)) > 1e-3


@pytest.mark.parametrize("link", ["thigh", "shank", "torso"])
def test_a_mass_error_changes_gravity_and_depends_on_q(link):
    rng = np.random.default_rng(2)
    sets = [f"plant_error.{link}.mass=0.1"]
    diffs = []
    for _ in range(2):
        q = rng.uniform(-1, 1, 5) + np.array([0.1, 2.9, 0.7, 2.4, 0.4])
        (Mp, hp), (Mc, hc), _ = plant_terms(sets, q, np.zeros(5))
        assert np.max(np.abs(hp - hc)) > 1e-2  # gravity torques grow with the mass
        diffs.append(Mp - Mc)
    assert np.max(np.abs(diffs[1] - diffs[0])) > 1e-4  # the coupling terms m d l cos(b_j - b_k) move


# ---- the reduced model's convergence in the grid ------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("law", [1, 2])
def test_basin_and_slope_are_converged_at_the_default_grid(law):
    """The default grid (500 intervals) against 4000: law 1's basin edges to 1e-8 (conditions linear
    in zeta(0), refined continuously), the slope to 1e-9."""
    sets = [f"control.law={law}", "control.kvs=2"]
    fine = analyse(load_config(None, sets + ["analysis.grid=4000"]))
    default = analyse(load_config(None, sets))
    for name in ("basin_min", "basin_max"):
        assert getattr(default, name) == pytest.approx(getattr(fine, name), rel=1e-8), name
    assert default.slope == pytest.approx(fine.slope, rel=1e-9)
    assert default.fixed_point == pytest.approx(fine.fixed_point, rel=1e-10)


def test_newton_cycle_solves_an_affine_map_in_one_step_and_reports_a_failed_step():
    """The Newton loop both full-order analyses share (floquet and the toe roll's toe_floquet)."""
    from copwalk.analysis.floquet import newton_cycle

    rng = np.random.default_rng(3)
    A, b = 0.5 * rng.standard_normal((4, 4)), rng.standard_normal(4)
    calls = []

    def step(z):
        calls.append(z.copy())
        return "ok", A @ z + b, lambda: (A, "ok")

    z, converged, residual, iterations, status = newton_cycle(step, np.zeros(4), 1e-12, 5)
    assert converged and iterations == 1 and status == "ok" and residual <= 1e-12
    assert np.allclose(z, np.linalg.solve(np.eye(4) - A, b), atol=1e-13, rtol=0.0)
    z, converged, _, iterations, status = newton_cycle(lambda z: ("fell_back", None, None), np.zeros(4), 1e-12, 5)
    assert not converged and iterations == 0 and status == "fell_back"
    z, converged, _, _, status = newton_cycle(lambda z: ("ok", A @ z + b, lambda: (None, "no_dp")), np.zeros(4), 1e-12, 5)
    assert not converged and status == "no_dp"
