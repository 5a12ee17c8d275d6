"""Rough ground: the height of each foothold above the previous one, drawn i.i.d. from the
``terrain`` section (:class:`copwalk.config.schema.TerrainConfig`).

The hybrid integrator (:mod:`copwalk.core.hybrid`) takes ``ground[k]``, the height of step k's landing
above its stance sole: the impact guard is the swing foot reaching the impact surface raised by it, and
the impact (12) is applied where the foot lands (the next stance ankle is that much higher). The ground
between the two footholds is not modelled: the swing foot only meets the landing surface, and before
s = 0.9 a touch-down on it is a scuff (a 5 cm step up: at s = 0.69); a step up higher than the swing
foot ever rises is never armed and ends as ``guard_missed``.

Heights are drawn with ``numpy.random.default_rng(seed)`` so that a result stores its seed and
reproduces; ``slope`` (deg) adds tan(slope) x the nominal step length to every height.
"""

from __future__ import annotations

import math

import numpy as np

from copwalk.config.schema import TerrainConfig


def rng_of(terrain: TerrainConfig, stream: int = 0) -> np.random.Generator:
    """The generator of ``terrain.seed``; ``stream`` > 0 gives independent streams (one per walk or bin)."""
    return np.random.default_rng([terrain.seed, stream]) if stream else np.random.default_rng(terrain.seed)


def draw_heights(terrain: TerrainConfig, n: int, rng: np.random.Generator, step_length: float = 0.0) -> np.ndarray:
    """n i.i.d. heights (m) of ``terrain`` (plus the slope's rise per step of ``step_length``)."""
    kind = terrain.distribution
    if kind == "flat" or (kind in ("normal", "uniform") and terrain.sigma == 0.0):
        h = np.zeros(n)
    elif kind == "normal":
        h = rng.normal(0.0, terrain.sigma, n)
    elif kind == "uniform":
        h = rng.uniform(-terrain.sigma, terrain.sigma, n)
    elif kind == "table":
        h = rng.choice(np.asarray(terrain.heights, dtype=np.float64), n)
    else:  # pragma: no cover (validated)
        raise ValueError(kind)
    if terrain.slope:
        h = h + math.tan(math.radians(terrain.slope)) * step_length
    return np.ascontiguousarray(h, dtype=np.float64)


def is_flat(terrain: TerrainConfig) -> bool:
    return terrain.slope == 0.0 and (terrain.distribution == "flat" or
                                     (terrain.distribution in ("normal", "uniform") and terrain.sigma == 0.0) or
                                     (terrain.distribution == "table" and not any(terrain.heights)))


def describe(terrain: TerrainConfig) -> str:
    kind = terrain.distribution
    text = {"flat": "flat ground", "normal": f"heights N(0, {terrain.sigma:g}^2) m",
            "uniform": f"heights U(-{terrain.sigma:g}, {terrain.sigma:g}) m",
            "table": f"heights from a table of {len(terrain.heights)}"}[kind]
    if terrain.slope:
        text += f", slope {terrain.slope:g} deg"
    return text if kind == "flat" and not terrain.slope else f"{text} (seed {terrain.seed})"


def terrain_heights(problem, n: int) -> np.ndarray:
    """Each step's landing height from ``problem``'s config ``terrain`` (zeros on flat ground): what
    `copwalk simulate` walks on (copwalk.analysis.simulate, copwalk.analysis.toe_run)."""
    terrain = problem.config.terrain
    if is_flat(terrain):
        return np.zeros(n)
    return draw_heights(terrain, n, rng_of(terrain), float(np.real(problem.reference.step_length)))
