"""The reduced rough-ground map P(sdot, h) with the post-impact correction (copwalk.problem.rough).

The map is checked against an independent computation: scipy's solve_ivp on the zero dynamics, with
sddot and R_z from the full-order closed loop's right-hand side at the state on the (corrected) path
(copwalk.core.closed_loop, not the zero-dynamics tables), the landing by scipy's brentq on the swing
foot's height, the correction built from its Bernstein form (not from rough.correction_coeffs).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.optimize
from scipy.special import comb

from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core.biped import swing_foot_height
from copwalk.core.impact import impact_report
from copwalk.core.laws import NATURAL
from copwalk.core.path import path_point
from copwalk.outcomes import Outcome
from copwalk.problem import Problem, ProblemError
from copwalk.problem.rough import RoughMap, correction_coeffs, corrected_coeffs

BASE = ["terrain.distribution=normal", "terrain.sigma=0.006", "control.correction=bezier"]


def _problem(*sets):
    return Problem.from_config(load_config(None, BASE + list(sets)))


def _bernstein_monomials(e0, e1, s_c):
    """q_c's monomial coefficients in s, fitted exactly through its Bernstein form at 5 points."""
    b = [e0, e0 + 0.25 * s_c * e1, 0 * e0, 0 * e0, 0 * e0]
    sig = np.linspace(0.0, 1.0, 5)
    vals = sum(np.outer(bk, comb(4, k) * sig ** k * (1 - sig) ** (4 - k)) for k, bk in enumerate(b))
    V = np.vander(sig * s_c, 5, increasing=True)
    return np.linalg.solve(V, vals.T).T


