"""Small helpers shared by the plot modules: the stored configuration and the axis labels."""

from __future__ import annotations

import importlib
from functools import lru_cache

import numpy as np

# axis labels: quantity and unit (s is dimensionless)
S_LABEL = "path parameter $s$ (–)"
SDOT_LABEL = r"$\dot s$ (1/s)"
COP_LABEL = "CoP position $l$ (m)"
TIME_LABEL = "time $t$ (s)"
TRUNK_ANGLE_LABEL = r"trunk absolute angle $q_5-q_1-q_2+\pi$ (deg)"
TRUNK_RATE_LABEL = r"trunk absolute velocity (deg/s)"
TORQUE_LABEL = r"joint torque $\Gamma$ (N m)"
ERROR_LABEL = r"tracking error $q^d(s)-q$ (deg)"
RZ_LABEL = "normal reaction $R_z$ (N)"
FRICTION_LABEL = r"friction ratio $|R_x/R_z|$ (–)"


class lazy_module:  # noqa: N801 (reads like a module)
    """A module imported on first attribute access (plot modules name numerics without importing numba,
    so that listing the figure kinds stays instant)."""

    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr: str):
        return getattr(importlib.import_module(self._name), attr)


@lru_cache(maxsize=16)
def _config_from_yaml(text: str):
    import yaml

    from copwalk.config import config_from_dict

    return config_from_dict(yaml.safe_load(text))


def result_config(result):
    """The resolved :class:`copwalk.config.Config` a result was computed with (from its stored YAML)."""
    text = getattr(result, "config_yaml", "") or ""
    if not text:
        raise ValueError("the result carries no configuration (config_yaml is empty)")
    return _config_from_yaml(text)


def result_problem(result):
    """The :class:`copwalk.problem.Problem` of a result's stored configuration (cached by its hash)."""
    from copwalk.problem import Problem

    return Problem.from_config(result_config(result))


def foot_limits(result) -> tuple[float, float]:
    """(-l_min, l_max) in m: the heel and toe abscissae of the stance foot."""
    foot = result_config(result).robot.foot
    return -float(foot.heel), float(foot.toe)


def toe_roll_start(result) -> float | None:
    """s_r of the result's toe roll (path.toe_roll.start), None with the foot flat (or no stored config)."""
    try:
        toe = getattr(result_config(result).path, "toe_roll", None)
    except ValueError:
        return None
    return None if toe is None else float(toe.start)


def law_label(result) -> str:
    """'law 1' or 'law 2, K_vs = 20' for legends and titles: the law's name (its shown parameters from
    the result, else from its stored config)."""
    from copwalk.problem.laws import law_of

    law = law_of(int(result.law))
    values = result if all(hasattr(result, p.key) for p in law.shown) else result_config(result).control
    return law.name(values, tex=True)


def finite_rows(curve: np.ndarray) -> np.ndarray:
    """The rows of a recorded curve before the NaN padding."""
    curve = np.asarray(curve)
    if curve.size == 0:
        return curve
    return curve[np.isfinite(curve[:, 0])]
