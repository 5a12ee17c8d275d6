"""Reference path q^d(s) (Sect. 3.1, 5.1, eq. 15) and its admissibility as a walking step; the kinds
of path are :mod:`copwalk.problem.paths`.

Every kind gives one polynomial per joint with q^d(0) = E q^d(1) and dq^d(0)/ds = E Delta(q^d(1))
dq^d(1)/ds alpha (eq. 15), so that a perfectly tracked step lands on the path again with
sdot_{k+1}(0) = sdot_k(1) / alpha.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from copwalk.core import biped as core
from copwalk.core.cop import CP_N, CP_S, cop_breaks
from copwalk.core.impact import impact_solve
from copwalk.core.path import path_point
from copwalk.problem import phases
from copwalk.problem.paths import (FOUR_POINT, PATH_TYPES, PathError, PathType, path_coefficients,  # noqa: F401
                                   path_type_of)

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import PathConfig

DOUBLE_SUPPORT_TOL = 1e-3  # m, |swing ankle height| allowed at q^d(1)
CLEARANCE_POINTS = 2001  # s samples of the swing-foot clearance check


@dataclass(frozen=True)
class ReferencePath:
    """q^d(s) as polynomial coefficients, with the path's key quantities."""

    coeffs: np.ndarray  # (5, 5): coeffs[i, k] multiplies s**k
    alpha: float
    step_length: float  # horizontal distance from the stance ankle to the landing ankle at q^d(1), m
    impact_height: float  # swing-ankle height at q^d(1): the impact surface of the full model, m
    min_clearance: float  # minimum swing-foot height above the impact surface on [0.1, 0.9], m
    liftoff_s: float  # first s where the swing foot rises above the impact surface
    impulse_direction: np.ndarray = field(repr=False)  # I_R2 for dq- = dq^d(1)/ds (sdot = 1), N s
    breaks: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))  # interior s of l^d's jumps
    kind: str = "four_point"  # its path type (copwalk.problem.paths)
    note: str = ""  # what building it changed (a Bezier path's completion), for the commands' stderr
    ankle_rise: float = 0.0  # the stance ankle above h_p at q^d(1) (the foot rotated about its toe), m

    def point(self, s: float):
        """(q^d(s), dq^d/ds, d2q^d/ds2)."""
        return path_point(self.coeffs, float(s))

    def q(self, s) -> np.ndarray:
        """q^d at one s or at an array of s (shape (..., 5))."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        powers = s[:, None] ** np.arange(self.coeffs.shape[1])
        return powers @ self.coeffs.T

    def grid(self, intervals: int) -> np.ndarray:
        """Stage points of an RK4 grid in s (3 per interval: start, middle, end).

        The grid is uniform with the breaks of l^d added as interval boundaries, so that a jump or a
        kink of l^d never falls inside an interval.
        """
        knots = np.unique(np.concatenate([np.linspace(0.0, 1.0, intervals + 1), self.breaks]))
        knots = knots[np.concatenate([[True], np.diff(knots) > 1e-12])]
        a, b = knots[:-1], knots[1:]
        return np.ascontiguousarray(np.stack([a, 0.5 * (a + b), b], axis=1).ravel())


def build_reference(p: np.ndarray, path: "PathConfig", cop: np.ndarray, check: bool = True) -> ReferencePath:
    """The reference path of ``path`` on the robot ``p`` (the controller's model) with the packed CoP
    profile ``cop``; raises :class:`PathError` if ``check`` and the step is not a walking step."""
    kind = path_type_of(path)
    path, land_note = phases.landed(p, path)
    coeffs, alpha, qe, dq_end, note = kind.construct(p, path)
    note = "; ".join(n for n in (land_note, note) if n)
    impact_height = core.swing_foot_height(p, qe)
    s = np.linspace(0.0, 1.0, CLEARANCE_POINTS)
    heights = np.empty(s.shape, dtype=p.dtype)
    core.swing_heights(p, coeffs, s, heights)
    heights = np.real(heights)
    shift_x, rise = phases.ankle_travel(p, path, s)  # zeros with the foot flat: the stance ankle on the foot
    if rise is not None:  # heights above the ground, not the stance sole
        heights = heights + rise - rise[-1]
    above = heights > np.real(impact_height)
    liftoff = float(s[np.argmax(above)]) if above.any() else 1.0
    inner = (s >= 0.1) & (s <= 0.9)
    min_clearance = float((heights[inner] - np.real(impact_height)).min())
    impulse, v_old = impact_solve(p, qe, dq_end)[1:]
    step = core.joint_positions(p, qe)[5, 0]
    breaks = cop_breaks(cop)
    extra = phases.boundaries(path)
    if extra.size:
        breaks = np.unique(np.concatenate([breaks, extra]))
    ref = ReferencePath(
        coeffs=coeffs,
        alpha=alpha,
        step_length=step if rise is None else step + shift_x,  # toe to toe: the ankle moved with the foot
        impact_height=impact_height,
        min_clearance=min_clearance,
        liftoff_s=liftoff,
        impulse_direction=impulse,
        breaks=breaks,
        kind=kind.name,
        note=note,
        **({} if rise is None else {"ankle_rise": float(np.real(rise[-1]))}),
    )
    if check:
        phases.check_landing(ref, p, path, np.real(v_old))
        check_reference(ref, p, heights, s, (np.real(impulse), np.real(v_old)), cop, kind)
    return ref


def check_reference(ref: ReferencePath, p: np.ndarray, heights, s, impact, cop: np.ndarray,
                    kind: PathType = PATH_TYPES[FOUR_POINT]) -> None:
    """Raise :class:`PathError` if the path is not a walking step (Sect. 3.1 hypotheses); the keys blamed
    are the path type's."""
    h = float(np.real(ref.impact_height))
    ground = h + ref.ankle_rise  # the swing ankle above the ground, h_p above the sole
    if not abs(ground) <= DOUBLE_SUPPORT_TOL:
        h = ground
        side = "above" if h > 0 else "below"
        raise PathError(kind.end_key, f"not a double-support configuration: swing ankle is {abs(h) * 1e3:.3g} mm "
                                      f"off the ground ({side} it; limit {DOUBLE_SUPPORT_TOL * 1e3:g} mm)")
    if ref.liftoff_s > 0.2:
        raise PathError("path", f"the swing foot does not leave the ground before s = {ref.liftoff_s:.3f}")
    after = s >= ref.liftoff_s
    inside = after & (s < 1.0 - 1e-9)
    if np.any(heights[inside] <= h):
        s_bad = s[inside][np.argmax(heights[inside] <= h)]
        raise PathError("path", f"the swing foot touches the ground at s = {s_bad:.3f} before the end of the step "
                        f"(minimum clearance on [0.1, 0.9]: {ref.min_clearance * 1e3:.3g} mm)")
    impulse, v_old = impact
    if impulse[1] <= 0.0:
        raise PathError(kind.velocity_key, f"the impact impulse is not upward (I_z = {impulse[1]:.3g} N s at sdot = 1)")
    if v_old[1] <= 0.0:
        raise PathError(kind.velocity_key, "the old stance foot does not take off at impact "
                        f"(vertical velocity {v_old[1]:.3g} m/s at sdot = 1)")
    lo, hi = -float(np.real(p[core.P_LMIN])), float(np.real(p[core.P_LMAX]))
    n = int(np.real(cop[CP_N]))
    values = np.real(cop[CP_S + n:])
    if values.min() < lo or values.max() > hi:
        raise PathError("cop", f"the profile l^d leaves the foot [{lo}, {hi}] m")
