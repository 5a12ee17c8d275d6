"""The reduced model: tabulated zero dynamics, one step of it, and the return map's fixed point.

With the joints on the path, one step maps sdot(0) to sdot(1) through the zero dynamics (25) (law 1)
or (28)-(31) (law 2); the impact gives sdot_{k+1}(0) = sdot_k(1) / alpha, so the return map is
phi: sdot_k(1) -> sdot_{k+1}(1). Its fixed point is the cyclic gait and |phi'| there its rate.
:func:`search_cycle` is the one fixed-point search of copwalk: law 2's cyclic target, the Poincare
analysis and the start of every simulation use it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from copwalk.core import zero_dynamics as zd
from copwalk.core.biped import P_LMAX, P_LMIN
from copwalk.core.laws import LP_KVS, law_code
from copwalk.outcomes import Outcome
from copwalk.problem.reference import ReferencePath

# sdot_k(1) scanned for the basin and the fixed point (1/s); the bracket is then refined by bisection
SCAN_MIN = 0.02
SCAN_MAX = 60.0
SCAN_POINTS = 400
SLOPE_STEP = 1e-5  # relative step of the central difference of phi


@dataclass(frozen=True)
class Step:
    """One step of the zero dynamics from s = 0."""

    outcome: Outcome
    s_event: float  # where the step ended (1 if completed)
    sdot0: float
    sdot1: float  # sdot at s = 1 (nan if not completed)
    duration: float  # s
    min_rz: float  # N
    max_friction: float  # max |R_x / R_z|
    max_torque: float  # N m
    cop_min: float  # m
    cop_max: float
    curve: np.ndarray | None = None  # (rows, N_RC): s, sdot, sddot, l, R_z, R_x, t


@dataclass(frozen=True)
class ZeroDynamics:
    """The tabulated zero dynamics of one path, profile and control law."""

    table: np.ndarray
    lp: np.ndarray  # packed law parameters (copwalk.core.laws)
    p: np.ndarray  # the robot the table was built on (rows between table points, at law 2's switches)
    cop: np.ndarray  # packed l^d(s)
    l_min: float
    l_max: float
    alpha: float
    reference: ReferencePath = field(repr=False)
    target: str = "none"

    @property
    def law(self) -> int:
        return law_code(self.lp)

    @property
    def kvs(self) -> float:
        return float(np.real(self.lp[LP_KVS]))

    def step(self, sdot0: float, record: bool = False) -> Step:
        code, s_ev, zeta1, t, min_rz, fric, tq, lo, hi, rec = zd.run_step(
            self.table, self.lp, 0.5 * sdot0 * sdot0, self.l_min, self.l_max, record, self.p,
            self.reference.coeffs, self.cop)
        outcome = Outcome(code)
        sdot1 = math.sqrt(2.0 * zeta1) if outcome == Outcome.COMPLETED else math.nan
        return Step(outcome, s_ev, sdot0, sdot1, t, min_rz, fric, tq, lo, hi, rec if record else None)

    def steps(self, sdot0s: np.ndarray):
        """Outcome codes and sdot(1) for many sdot(0) (one jitted call)."""
        z0 = 0.5 * np.asarray(sdot0s, float) ** 2
        codes, _, z1, dur = zd.step_batch(self.table, self.lp, z0, self.l_min, self.l_max, self.p,
                                          self.reference.coeffs, self.cop)
        sdot1 = np.where(codes == 0, np.sqrt(np.abs(2.0 * z1)), np.nan)
        return codes, sdot1, dur

    def return_map(self, sdot_end) -> np.ndarray:
        """phi(sdot_k(1)) = sdot_{k+1}(1), nan where the step fails."""
        x = np.atleast_1d(np.asarray(sdot_end, float))
        return self.steps(x / self.alpha)[1]


def tabulate(p: np.ndarray, reference: ReferencePath, cop: np.ndarray, lp: np.ndarray, grid: int,
             target: str = "none") -> ZeroDynamics:
    """The zero dynamics of robot ``p`` on ``reference`` with the packed profile and law, on ``grid``
    intervals of s."""
    table = zd.build_table(p, reference.coeffs, cop, lp, reference.grid(grid))
    return ZeroDynamics(table, lp, p, cop, float(np.real(p[P_LMIN])), float(np.real(p[P_LMAX])),
                        float(np.real(reference.alpha)), reference, target)


@dataclass(frozen=True)
class CycleSearch:
    """The fixed points of the return map and the basin of the first stable one."""

    outcome: Outcome  # CYCLE, NO_CYCLE (steps complete, no fixed point) or NO_STEP
    fixed_point: float  # sdot_c(1) (the first stable fixed point, else the first), 1/s
    slope: float  # Delta = phi'(sdot_c(1))
    basin_min: float  # smallest sdot_k(1) whose next step completes (NaN unless basin=True)
    basin_max: float
    fixed_points: tuple[float, ...] = ()
    slopes: tuple[float, ...] = ()


def slope(zdyn: ZeroDynamics, x: float) -> float:
    """phi'(x) by central differences."""
    h = SLOPE_STEP * x
    y = zdyn.return_map(np.array([x - h, x + h]))
    return float((y[1] - y[0]) / (2.0 * h))


