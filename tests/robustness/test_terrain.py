"""Walks on rough ground: seeded heights, the impact on the terrain, every failure labelled."""

from __future__ import annotations

import numpy as np

from copwalk.analysis.simulate import simulate
from copwalk.analysis.terrain import draw_heights, rng_of
from copwalk.config import load_config
from copwalk.outcomes import Outcome


def test_sigma_zero_is_the_nominal_walk():
    nominal = simulate(load_config(), steps=3, record=False)
    flat = simulate(load_config(None, ["terrain.distribution=normal", "terrain.sigma=0", "terrain.seed=3"]), steps=3,
                    record=False)
    assert np.array_equal(nominal.steps.sdot_end, flat.steps.sdot_end) and not np.any(flat.ground)


def test_heights_are_seeded_stored_and_land_the_foot_there():
    cfg = load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.004", "terrain.seed=5"])
    sim = simulate(cfg, steps=4, record=False)
    h = draw_heights(cfg.terrain, 4, rng_of(cfg.terrain))
    assert np.array_equal(sim.ground, h) and sim.terrain_seed == 5
    n = sim.steps_completed
    # each stance ankle is the previous one raised by the foothold's height (1.4e-5 m of q^d(1) aside)
    rise = np.diff(sim.steps.ankle_z[: n + 1]) if n + 1 <= len(sim.steps) else np.diff(sim.steps.ankle_z)
    assert np.allclose(rise, h[: len(rise)], atol=2e-5)


def test_a_high_step_up_is_a_labelled_failure_with_where_and_when():
    """A 5 cm step up: the swing sole clears the step's edge and lands on it mid-step, with a landing
    impulse that would need the ground to pull (issue 12's phase rule called this a scuff)."""
    sim = simulate(load_config(None, ["terrain.distribution=table", "terrain.heights=[0.05]"]), steps=3, record=False)
    assert sim.outcome == Outcome.IMPOSSIBLE_IMPACT
    assert sim.outcome_step == 1 and sim.outcome_time > 0 and 0.1 < sim.outcome_s < 0.9
    assert sim.steps.impulse_z[0] <= 0.0
