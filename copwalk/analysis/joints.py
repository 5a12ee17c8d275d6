"""The joints' range against ``robot.joint_limits``, as every analysis reports it.

The reduced analysis reports the reference path's range (the joints are on q^d(s) there), exact from
the polynomial's critical points; the full-order simulation reports the recorded q's range. Both
name the joint of the largest violation of the limits, in degrees. With no limits set (the default:
the paper publishes none for its robot) the range is still reported, the check is not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as P

from copwalk.config.schema import JOINT_NAMES, JOINTS


def limits_of(robot) -> np.ndarray | None:
    """(5, 2) float64, deg: [lo, hi] of each joint from ``robot.joint_limits`` (-inf, +inf for a
    joint without), or None when the key is not set."""
    limits = getattr(robot, "joint_limits", None)
    if limits is None:
        return None
    out = np.tile([-np.inf, np.inf], (len(JOINTS), 1))
    for i, pair in enumerate(limits):
        if pair is not None:
            out[i] = np.asarray(pair, dtype=np.float64)
    return out


def path_range(coeffs: np.ndarray) -> np.ndarray:
    """(5, 2) deg: min and max of each joint's q^d(s) over s in [0, 1], exact: the polynomial
    (``coeffs[i, k]`` multiplies s**k, rad) at the ends and at the real roots of dq^d/ds inside."""
    c = np.real(np.asarray(coeffs))
    out = np.empty((c.shape[0], 2))
    for i, row in enumerate(c):
        roots = P.polyroots(P.polyder(row)) if np.any(row[1:]) else np.zeros(0)
        # a critical point is real up to the root finder's round-off; its value is what matters
        real = roots.real[(np.abs(roots.imag) <= 1e-9) & (roots.real > 0.0) & (roots.real < 1.0)]
        v = P.polyval(np.concatenate([[0.0, 1.0], real]), row)
        out[i] = np.degrees([v.min(), v.max()])
    return out


def recorded_range(q: np.ndarray) -> np.ndarray | None:
    """(5, 2) deg: min and max of each recorded joint angle (``q`` (n, 5), rad), None without rows."""
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[0] == 0:
        return None
    finite = np.where(np.isfinite(q), q, np.nan)
    return np.degrees(np.stack([np.nanmin(finite, axis=0), np.nanmax(finite, axis=0)], axis=1))


@dataclass(frozen=True)
class JointReport:
    """A joint range (deg; None: not available) against the limits (deg; None: none set)."""

    range: np.ndarray | None  # (5, 2) deg
    limits: np.ndarray | None  # (5, 2) deg, +-inf where a joint has none
    unavailable: str = "no time series recorded"  # why the range is None

    @property
    def violation(self) -> tuple[int, str, float, float] | None:
        """(joint index, "lower" | "upper", value, bound) in deg of the largest violation, or None."""
        if self.range is None or self.limits is None:
            return None
        below = self.limits[:, 0] - self.range[:, 0]
        above = self.range[:, 1] - self.limits[:, 1]
        excess = np.maximum(below, above)
        i = int(np.argmax(excess))
        if not excess[i] > 0.0:
            return None
        if above[i] >= below[i]:
            return i, "upper", float(self.range[i, 1]), float(self.limits[i, 1])
        return i, "lower", float(self.range[i, 0]), float(self.limits[i, 0])

    def text(self) -> str | None:
        """The report's line after its label ("joint limits"), or None with no limits set."""
        if self.limits is None:
            return None
        if self.range is None:
            return f"not available ({self.unavailable})"
        v = self.violation
        if v is None:
            return "within robot.joint_limits"
        i, side, value, bound = v
        return f"{JOINTS[i]} ({JOINT_NAMES[i]}) reaches {value:.4g} deg {'>' if side == 'upper' else '<'} {bound:g} deg"

    def summary(self) -> dict:
        """JSON: ``joint_range`` ([min, max] deg per joint q1..q5, or null) and ``joint_limits`` (null
        with no limits set; else ``within`` (null if not available) and the largest violation)."""
        rng = None if self.range is None else [[_num(lo), _num(hi)] for lo, hi in self.range]
        out: dict = {"joint_range": rng, "joint_limits": None}
        if self.limits is not None:
            v = self.violation
            check = {"within": None if self.range is None else v is None, "joint": None, "side": None,
                     "value": None, "bound": None, "excess": None}
            if v is not None:
                i, side, value, bound = v
                check.update(joint=JOINTS[i], side=side, value=value, bound=bound, excess=abs(value - bound))
            out["joint_limits"] = check
        return out


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None