def _bisect_outcome(zdyn: ZeroDynamics, ok_x: float, bad_x: float, iterations: int = 60) -> float:
    """Boundary between a completing sdot_k(1) and a failing one."""
    for _ in range(iterations):
        mid = 0.5 * (ok_x + bad_x)
        if mid in (ok_x, bad_x):
            break
        if zdyn.steps(np.array([mid / zdyn.alpha]))[0][0] == 0:
            ok_x = mid
        else:
            bad_x = mid
    return ok_x


def search_cycle(zdyn: ZeroDynamics, basin: bool = True) -> CycleSearch:
    """Scan sdot_k(1) geometrically, refine every sign change of phi(x) - x by Brent's method, and
    take the first stable fixed point (else the first); with ``basin``, bisect the edges of the run of
    completing values that holds it (the largest run if there is no fixed point)."""
    x = np.geomspace(SCAN_MIN, SCAN_MAX, SCAN_POINTS)
    codes, y, _ = zdyn.steps(x / zdyn.alpha)
    ok = codes == 0
    nan = math.nan
    if not ok.any():
        return CycleSearch(Outcome.NO_STEP, nan, nan, nan, nan)
    g = np.where(ok, y - x, np.nan)
    fixed = []
    for i in range(len(x) - 1):
        if ok[i] and ok[i + 1] and np.sign(g[i]) != np.sign(g[i + 1]):
            root = optimize.brentq(lambda v: zdyn.return_map(v)[0] - v, x[i], x[i + 1], xtol=1e-14, rtol=1e-14)
            fixed.append(float(root))
    slopes = [slope(zdyn, r) for r in fixed]
    stable = [r for r, d in zip(fixed, slopes) if abs(d) < 1.0]
    anchor = stable[0] if stable else (fixed[0] if fixed else None)
    basin_min = basin_max = nan
    if basin:
        if anchor is not None:
            i0 = int(np.argmin(np.abs(x - anchor)))
            if not ok[i0]:
                i0 = int(np.searchsorted(x, anchor)) - 1
        else:
            i0 = int(np.argmax(ok))
        lo = i0
        while lo > 0 and ok[lo - 1]:
            lo -= 1
        hi = i0
        while hi < len(x) - 1 and ok[hi + 1]:
            hi += 1
        basin_min = float(_bisect_outcome(zdyn, x[lo], x[lo - 1]) if lo > 0 else x[lo])
        basin_max = float(_bisect_outcome(zdyn, x[hi], x[hi + 1]) if hi < len(x) - 1 else x[hi])
    if anchor is None:
        return CycleSearch(Outcome.NO_CYCLE, nan, nan, basin_min, basin_max, tuple(fixed), tuple(slopes))
    return CycleSearch(Outcome.CYCLE, float(anchor), float(slopes[fixed.index(anchor)]), basin_min, basin_max,
                       tuple(fixed), tuple(slopes))
