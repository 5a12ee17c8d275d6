"""Reference path q^d(s) (Sect. 3.1, 5.1, eq. 15) and CoP profiles l^d(s), with their admissibility.

The joint path is one 4th-order polynomial per joint through q^d(0) = E q^d(1), q^d(0.5), q^d(1),
with dq^d(1)/ds given and dq^d(0)/ds = E Delta(q^d(1)) dq^d(1)/ds alpha (eq. 15), so that a perfectly
tracked step lands on the path again with sdot_{k+1}(0) = sdot_k(1) / alpha.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from copwalk.core import biped as core
from copwalk.core.path import path_point
from copwalk.model import Biped

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config, CopConfig


class PathError(ValueError):
    """The reference path or CoP profile is physically inadmissible."""

    def __init__(self, key: str, problem: str):
        super().__init__(f"{key}: {problem}")
        self.key = key
        self.problem = problem


@dataclass(frozen=True)
class CopProfile:
    """l^d(s): ``linear`` (start, end), ``piecewise_constant`` (breakpoints, values) or ``table``."""

    kind: str
    s: np.ndarray  # knots in [0, 1]
    l: np.ndarray  # values (piecewise constant: len(s) + 1 values between 0, knots, 1)

    @classmethod
    def from_config(cls, cop: "CopConfig") -> "CopProfile":
        if cop.profile == "linear":
            return cls("linear", np.array([0.0, 1.0]), np.array([cop.start, cop.end], dtype=float))
        if cop.profile == "piecewise_constant":
            return cls("piecewise_constant", np.array(cop.breakpoints, float), np.array(cop.values, float))
        if cop.profile == "table":
            return cls("table", np.array(cop.s, float), np.array(cop.l, float))
        raise PathError("cop.profile", f"unknown profile {cop.profile!r}")

    @property
    def jumps(self) -> np.ndarray:
        """Interior s where l^d is discontinuous (grid boundaries are put there)."""
        return self.s if self.kind == "piecewise_constant" else np.zeros(0)

    def __call__(self, s, side: str = "right") -> np.ndarray:
        """l^d(s); at a jump, ``side`` picks the limit from the right or the left."""
        s = np.asarray(s, dtype=float)
        if self.kind == "piecewise_constant":
            idx = np.searchsorted(self.s, s, side="right" if side == "right" else "left")
            return self.l[idx]
        return np.interp(s, self.s, self.l)


@dataclass(frozen=True)
class ReferencePath:
    """q^d(s) as polynomial coefficients, with the profile l^d(s) and the path's key quantities."""

    coeffs: np.ndarray  # (5, 5): coeffs[i, k] multiplies s**k
    alpha: float
    cop: CopProfile
    step_length: float  # horizontal distance from the stance ankle to the landing ankle at q^d(1), m
    impact_height: float  # swing-ankle height at q^d(1): the impact surface of the full model, m
    min_clearance: float  # minimum swing-foot height above the impact surface on [0.1, 0.9], m
    liftoff_s: float  # first s where the swing foot rises above the impact surface
    impulse_direction: np.ndarray = field(repr=False)  # I_R2 for dq- = dq^d(1)/ds (sdot = 1), N s

    def point(self, s: float):
        """(q^d(s), dq^d/ds, d2q^d/ds2)."""
        return path_point(self.coeffs, float(s))

    def q(self, s) -> np.ndarray:
        """q^d at one s or at an array of s (shape (..., 5))."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        powers = s[:, None] ** np.arange(self.coeffs.shape[1])
        return powers @ self.coeffs.T

    def grid(self, intervals: int) -> tuple[np.ndarray, np.ndarray]:
        """Stage points of an RK4 grid in s (3 per interval) and l^d at them.

        The grid is uniform with the jumps of l^d added as interval boundaries; the start of an
        interval takes the limit of l^d from the right, the end from the left.
        """
        knots = np.unique(np.concatenate([np.linspace(0.0, 1.0, intervals + 1), self.cop.jumps]))
        knots = knots[np.concatenate([[True], np.diff(knots) > 1e-12])]
        a, b = knots[:-1], knots[1:]
        s_points = np.stack([a, 0.5 * (a + b), b], axis=1).ravel()
        l_points = np.stack([self.cop(a, "right"), self.cop(0.5 * (a + b)), self.cop(b, "left")], axis=1)
        return s_points, l_points.ravel()


def path_coefficients(biped: Biped, q_end, dq_end, q_mid, alpha: float) -> np.ndarray:
    """Coefficients of the five 4th-order polynomials of Sect. 5.1."""
    q_end = np.asarray(q_end, float)
    dq_end = np.asarray(dq_end, float)
    q_start = core.relabel(q_end)
    dq_start = core.relabel(biped.impact_matrix(q_end) @ dq_end) * alpha  # eq. (15)
    # rows: q(0), q'(0), q(0.5), q(1), q'(1) in terms of c0..c4
    A = np.array(
        [
            [1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 0.5, 0.25, 0.125, 0.0625],
            [1.0, 1.0, 1.0, 1.0, 1.0],
            [0.0, 1.0, 2.0, 3.0, 4.0],
        ]
    )
    rhs = np.stack([q_start, dq_start, np.asarray(q_mid, float), q_end, dq_end])
    return np.ascontiguousarray(np.linalg.solve(A, rhs).T)


def build_reference(config: "Config", biped: Biped | None = None, check: bool = True) -> ReferencePath:
    """The reference path of ``config`` on the controller's model; checks admissibility if ``check``."""
    biped = biped or Biped.from_config(config)
    path = config.path
    q_end, dq_end = path.q_end_rad, path.dq_end_rad
    coeffs = path_coefficients(biped, q_end, dq_end, path.q_mid_rad, path.alpha)
    impact_height = biped.swing_foot_height(q_end)
    s = np.linspace(0.0, 1.0, 2001)
    heights = np.array([core.swing_foot_height(biped.params, qq) for qq in _rows(coeffs, s)])
    above = heights > impact_height
    liftoff = float(s[np.argmax(above)]) if above.any() else 1.0
    inner = (s >= 0.1) & (s <= 0.9)
    min_clearance = float((heights[inner] - impact_height).min())
    result = impact_solve_unit(biped, q_end, dq_end)
    ref = ReferencePath(
        coeffs=coeffs,
        alpha=float(path.alpha),
        cop=CopProfile.from_config(config.cop),
        step_length=float(biped.joint_positions(q_end)[5, 0]),
        impact_height=float(impact_height),
        min_clearance=min_clearance,
        liftoff_s=liftoff,
        impulse_direction=result[0],
    )
    if check:
        check_reference(ref, biped, heights, s, result)
    return ref