def test_correction_matches_state_and_blends_out_with_two_derivatives():
    rng = np.random.default_rng(3)
    e0, e1, s_c = rng.normal(size=5), rng.normal(size=5), 0.37
    c = correction_coeffs(e0, e1, s_c)
    q, d1, d2 = path_point(c, 0.0)
    np.testing.assert_allclose(q, e0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(d1, e1, rtol=0, atol=1e-13)
    for v in path_point(c, s_c):  # q_c, q_c', q_c'' vanish at s_c
        np.testing.assert_allclose(v, 0.0, rtol=0, atol=1e-11)
    assert np.max(np.abs(path_point(c, s_c)[2] - 0)) < 1e-11
    # q_c''' does not vanish at s_c (b_1 != 0): the table must break there
    np.testing.assert_allclose(c, _bernstein_monomials(e0, e1, s_c), rtol=1e-10, atol=1e-10)


def test_flat_ground_is_the_nominal_cycle():
    pr = _problem()
    R = RoughMap(pr)
    c0 = R.section_sdot(pr.cycle.fixed_point / pr.alpha)
    L = R.landing(0.0)
    assert L.code == Outcome.COMPLETED and abs(L.s_land - 1.0) < 1e-9
    code, sd, err = R.transition(c0, 0.0)
    assert code == Outcome.COMPLETED and err == 0.0
    assert abs(sd - c0) < 1e-9  # the cycle is P's fixed point on flat ground
    # the path is impact invariant: the correction on flat ground is round-off
    assert np.max(np.abs(L.corr_coeffs[:, : pr.reference.coeffs.shape[1]] - pr.reference.coeffs)) < 1e-6


def _sddot_rz(pr, coeffs, s, zeta):
    q, d1, _ = path_point(coeffs, s)
    x = np.zeros(cl.N_X)
    x[cl.X_Q : cl.X_Q + 5] = q
    x[cl.X_DQ : cl.X_DQ + 5] = d1 * math.sqrt(2.0 * zeta)
    x[cl.X_S] = s
    x[cl.X_SD] = math.sqrt(2.0 * zeta)
    _, aux, code = cl.closed_loop(x, pr.pc, pr.pc, np.ascontiguousarray(coeffs), pr.cop, pr.closed_loop_lp, pr.ctrl,
                                  NATURAL)
    assert code == 0
    return aux[cl.A_SDD], aux[cl.A_RZ]


def _ivp(pr, coeffs, a, b, zeta):
    sol = scipy.integrate.solve_ivp(lambda s, z: [_sddot_rz(pr, coeffs, s, z[0])[0]], (a, b), [zeta],
                                    method="DOP853", rtol=1e-13, atol=1e-13)
    assert sol.success
    return float(sol.y[0, -1])


def _independent(pr, sdot, h):
    """P(sdot, h) without the tables: solve_ivp over the nominal path to the landing, the impact, the
    correction (from its Bernstein form), solve_ivp over the corrected path to s_c, the nominal to
    the section."""
    cfg = pr.config
    sec, s_c = cfg.mfpt.section, cfg.control.blend
    c = np.ascontiguousarray(pr.reference.coeffs)
    imp = float(pr.reference.impact_height)
    g = lambda s: swing_foot_height(pr.pc, path_point(c, s)[0]) - imp - h  # noqa: E731
    s_star = scipy.optimize.brentq(g, 0.8, 1.19, xtol=1e-15)
    zeta = _ivp(pr, c, sec, s_star, 0.5 * sdot ** 2)
    q, d1, _ = path_point(c, s_star)
    q_p, dq_p, *_ = impact_report(pr.pc, q, d1 * math.sqrt(2.0 * zeta))
    q0, d10, _ = path_point(c, 0.0)
    sd_p = float(d10 @ dq_p / (d10 @ d10))  # sim.restart = projection
    qc = np.zeros((5, max(c.shape[1], 5)))
    qc[:, : c.shape[1]] += c
    qc[:, :5] += _bernstein_monomials(q_p - q0, dq_p / sd_p - d10, s_c)
    zeta = _ivp(pr, qc, 0.0, s_c, 0.5 * sd_p ** 2)
    if sec > s_c:
        zeta = _ivp(pr, c, s_c, sec, zeta)
    return math.sqrt(2.0 * zeta)


@pytest.mark.parametrize("law", [1, 2])
def test_reduced_map_equals_solve_ivp(law):
    pr = _problem(f"control.law={law}", "control.kvs=2")
    R = RoughMap(pr)
    for sdot, h in ((2.3, -0.006), (2.0, 0.004), (2.6, -0.015), (2.3, 0.012)):
        code, sd, _ = R.transition(sdot, h)
        assert code == Outcome.COMPLETED
        ref = _independent(pr, sdot, h)
        assert abs(sd - ref) < 1e-8, (sdot, h, sd, ref)


def test_section_after_the_blend():
    """s_c < section: the nominal stretch [s_c, section] after the corrected one."""
    pr = _problem("control.blend=0.3")
    R = RoughMap(pr)
    code, sd, _ = R.transition(2.3, -0.006)
    assert code == Outcome.COMPLETED
    assert abs(sd - _independent(pr, 2.3, -0.006)) < 1e-8


def test_outcomes():
    """The labels of the merged plant's contact rules (the full-order comparison: tests/robustness)."""
    pr = _problem()
    R = RoughMap(pr)
    assert R.transition(2.3, 0.045)[0] == Outcome.IMPOSSIBLE_IMPACT  # lands on the step with I_z <= 0
    assert R.transition(2.3, 0.06)[0] == Outcome.STUBBED  # the toe meets the step's face
    assert R.landing(0.06).s_land < R.landing(0.045).s_land < 0.9
    assert R.transition(2.3, 0.5)[0] == Outcome.STUBBED  # a wall: the face, not a landing
    assert R.transition(2.3, -0.05)[0] == Outcome.GUARD_MISSED  # the foot is still above it at s = 1.2
    code, sd, _ = R.transition(5.0, 0.0)  # too fast: the ground would have to pull
    assert code == Outcome.TOOK_OFF and math.isnan(sd)
    # with a friction limit the same take-off leaves the cone first, and a step too small for the cone
    # is an impossible impact
    Rf = RoughMap(_problem("terrain.friction=0.7"))
    assert Rf.transition(5.0, 0.0)[0] == Outcome.SLIPPED
    assert Rf.transition(2.3, 0.03)[0] == Outcome.IMPOSSIBLE_IMPACT and R.transition(2.3, 0.03)[0] != Outcome.IMPOSSIBLE_IMPACT
    assert Rf.transition(2.3, 0.004) == R.transition(2.3, 0.004)  # inside the cone: the same map, bit for bit


def test_refused_without_the_correction_or_with_a_late_blend():
    with pytest.raises(ProblemError, match="control.correction=bezier"):
        RoughMap(Problem.from_config(load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.006"])))
    with pytest.raises(ProblemError, match="control.blend"):
        RoughMap(_problem("control.blend=0.7"))
    with pytest.raises(ProblemError, match="path.toe_roll.*mfpt.model=reduced"):  # the plant's guards have no toe roll
        RoughMap(_problem("path.toe_roll={start: 0.8, angle: 10}"))


def test_corrected_coeffs_pad_a_low_degree_path():
    c = np.arange(15.0).reshape(5, 3)
    out = corrected_coeffs(c, np.zeros(5), np.zeros(5), 0.5)
    assert out.shape == (5, 5) and np.array_equal(out[:, :3], c) and not out[:, 3:].any()


def test_guard_is_armed_across_pieces_and_a_second_step_scuff_ends_the_transition(monkeypatch):
    pr = _problem()
    R = RoughMap(pr)
    c = R.coeffs
    whole = R._guard_crossing([R._piece(c, 0.0, 1.2, 0.0)])
    split = R._guard_crossing([R._piece(c, 0.0, 0.6, 0.0), R._piece(c, 0.6, 1.2, 0.0)])
    assert abs(whole - 1.0) < 1e-9 and abs(split - whole) < 1e-14
    # level ground: the contact guard from the swing heights alone is the sole's, bit for bit
    s = R.post_knots
    assert np.array_equal(R._guard(c, s, 0.0), R._guard(c, s, 0.0, soles=R._soles(c, s)))
    # a guard never above 0 is never armed: no crossing; a wall ahead is met at its face
    assert R._guard_crossing([(c, s, -np.ones(s.shape[0]), 0.0)]) is None
    wall = R._guard_crossing([R._piece(c, 0.0, 1.2, 0.5)])
    assert wall < 0.9 and R.landing(0.5).code == Outcome.STUBBED
    # armed on the first piece, below on the second's first sample: the crossing is there
    assert R._guard_crossing([R._piece(c, 0.0, 0.6, 0.0), R._piece(c, 1.05, 1.2, 0.0)]) == 1.05
    # the swing foot meeting the next foothold before the section (after the impact) is a scuff there: a
    # nominal stretch after s_c whose swing heights are all below the ground is met at its first knot
    R = RoughMap(pr, section=0.6)
    assert R.section > R.s_c and R.landing(-0.004).code2 == Outcome.COMPLETED
    monkeypatch.setattr(R, "_mid_g", R._mid_g - 1.0)
    L = R._landing(-0.004)
    assert L.code2 == Outcome.SCUFF and L.s_end2 == R._mid_s[0] == R.s_c and L.mid is None
    R.cache[-0.004] = L
    assert R.transition(2.3, -0.004)[0] == Outcome.SCUFF
    # ... and one on the corrected stretch ends the transition there too
    R.cache[-0.004] = L._replace(s_end2=0.3, corr=R._table(L.corr_coeffs, 0.0, 0.3)[1])
    assert R.transition(2.3, -0.004)[0] == Outcome.SCUFF


def test_the_cone_reads_the_guards_in_the_full_order_loops_order():
    """A step that starts with R_z <= 0 took off (the full-order loop reads that guard before the slip
    guard); elsewhere a take-off is a slip (mu R_z - |R_x| <= mu R_z reaches 0 first), and so is a row
    outside the cone."""
    R = RoughMap(_problem("terrain.friction=0.7"))
    rec = np.full((6, 10), np.nan)
    rec[:3, 4] = [-1.0, 1.0, 2.0]  # RC_RZ
    rec[:3, 5] = 0.0  # RC_RX
    assert R._slip(rec, Outcome.TOOK_OFF, True) == Outcome.TOOK_OFF
    assert R._slip(rec, Outcome.TOOK_OFF, False) == Outcome.SLIPPED
    rec[0, 4] = 1.0
    assert R._slip(rec, Outcome.TOOK_OFF, True) == Outcome.SLIPPED
    assert R._slip(rec, Outcome.COMPLETED, True) == Outcome.COMPLETED
    rec[2, 5] = -1.5  # |R_x| > 0.7 R_z at the third row
    assert R._slip(rec, Outcome.COMPLETED, True) == Outcome.SLIPPED
    assert R._slip(rec, Outcome.FELL_BACK, False) == Outcome.SLIPPED
    assert R._first_slip(rec) == 2  # the step from the section: its first row outside
    rec[0, 4] = -1.0
    assert R._first_slip(rec) is None  # ... unless it starts with R_z <= 0 (took off)



@pytest.mark.parametrize("ground", [0.0, 0.004, -0.003])
def test_the_landing_roots_objective_is_the_guard_bit_for_bit(ground):
    """Brent's objective (:meth:`RoughMap._guard_at`, one s in the map's scratch) is :meth:`RoughMap._guard`
    at that s, bit for bit, on the nominal and on a corrected path: the root, and so the map, are the
    guard's own."""
    R = RoughMap(_problem())
    cc = R.landing(-0.002).corr_coeffs
    assert not np.array_equal(cc, R.coeffs)
    for coeffs in (R.coeffs, cc):
        s = np.linspace(0.05, 1.15, 23)
        whole = R._guard(coeffs, s, ground)
        one = [R._guard_at(coeffs, float(x), ground) for x in s]
        assert np.array_equal(whole, one)
        assert np.ptp(whole) > 0.01  # a guard that moves: the points are not all the same value


def test_table_points_and_correction_are_the_stacked_and_outer_forms():
    """The per-height shortcuts (rough._points, correction_coeffs) are the textbook expressions, bit for bit."""
    from copwalk.problem.rough import _points

    knots = np.array([0.0, 0.002, 0.0035, 0.006, 0.5])
    a, b = knots[:-1], knots[1:]
    assert np.array_equal(_points(knots), np.stack([a, 0.5 * (a + b), b], axis=1).ravel())
    rng = np.random.default_rng(7)
    e0, e1, s_c = rng.normal(size=5), rng.normal(size=5), 0.43
    B0 = np.array([1.0, -4.0, 6.0, -4.0, 1.0])
    B1 = np.array([0.0, 4.0, -12.0, 12.0, -4.0])
    outer = (np.outer(e0, B0) + np.outer(e0 + 0.25 * s_c * e1, B1)) / s_c ** np.arange(5)
    assert np.array_equal(correction_coeffs(e0, e1, s_c), outer)
