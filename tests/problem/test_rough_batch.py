"""The reduced map's batch (RoughMap.transitions) and its compiled landing (copwalk.core.rough_landing).

The batch is checked against the map's one-at-a-time transition, bit for bit, on a grid of (sdot, h) that
meets every outcome, in an order (heights shuffled, sdots close together and repeated) that a wrong
grouping or a stale per-sdot cache would get wrong. The compiled landing is checked against the
landing as it was written in Python before (kept here as the oracle): the guard's samples, its first
armed crossing and scipy's brentq, the touch-down, the impact and its impulse, the correction.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import status
from copwalk.core.footing import landing_at, touchdown_at
from copwalk.core.resets import impact_restart
from copwalk.problem import Problem
from copwalk.problem.roots import brentq
from copwalk.problem.rough import GUARD_XTOL, MISSED_S, RoughMap, corrected_coeffs
from copwalk.problem.rough_parts import section_steps

BASE = ["terrain.distribution=normal", "terrain.sigma=0.006", "control.correction=bezier", "control.kvs=20"]
SDOTS = [0.2, 0.5, 1.0, 1.8, 2.3, 2.3 + 1e-9, 2.6, 3.0, 5.0]
HEIGHTS = [-0.05, -0.03, -0.012, -0.006, -0.0, 0.0, 0.003, 0.01, 0.02, 0.03, 0.045, 0.06]


def _map(law, *sets, scuff_s=None):
    R = RoughMap(Problem.from_config(load_config(None, BASE + [f"control.law={law}", *sets])))
    if scuff_s is not None:  # the control vector's phase rule: a landing before it is a scuff
        R.ctrl[cl.K_SCUFF_S] = scuff_s
    return R


def _same(a, b):
    return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)


@pytest.mark.parametrize("law,sets,scuff_s,needed", [
    (1, (), None, {status.COMPLETED, status.FELL_BACK, status.TOOK_OFF, status.GUARD_MISSED,
                   status.IMPOSSIBLE_IMPACT, status.STUBBED}),
    # with the phase rule a step up lands early, a scuff (the rule comes before the impulse)
    (2, (), 0.97, {status.COMPLETED, status.TOOK_OFF, status.GUARD_MISSED, status.STUBBED, status.SCUFF}),
    (1, ("terrain.friction=0.7",), 0.97, {status.COMPLETED, status.FELL_BACK, status.SLIPPED, status.STUBBED,
                                          status.SCUFF}),
    (2, ("terrain.friction=0.7",), None, {status.COMPLETED, status.SLIPPED, status.IMPOSSIBLE_IMPACT,
                                          status.STUBBED})])
def test_transitions_are_transition_elementwise(law, sets, scuff_s, needed):
    rng = np.random.default_rng(law)
    S, H = (a.ravel() for a in np.meshgrid(SDOTS, HEIGHTS))
    perm = rng.permutation(S.shape[0])
    S, H = S[perm], H[perm]
    one_map = _map(law, *sets, scuff_s=scuff_s)
    # the one-at-a-time answers, sdot by sdot (the chain's order today), on a map of their own
    by_one = {}
    for sd in SDOTS:
        for h in HEIGHTS:
            by_one[sd, h] = one_map.transition(sd, h)
    R = _map(law, *sets, scuff_s=scuff_s)
    codes, nxt, errs = R.transitions(S, H)
    assert codes.dtype == np.int64 and nxt.dtype == errs.dtype == np.float64
    want = np.array([by_one[s, h] for s, h in zip(S.tolist(), H.tolist())])
    assert _same(codes, want[:, 0].astype(np.int64))
    assert _same(nxt, want[:, 1]) and _same(errs, want[:, 2])
    assert needed <= set(codes.tolist()), set(codes.tolist())
    # close sdots are different transitions (the per-sdot step is not shared between them)
    done = (codes == status.COMPLETED) & (np.abs(S - 2.3) < 1e-6)
    pairs = set(zip(S[done].tolist(), (H[done] + 0.0).tolist()))  # -0.0 and 0.0: one height
    assert len(set(nxt[done].tolist())) == len(pairs) > 2
    # again, the landings and the steps from the section now cached: the same
    assert all(_same(a, b) for a, b in zip(R.transitions(S, H), (codes, nxt, errs)))
    # a batch of one height, and an empty batch
    c1, x1, _ = R.transitions(np.array([2.3, 1.8, 2.3]), np.array([0.003, 0.003, 0.003]))
    assert _same(c1, [by_one[2.3, 0.003][0], by_one[1.8, 0.003][0], by_one[2.3, 0.003][0]])
    assert _same(x1, [by_one[2.3, 0.003][1], by_one[1.8, 0.003][1], by_one[2.3, 0.003][1]])
    assert all(a.shape == (0,) for a in R.transitions([], []))


@pytest.mark.parametrize("law", [1, 2])
def test_the_steps_from_the_section_made_together_are_each_ones(law):
    """Without a friction limit the map makes the new sdots' steps from the section in one batch (sdot at the
    intervals' ends, rough_parts.section_steps): each the recorded step's (code, intervals done, zeta at their ends)
    bit for bit, where it completes or takes off (past the section, at mid-step, the nominal step falls forward
    at any sdot)."""
    R = _map(law)
    sdots = np.linspace(0.05, 8.0, 80).tolist()
    codes = set()
    for sd, got in zip(sdots, section_steps(R, sdots)):
        want = R._section_step(sd)
        assert got[0] == want[0] and got[1] == want[1] and got[3] is want[3] is None, (sd, got[:2], want[:2])
        assert got[2].dtype == want[2].dtype and np.array_equal(got[2], want[2]), sd
        codes.add(got[0])
        if got[0] != status.COMPLETED:
            assert 0 <= got[1] < R.post.shape[0] // 3
    assert {status.COMPLETED, status.TOOK_OFF} <= codes, codes


def test_transitions_refuse_unequal_lengths():
    R = _map(1)
    with pytest.raises(ValueError, match="2 sdots for 1 heights"):
        R.transitions([2.3, 2.4], [0.0])


# ---- the landing as written in Python before it was compiled: the oracle -------------------------------
def _crossing(R, pieces):
    armed = False
    for coeffs, s, g, ground in pieces:
        for i in range(s.shape[0]):
            above = g[i] > 0.0
            if armed and not above:
                if i == 0 or g[i] == 0.0:
                    return float(s[i])
                return float(brentq(lambda x: R._guard(coeffs, np.array([x]), ground)[0], s[i - 1], s[i],
                                    xtol=GUARD_XTOL, rtol=4 * np.finfo(float).eps))
            armed = armed or above
    return None


def _python_landing(R, h):
    """(code, s*, ratio, code2, s_end2, corrected coefficients)."""
    c = R.coeffs
    s_star = _crossing(R, [(c, R.post_knots, R._guard(c, R.post_knots, h, soles=R.post_soles), h)])
    if s_star is None:
        return status.GUARD_MISSED, MISSED_S, math.nan, 0, math.nan, None
    code = int(touchdown_at(R._soles(c, [s_star])[0], R.ctrl, h))
    if code == status.IMPACT and s_star < R.ctrl[cl.K_SCUFF_S]:
        code = status.SCUFF
    if code != status.IMPACT:
        return code, s_star, math.nan, 0, math.nan, None
    q_m, d1_m, _ = R.problem.reference.point(s_star)
    x = np.zeros(cl.N_X)
    x[cl.X_Q : cl.X_Q + 5], x[cl.X_DQ : cl.X_DQ + 5], x[cl.X_S], x[cl.X_SD] = q_m, d1_m, s_star, 1.0
    x_plus, impulse, *_ = impact_restart(R.p, c, x, R.restart)
    code = int(landing_at(impulse, R.ctrl))
    if code != status.IMPACT:
        return code, s_star, math.nan, 0, math.nan, None
    ratio = float(x_plus[cl.X_SD])
    if not ratio > 0.0:
        return status.COMPLETED, s_star, ratio, status.FELL_BACK, 0.0, None
    cc = corrected_coeffs(c, x_plus[cl.X_Q : cl.X_Q + 5] - R.q_0, x_plus[cl.X_DQ : cl.X_DQ + 5] / ratio - R.d1_0,
                          R.s_c)
    pieces = [(cc, R.corr_knots, R._guard(cc, R.corr_knots, 0.0), 0.0)]
    if R.section > R.s_c:
        pieces.append((c, R.mid_heights[0], R.mid_heights[1] - R.ctrl[cl.K_IMPACT_H], 0.0))
    s_x = _crossing(R, pieces)
    code2, s_end2 = (status.SCUFF, s_x) if s_x is not None else (status.COMPLETED, R.section)
    return status.COMPLETED, s_star, ratio, code2, s_end2, cc


@pytest.mark.parametrize("law,sets,scuff_s,section", [(1, (), 0.97, None), (2, ("terrain.friction=0.7",), None, 0.6),
                                                      (1, ("terrain.friction=0.3",), None, None)])
def test_the_compiled_landing_is_the_python_one(law, sets, scuff_s, section):
    R = _map(law, *sets, scuff_s=scuff_s)
    if section is not None:
        R = RoughMap(R.problem, section=section)
    hs = np.concatenate([np.linspace(-0.06, 0.07, 47), [0.0, 0.5, -0.2]])
    seen = set()
    for h in hs:
        L = R._landing(float(h))
        code, s_star, ratio, code2, s_end2, cc = _python_landing(R, float(h))
        assert (L.code, L.code2) == (code, code2), h
        assert _same(L.s_land, s_star) and _same(L.ratio, ratio) and _same(L.s_end2, s_end2), h
        if cc is not None:
            assert _same(L.corr_coeffs, cc), h
            if L.affine is None:  # law 2's table from Chebyshev nodes (rough_cheb), or law 1's record and no table
                assert law == 2 and _same(L.corr, R.cheb.estimate(cc)[0]), h
                assert type(L.corr_path).__name__ == "ChebRows" and _same(L.corr_path.vals, R.cheb.estimate(cc)[2].vals)
            else:
                assert law == 1 and L.corr.shape[0] == 0 and _same(L.affine, R.affine.record(cc, s_end2))
        seen.add(code)
    # (with the phase rule a step up lands early: a scuff, the rule read before the impulse)
    want = {status.GUARD_MISSED, status.STUBBED} | ({status.SCUFF} if scuff_s else {status.IMPOSSIBLE_IMPACT})
    assert want | ({status.COMPLETED} if "terrain.friction=0.3" not in sets else set()) <= seen, seen