def _rows(coeffs: np.ndarray, s: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray((s[:, None] ** np.arange(coeffs.shape[1])) @ coeffs.T)


def impact_solve_unit(biped: Biped, q_end, dq_end):
    """Impulse and old-stance-ankle velocity of a perfectly tracked impact at sdot = 1."""
    _, impulse, v_old = core.impact_solve(biped.params, np.asarray(q_end, float), np.asarray(dq_end, float))
    return impulse, v_old


def check_reference(ref: ReferencePath, biped: Biped, heights, s, impact) -> None:
    """Raise :class:`PathError` if the path is not a walking step (Sect. 3.1 hypotheses)."""
    if ref.liftoff_s > 0.2:
        raise PathError("path", f"the swing foot does not leave the ground before s = {ref.liftoff_s:.3f}")
    after = s >= ref.liftoff_s
    inside = after & (s < 1.0 - 1e-9)
    if np.any(heights[inside] <= ref.impact_height):
        s_bad = s[inside][np.argmax(heights[inside] <= ref.impact_height)]
        raise PathError("path", f"the swing foot touches the ground at s = {s_bad:.3f} before the end of the step "
                        f"(minimum clearance on [0.1, 0.9]: {ref.min_clearance * 1e3:.3g} mm)")
    impulse, v_old = impact
    if impulse[1] <= 0.0:
        raise PathError("path.dq_end", f"the impact impulse is not upward (I_z = {impulse[1]:.3g} N s at sdot = 1)")
    if v_old[1] <= 0.0:
        raise PathError("path.dq_end", "the old stance foot does not take off at impact "
                        f"(vertical velocity {v_old[1]:.3g} m/s at sdot = 1)")
    lo, hi = -biped.foot[1], biped.foot[2]
    if ref.cop.l.min() < lo or ref.cop.l.max() > hi:
        raise PathError("cop", f"the profile l^d leaves the foot [{lo}, {hi}] m")
