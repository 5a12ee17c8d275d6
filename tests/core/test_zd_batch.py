"""The zero dynamics' batch entry (copwalk.core.zd_laws.step_batch, its interval-by-interval loop
copwalk.core.zd_batch._lockstep) against the step itself (integrate_step, one zeta(0) at a time):
every transition's (code, s_event, zeta(1), duration) the same bit for bit, on the tables the batch is
given: a whole step of laws 1 and 2, law 2 on a toe-roll table (its phased step), law 2's corrected
stretch of the rough-ground map (its rows from Chebyshev nodes, copwalk.problem.rough_cheb), and the
test-only law 3 of tests/law3.py (a law registered outside copwalk.core)."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.core import zd_laws
from copwalk.core import zero_dynamics as zd
from copwalk.outcomes import Outcome
from copwalk.problem import Problem
from copwalk.problem.rough import RoughMap
from tests import law3

# sdot(0) in units of the cycle's: none, standing still, slow enough to fall back, the basin, fast enough to
# take off; and zeta(0) <= 0 (a batch's first check)
SPEEDS = np.concatenate([np.linspace(0.02, 2.6, 90), [1.0]])


def _zetas(sd_cycle: float) -> np.ndarray:
    return np.concatenate([0.5 * (SPEEDS * sd_cycle) ** 2, [0.0, -0.3]])


def _same(table, lp, l_min, l_max, p, coeffs, cop, z0) -> np.ndarray:
    """Asserts the batch equals the step elementwise, and its sdots at the intervals' ends (``ends``) the recorded
    step's; returns the batch's codes."""
    codes, s_ev, z1, dur = zd_laws.step_batch(table, lp, z0, l_min, l_max, p, coeffs, cop)
    again = zd_laws.step_batch(table, lp, z0, l_min, l_max, p, coeffs, cop, ends=True)
    assert all(np.array_equal(a, b, equal_nan=True) for a, b in zip(again[:4], (codes, s_ev, z1, dur)))
    ends = again[4]
    assert ends.shape == (z0.shape[0], table.shape[0] // 3)
    for k, z in enumerate(z0.tolist()):
        want = zd_laws.run_step(table, lp, z, l_min, l_max, False, p, coeffs, cop)[:4]
        got = (codes[k], s_ev[k], z1[k], dur[k])
        assert got[0] == want[0], (k, z, got, want)
        assert np.array_equal(np.array(got[1:]), np.array(want[1:], dtype=float), equal_nan=True), (k, z, got, want)
        rec = zd_laws.run_step(table, lp, z, l_min, l_max, True, p, coeffs, cop)[9]
        assert np.array_equal(ends[k], rec[2::3, zd.RC_SDOT], equal_nan=True), (k, z)
    return codes


def _switches(zdyn, z0) -> int:
    """How many of the steps from ``z0`` hold law 2's CoP at a foot limit somewhere (its switches of branch,
    located inside intervals by sub-steps)."""
    n = 0
    for z in z0[z0 > 0]:
        rec = zd_laws.run_step(zdyn.table, zdyn.lp, z, zdyn.l_min, zdyn.l_max, True, zdyn.p, zdyn.reference.coeffs,
                               zdyn.cop)[9]
        cop = rec[:, zd.RC_COP]
        cop = cop[np.isfinite(cop)]
        n += bool(np.any(np.isclose(cop, -zdyn.l_min, rtol=0, atol=1e-12) | np.isclose(cop, zdyn.l_max, rtol=0,
                                                                                         atol=1e-12)))
    return n


@pytest.mark.parametrize("sets", [["control.law=1"], ["control.law=2", "control.kvs=20"],
                                  ["control.law=2", "control.kvs=2"]])
def test_the_batch_is_the_step_elementwise(sets):
    pr = Problem.from_config(load_config(None, sets))
    zdyn = pr.zero_dynamics()
    z0 = _zetas(pr.cycle.fixed_point / pr.alpha)
    codes = _same(zdyn.table, zdyn.lp, zdyn.l_min, zdyn.l_max, zdyn.p, zdyn.reference.coeffs, zdyn.cop, z0)
    # every way a batch's transition ends, met
    assert {Outcome.COMPLETED, Outcome.FELL_BACK, Outcome.TOOK_OFF} <= set(codes.tolist())
    if "control.law=2" in sets:
        assert _switches(zdyn, z0) > 0


def test_the_batch_is_the_step_on_a_toe_roll_table():
    pr = Problem.from_config(load_config("configs/toe-roll.yaml"))
    zdyn = pr.zero_dynamics()
    assert zd_laws.phased_table(zdyn.p)
    z0 = _zetas(pr.cycle.fixed_point / pr.alpha)
    codes = _same(zdyn.table, zdyn.lp, zdyn.l_min, zdyn.l_max, zdyn.p, zdyn.reference.coeffs, zdyn.cop, z0)
    assert {Outcome.COMPLETED, Outcome.FELL_BACK} <= set(codes.tolist())


def test_the_batch_is_the_step_on_a_corrected_stretch():
    """Law 2's corrected stretch after a step up and a step down: the batch on the interpolated table, its rows
    between table points from the same interpolant (what RoughMap's groups give it)."""
    cfg = load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.006", "control.correction=bezier",
                             "control.law=2", "control.kvs=20"])
    pr = Problem.from_config(cfg)
    rm = RoughMap(pr)
    z0 = _zetas(pr.cycle.fixed_point / pr.alpha)
    for h in (-0.006, 0.008):
        L = rm.landing(h)
        assert L.code == Outcome.COMPLETED and L.corr_path is not None  # the interpolated table, its rows
        codes = _same(L.corr, rm.lp, rm.l_min, rm.l_max, rm.p, L.corr_path, rm.cop, z0)
        assert Outcome.COMPLETED in codes and Outcome.FELL_BACK in codes


@pytest.mark.slow  # law 3's step compiles under its own key (closures are not cached: ~1 min cold)
def test_the_batch_is_the_step_for_a_law_registered_outside_core():
    with law3.registered():
        pr = Problem.from_config(load_config(None, [f"control.law={law3.LAW_SERVO}", *law3.EXAMPLE]))
        zdyn = pr.zero_dynamics()
        z0 = _zetas(pr.cycle.fixed_point / pr.alpha)
        codes = _same(zdyn.table, zdyn.lp, zdyn.l_min, zdyn.l_max, zdyn.p, zdyn.reference.coeffs, zdyn.cop, z0)
        assert Outcome.COMPLETED in codes
