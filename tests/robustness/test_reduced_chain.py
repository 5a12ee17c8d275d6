"""The reduced MFPT chain (mfpt.model=reduced, control.correction=bezier): its map equals the full-order
one-step map, the chain agrees with its own Monte Carlo walks, and it is refused where the reduced
model is not the full-order motion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.analysis import mfpt as M
from copwalk.cli import main
from copwalk.config import load_config
from copwalk.outcomes import Outcome
from copwalk.problem import Problem, ProblemError
from copwalk.problem.rough import RoughMap

BASE = ["terrain.distribution=normal", "control.correction=bezier"]


def _tight(*sets):
    return Problem.from_config(load_config(None, BASE + ["terrain.sigma=0.006", "sim.rtol=1e-12", "sim.atol=1e-12"]
                                           + list(sets)))


@pytest.mark.parametrize("law,kvs,mu", [(1, 20, None), (2, 2, None), (2, 20, None), (1, 20, 0.7), (2, 2, 1.0)])
def test_reduced_map_equals_the_full_order_one_step_map(law, kvs, mu):
    """P(sdot, h) of the tables against the full-order closed loop with the correction (no model error),
    integrated to 1e-12: equal to 1e-8, and the full-order tracking error at the section is zero to the
    integrator's tolerance (hybrid invariance); with and without the friction cone."""
    pr = _tight(f"control.law={law}", f"control.kvs={kvs}", *([f"terrain.friction={mu}"] if mu else []))
    R = RoughMap(pr)
    for sdot, h in ((1.8, -0.015), (2.3, -0.006), (2.3, 0.004), (2.8, 0.012), (2.3, 0.019)):
        code, sd, _ = R.transition(sdot, h)
        fcode, fsd, err = M.transition(pr, sdot, h)
        assert code == fcode == Outcome.COMPLETED
        assert abs(sd - fsd) < 1e-8, (sdot, h, sd, fsd)
        assert err < 1e-10
    # too fast: R_z reaches 0; law 2 holds the CoP at the toe there, so the full-order toe guard,
    # (l_max + tol) R_z - l R_z = tol R_z, vanishes with R_z: one failure labelled either way; with a
    # cone the slip guard mu R_z - |R_x| <= mu R_z reaches 0 first
    rc, fc = R.transition(5.0, 0.0)[0], M.transition(pr, 5.0, 0.0)[0]
    if mu:
        assert rc == fc == Outcome.SLIPPED
    else:
        assert rc == Outcome.TOOK_OFF and fc in ((Outcome.TOOK_OFF,) if law == 1 else (Outcome.TOOK_OFF,
                                                                                        Outcome.COP_OUTSIDE))


def _landing_edge(R, h_ok, h_bad, tol=1e-6):
    """The foothold height where the landing's verdict (h alone) changes, by bisection."""
    code_ok = R.landing(h_ok).code
    while h_bad - h_ok > tol:
        mid = 0.5 * (h_ok + h_bad)
        h_ok, h_bad = (mid, h_bad) if R.landing(mid).code == code_ok else (h_ok, mid)
    return h_ok, h_bad


@pytest.mark.parametrize("mu,edges", [(None, ((0.03, 0.05, Outcome.IMPOSSIBLE_IMPACT), (0.05, 0.06, Outcome.STUBBED))),
                                      (0.7, ((0.02, 0.03, Outcome.IMPOSSIBLE_IMPACT), (0.05, 0.06, Outcome.STUBBED))),
                                      (1.0, ((0.028, 0.035, Outcome.IMPOSSIBLE_IMPACT),))])
def test_step_up_limits_labelled_as_the_full_order(mu, edges):
    """Up a step, either side of the landing impulse's limit (I_z > 0, |I_x| <= mu I_z) and of the stub
    at the step's face: the reduced map's label is the full-order loop's (the edges are the reduced
    model's, found to 1e-6 m; the full-order is asked 2e-5 m either side)."""
    pr = _tight(*([f"terrain.friction={mu}"] if mu else []))
    R = RoughMap(pr)
    for lo, hi, beyond in edges:
        a, b = _landing_edge(R, lo, hi)
        for h in (a - 2e-5, b + 2e-5):
            rc, fc = R.transition(2.3, h)[0], M.transition(pr, 2.3, h)[0]
            assert rc == fc, (mu, h, rc, fc)
        assert R.transition(2.3, b + 2e-5)[0] == beyond != R.transition(2.3, a - 2e-5)[0]


@pytest.mark.parametrize("mu,sdot,h,code", [(0.3, 2.3, -0.02, Outcome.SLIPPED), (0.3, 2.3, -0.005, Outcome.IMPOSSIBLE_IMPACT),
                                             (0.5, 3.0, -0.028, Outcome.SLIPPED), (0.25, 4.0, 0.0, Outcome.SLIPPED)])
def test_a_small_cone_labelled_as_the_full_order(mu, sdot, h, code):
    """mu = 0.3: down a step the stance foot slips; a small step down lands outside the cone. mu = 0.5,
    sdot 3: the foot slips late in the step (s = 1.14), before a deep step's landing (s = 1.17).
    mu = 0.25, sdot 4: |R_x / R_z| peaks at 0.28 near s = 0.86 and is back inside the cone before the
    landing (s = 1), whose impulse leaves it: a slip before the landing, not an impossible impact."""
    pr = _tight(f"terrain.friction={mu}")
    assert RoughMap(pr).transition(sdot, h)[0] == M.transition(pr, sdot, h)[0] == code


