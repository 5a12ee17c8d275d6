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


@pytest.mark.parametrize("law,kvs", [(1, 20), (2, 2), (2, 20)])
def test_reduced_map_equals_the_full_order_one_step_map(law, kvs):
    """P(sdot, h) of the tables against the full-order closed loop with the correction (no model error),
    integrated to 1e-12: equal to 1e-8, and the full-order tracking error at the section is zero to the
    integrator's tolerance (hybrid invariance)."""
    cfg = load_config(None, BASE + ["terrain.sigma=0.006", f"control.law={law}", f"control.kvs={kvs}",
                                    "sim.rtol=1e-12", "sim.atol=1e-12"])
    pr = Problem.from_config(cfg)
    R = RoughMap(pr)
    for sdot, h in ((1.8, -0.015), (2.3, -0.006), (2.3, 0.004), (2.8, 0.012), (2.3, 0.019)):
        code, sd, _ = R.transition(sdot, h)
        fcode, fsd, err = M.transition(pr, sdot, h)
        assert code == fcode == Outcome.COMPLETED
        assert abs(sd - fsd) < 1e-8, (sdot, h, sd, fsd)
        assert err < 1e-10
    assert R.transition(2.3, 0.03)[0] == M.transition(pr, 2.3, 0.03)[0] == Outcome.SCUFF
    # too fast: R_z reaches 0; law 2 holds the CoP at the toe there, so the full-order toe guard,
    # (l_max + tol) R_z - l R_z = tol R_z, vanishes with R_z: one failure labelled either way
    rc, fc = R.transition(5.0, 0.0)[0], M.transition(pr, 5.0, 0.0)[0]
    assert rc == Outcome.TOOK_OFF and fc in ((Outcome.TOOK_OFF,) if law == 1 else (Outcome.TOOK_OFF, Outcome.COP_OUTSIDE))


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


def test_reduced_chain_equals_the_full_order_chain_on_a_small_grid():
    """The same chain code on either map: the same MFPT (to the full-order integrator's 1e-7), with the
    reduced one exactly on its path at the section."""
    sets = BASE + ["terrain.sigma=0.012", "mfpt.bins=10", "mfpt.samples=3"]
    red = M.build_chain(load_config(None, sets + ["mfpt.model=reduced"]))
    full = M.build_chain(load_config(None, sets))
    assert red.section_error == 0.0 < full.section_error < 1e-9
    assert 10 < red.mfpt < 30 and abs(red.mfpt / full.mfpt - 1.0) < 1e-6, (red.mfpt, full.mfpt)
    assert np.allclose(red.p_fall, full.p_fall, rtol=1e-6, atol=0)