def test_a_second_landing_before_the_section_is_a_scuff(monkeypatch):
    """The full-order loop lands the next step on level ground anywhere; a transition whose walk
    landed twice before the section ended short of it: a scuff, as the reduced map labels it."""
    pr = _tight()
    y = np.zeros(13)
    monkeypatch.setattr(M, "walk", lambda *a: (int(Outcome.COMPLETED), 2, 3, 0.0, y))
    assert M.transition(pr, 2.3, 0.0)[0] == Outcome.SCUFF
    monkeypatch.setattr(M, "walk", lambda *a: (int(Outcome.COMPLETED), 1, 2, 0.5, y))
    assert M.transition(pr, 2.3, 0.0)[0] == Outcome.COMPLETED


@pytest.mark.slow  # 15 s: every walk's height is new, each a corrected table
def test_reduced_chain_against_its_own_walks():
    """The chain's expected steps from the cycle inside the 95 % interval of 400 reduced walks, and the
    walks' first failing step that of the map applied step by step (not censored)."""
    cfg = load_config(None, BASE + ["terrain.sigma=0.015", "mfpt.model=reduced", "mfpt.bins=60", "mfpt.samples=8",
                                    "mfpt.mc_steps=400"])
    res = M.mfpt(cfg, monte_carlo_walks=400)
    mean, se, cens = res.monte_carlo_estimate()
    assert cens == 0 and 5 < res.start_expected_steps < 50
    assert abs(res.start_expected_steps - mean) < 1.96 * se, (res.start_expected_steps, mean, se)
    assert res.section_error == 0.0
    assert set(res.failure_modes()) <= {"scuff", "guard_missed", "took_off"}


def test_full_and_reduced_walks_share_the_heights():
    """A reduced walk and a full-order one of the same seed land on the same footholds: the same first
    failing step where the failure is the foothold's (a scuff)."""
    sets = BASE + ["terrain.sigma=0.015", "mfpt.mc_steps=60"]
    red, rcodes = M.monte_carlo(load_config(None, sets + ["mfpt.model=reduced"]), 6)
    full, fcodes = M.monte_carlo(load_config(None, sets), 6)
    assert np.array_equal(red, full) and np.array_equal(rcodes, fcodes)


def test_refused_without_the_correction():
    cfg = load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.006", "mfpt.model=reduced"])
    with pytest.raises(ProblemError, match="control.correction"):
        M.build_chain(cfg)
    with pytest.raises(ProblemError, match="control.correction"):
        M.monte_carlo(cfg, 2)
    runner = CliRunner()
    for sets in (["mfpt.model=reduced"], ["mfpt.model=reduced", "control.correction=bezier", "control.blend=0.6"]):
        args = ["mfpt", "--sigma", "0.006", "--no-save"] + [x for s in sets for x in ("--set", s)]
        result = runner.invoke(main, args)
        assert result.exit_code == 2
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("Error: ") and "Traceback" not in result.output
        assert ("control.correction" if len(sets) == 1 else "control.blend") in lines[0]


def test_unknown_model_is_an_error_not_the_full_order():
    import dataclasses

    cfg = load_config(None, BASE + ["terrain.sigma=0.006"])
    bad = dataclasses.replace(cfg, mfpt=dataclasses.replace(cfg.mfpt, model="other"))
    with pytest.raises(ValueError, match="unknown model"):
        M.one_step_map(bad, Problem.from_config(cfg))


@pytest.mark.parametrize("mu", [None, 0.7])
def test_reduced_chain_equals_the_full_order_chain_on_a_small_grid(mu):
    """The same chain code on either map: the same MFPT (to the full-order integrator's 1e-7), with the
    reduced one exactly on its path at the section, with and without the friction cone."""
    # the full-order integrator at 1e-10: at 1e-7 it steps over a graze of R_z (the take-off edge up a
    # step) that the reduced step's minimum of R_z finds
    sets = BASE + ["terrain.sigma=0.012", "mfpt.bins=10", "mfpt.samples=3", "sim.rtol=1e-10", "sim.atol=1e-10"]
    sets += [f"terrain.friction={mu}"] if mu else []
    red = M.build_chain(load_config(None, sets + ["mfpt.model=reduced"]))
    full = M.build_chain(load_config(None, sets))
    assert red.section_error == 0.0 < full.section_error < 1e-9
    assert 10 < red.mfpt < 100 and abs(red.mfpt / full.mfpt - 1.0) < 1e-6, (red.mfpt, full.mfpt)
    assert np.allclose(red.p_fall, full.p_fall, rtol=1e-6, atol=0)
    # the labels too, where a take-off cannot race law 1's CoP guard (R_z (l_max + tol - l^d) vanishes
    # with R_z: the full-order loop calls some of its take-offs cop_outside); in the cone it slips first
    if mu:
        assert red.failure_modes().keys() == full.failure_modes().keys() == {"guard_missed", "slipped",
                                                                             "impossible_impact"}
