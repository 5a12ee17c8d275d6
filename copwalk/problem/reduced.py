"""The reduced model: tabulated zero dynamics, one step of it, and the return map's fixed point.

With the joints on the path, one step maps sdot(0) to sdot(1) through the zero dynamics (25) (law 1)
or (28)-(31) (law 2); the impact gives sdot_{k+1}(0) = sdot_k(1) / alpha, so the return map is
phi: sdot_k(1) -> sdot_{k+1}(1). Its fixed point is the cyclic gait and |phi'| there its rate.
:func:`search_cycle` is the one fixed-point search of copwalk: law 2's cyclic target, the Poincare
analysis and the start of every simulation use it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from copwalk.core import zd_laws
from copwalk.core import zd_table as zt
from copwalk.core.biped import P_LMAX, P_LMIN
from copwalk.core.laws import LF_AFFINE, LP_FLAGS, LP_KVS, law_code
from copwalk.outcomes import Outcome
from copwalk.problem import law1
from copwalk.problem.edges import _Curve, curve_zeta0_bounds, edge_newton  # noqa: F401 (edge_newton: the API)
from copwalk.problem.reference import ReferencePath
from copwalk.problem.roots import brentq  # scipy's Brent without scipy.optimize's 0.3-0.5 s import

# sdot_k(1) scanned for the basin and the fixed point (1/s); the bracket is then refined by bisection
SCAN_MIN = 0.02
SCAN_MAX = 60.0
SCAN_POINTS = 400
AFFINE_SCAN = 48  # sdot_k(1) scanned for a completing step of law 1, from which its affine map is taken
# law 1's affine outcomes are used only this far (relative, in zeta(0)) inside the basin's edges; nearer
# them the kernel decides, so an outcome never depends on the edges' refinement (1e-9 relative)
AFFINE_MARGIN = 1e-6
AFFINE_RETRIES = 3  # choices of law 1's reference step from its basin before the kernel's scan decides
# the scans' grids, once (geomspace is ~15 us a call, a tenth of law 1's search)
_SCAN = np.geomspace(SCAN_MIN, SCAN_MAX, SCAN_POINTS)
_AFFINE_SCAN = np.geomspace(SCAN_MIN, SCAN_MAX, AFFINE_SCAN)
_SCAN.flags.writeable = _AFFINE_SCAN.flags.writeable = False
COMPLEX_STEP = 1e-30  # imaginary step of complex-step derivatives (no subtraction: any tiny value)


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
    def affine(self) -> bool:
        """Whether the law's step is affine in zeta(0) (LF_AFFINE: law 1's closed forms apply)."""
        return bool(int(np.real(self.lp[LP_FLAGS])) & LF_AFFINE)

    @property
    def kvs(self) -> float:
        return float(np.real(self.lp[LP_KVS]))

    def step(self, sdot0: float, record: bool = False) -> Step:
        code, s_ev, zeta1, t, min_rz, fric, tq, lo, hi, rec, _, _ = zd_laws.run_step(
            self.table, self.lp, 0.5 * sdot0 * sdot0, self.l_min, self.l_max, record, self.p,
            self.reference.coeffs, self.cop)
        outcome = Outcome(code)
        sdot1 = np.sqrt(2.0 * zeta1) if outcome == Outcome.COMPLETED else math.nan
        if not isinstance(sdot1, complex) and not np.iscomplexobj(sdot1):
            sdot1 = float(sdot1)
        return Step(outcome, s_ev, sdot0, sdot1, t, min_rz, fric, tq, lo, hi, rec if record else None)

    @property
    def alpha_value(self):
        """alpha of eq. (15) as the kernels saw it (complex in a complex-step run)."""
        return self.reference.alpha

    @property
    def is_complex(self) -> bool:
        return self.table.dtype.kind == "c"

    def real(self) -> "ZeroDynamics":
        """The same zero dynamics with the real parts of a complex-step one (its value)."""
        if not self.is_complex:
            return self
        import dataclasses

        ref = self.reference
        reference = dataclasses.replace(ref, coeffs=np.ascontiguousarray(ref.coeffs.real), alpha=float(np.real(ref.alpha)),
                                        step_length=float(np.real(ref.step_length)),
                                        impact_height=float(np.real(ref.impact_height)),
                                        impulse_direction=np.real(ref.impulse_direction))
        return ZeroDynamics(np.ascontiguousarray(self.table.real), np.ascontiguousarray(self.lp.real),
                            np.ascontiguousarray(self.p.real), np.ascontiguousarray(self.cop.real), self.l_min,
                            self.l_max, self.alpha, reference, self.target)

    def steps(self, sdot0s: np.ndarray, durations: bool = True):
        """Outcome codes, sdot(1) and durations for many sdot(0) (one jitted call). With
        ``durations=False`` law 1's steps well inside its basin come from the affine map instead
        (:meth:`law1_affine`; durations NaN there), the rest from the kernel."""
        z0 = 0.5 * np.asarray(sdot0s, float) ** 2
        affine = None if durations else self.law1_affine
        if affine is None:
            return self._kernel_steps(z0)
        a, b, lo, hi = affine
        inside = (z0 > lo * (1.0 + AFFINE_MARGIN)) & (z0 < hi * (1.0 - AFFINE_MARGIN))
        codes = np.zeros(z0.shape, np.int64)
        sdot1 = np.sqrt(2.0 * np.abs(a * z0 + b))
        dur = np.full(z0.shape, np.nan)
        if not inside.all():
            codes[~inside], sdot1[~inside], dur[~inside] = self._kernel_steps(z0[~inside])
        return codes, sdot1, dur

    def _affine_outcomes(self, z0: np.ndarray, a: float, b: float, lo: float, hi: float):
        """(completes, sdot(1)) of law 1's steps from zeta(0) = z0 with the affine step a, b and its
        basin [lo, hi] in zeta(0): the affine map AFFINE_MARGIN inside the basin (as :meth:`steps`), a
        failure AFFINE_MARGIN outside it (one interval: :func:`law1_basin`), the kernel between."""
        inside = (z0 > lo * (1.0 + AFFINE_MARGIN)) & (z0 < hi * (1.0 - AFFINE_MARGIN))
        near = ~inside & (z0 > lo * (1.0 - AFFINE_MARGIN)) & (z0 < hi * (1.0 + AFFINE_MARGIN))
        ok = inside.copy()
        sdot1 = np.where(inside, np.sqrt(2.0 * np.abs(a * z0 + b)), np.nan)
        if near.any():
            codes, sdot1[near], _ = self._kernel_steps(z0[near])
            ok[near] = codes == 0
        return ok, sdot1

    def _kernel_steps(self, z0: np.ndarray):
        codes, _, z1, dur = zd_laws.step_batch(self.table, self.lp, z0, self.l_min, self.l_max, self.p,
                                          self.reference.coeffs, self.cop)
        sdot1 = np.where(codes == 0, np.sqrt(np.abs(2.0 * z1)), np.nan)
        return codes, sdot1, dur

    @functools.cached_property
    def law1_affine(self) -> tuple[float, float, float, float] | None:
        """(a, b, zeta0_lo, zeta0_hi): law 1's step zeta(1) = a zeta(0) + b and the interval of zeta(0)
        whose step completes (:func:`law1_basin`: conditions affine in zeta(0), so the completing set
        is one interval); None for law 2, a complex table, or no completing step on a coarse scan."""
        if not self.affine or self.is_complex:
            return None
        x = _AFFINE_SCAN
        z0 = 0.5 * (x / self.alpha) ** 2
        # The completing steps of the scan without running them: first those in the interval the table's
        # interval ends allow, then those in the basin of the step chosen, the middle one of them. Once
        # that choice repeats itself it is the kernel's: its outcomes on the scan are the basin's
        # (_affine_outcomes, tests/problem/test_law1_fast_search.py). Else the kernel's scan decides.
        lo_t, hi_t = law1.table_zeta0_interval(np.real(self.table))
        guess = (z0 > lo_t) & (z0 < hi_t)
        for _ in range(AFFINE_RETRIES):
            if not guess.any():
                break
            ok = guess
            x_ref = float(x[np.flatnonzero(ok)[np.count_nonzero(ok) // 2]])
            affine = self._affine_at(x_ref)
            if affine is None:
                break
            guess = self._affine_outcomes(z0, *affine)[0]
            if np.array_equal(guess, ok):
                return affine
        codes = self._kernel_steps(z0)[0]
        ok = np.flatnonzero(codes == 0)
        if not ok.size:
            return None
        return self._affine_at(float(x[ok[len(ok) // 2]]))

    def _affine_at(self, x_ref: float):
        a, b = affine_map(self, x_ref)
        lo, hi = law1_basin(self, x_ref)
        if not (math.isfinite(a) and lo < hi):
            return None
        return a, b, 0.5 * (lo / self.alpha) ** 2, 0.5 * (hi / self.alpha) ** 2

    def return_map(self, sdot_end) -> np.ndarray:
        """phi(sdot_k(1)) = sdot_{k+1}(1), nan where the step fails."""
        x = np.atleast_1d(np.asarray(sdot_end, float))
        return self.steps(x / self.alpha, durations=False)[1]


def tabulate(p: np.ndarray, reference: ReferencePath, cop: np.ndarray, lp: np.ndarray, grid: int,
             target: str = "none") -> ZeroDynamics:
    """The zero dynamics of robot ``p`` on ``reference`` with the packed profile and law, on ``grid``
    intervals of s."""
    table = zt.build_table(p, reference.coeffs, cop, lp, reference.grid(grid))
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


def return_map_and_slope(zdyn: ZeroDynamics, x):
    """(phi(x), phi'(x)), the slope exact: the variational equation of the zero dynamics, d zeta /
    d zeta(0), integrated through the same RK4 stages as the step (so it is the derivative of the map
    as computed, with law 2's switches located), then phi' = d zeta(1)/d zeta(0) x / (alpha^2 phi).
    Dtype-generic: a complex x or zero dynamics (complex parameters) gives complex results whose
    imaginary parts are complex-step derivatives. NaNs if the step fails."""
    alpha = zdyn.alpha_value
    code, _, zeta1, *rest = zd_laws.run_step(zdyn.table, zdyn.lp, 0.5 * (x / alpha) ** 2, zdyn.l_min, zdyn.l_max, False,
                                        zdyn.p, zdyn.reference.coeffs, zdyn.cop)
    if code != 0:
        return math.nan, math.nan
    sdot1 = np.sqrt(2.0 * zeta1)
    slope_ = rest[-2] * x / (alpha * alpha * sdot1)
    if np.iscomplexobj(sdot1) or isinstance(sdot1, complex):
        return complex(sdot1), complex(slope_)
    return float(sdot1), float(slope_)


def slope(zdyn: ZeroDynamics, x: float) -> float:
    """phi'(x), exactly (:func:`return_map_and_slope`)."""
    return return_map_and_slope(zdyn, x)[1]


def affine_map(zdyn: ZeroDynamics, x: float) -> tuple[float, float]:
    """Law 1's step in zeta = sdot^2 / 2 is affine, zeta(1) = a zeta(0) + b (eq. 25 is linear in zeta,
    and so is RK4 on it): (a, b) from one step at a completing sdot_k(1) = x, a = d zeta(1)/d zeta(0)
    from the variational equation carried through the same stages (real arithmetic: no complex
    kernel is compiled for it)."""
    zeta0 = 0.5 * (x / zdyn.alpha) ** 2
    code, _, zeta1, *rest = zd_laws.run_step(zdyn.table, zdyn.lp, zeta0, zdyn.l_min, zdyn.l_max, False, zdyn.p,
                                        zdyn.reference.coeffs, zdyn.cop)
    if code != 0:
        return math.nan, math.nan
    a = float(np.real(rest[-2]))
    return a, float(np.real(zeta1)) - a * zeta0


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


def complex_fixed_point(zdyn: ZeroDynamics) -> complex:
    """The fixed point of a complex-step zero dynamics (complex parameters): the real one, then one
    Newton step in complex arithmetic, x + (phi(x) - x) / (1 - Delta), which carries the derivative
    of the fixed point (the implicit function theorem) in its imaginary part. Raises NoCycleError."""
    from copwalk.outcomes import NoCycleError

    cycle = search_cycle(zdyn.real(), basin=False)
    if cycle.outcome != Outcome.CYCLE:
        raise NoCycleError("the zero dynamics has no cycle")
    x = cycle.fixed_point
    step = zdyn.step(x / zdyn.alpha_value)
    return x + (step.sdot1 - x) / (1.0 - cycle.slope)


def law1_basin(zdyn: ZeroDynamics, x_ref: float) -> tuple[float, float]:
    """Law 1's basin (sdot_k(1) whose next step completes) from conditions along s linear in zeta(0).

    zeta(s) = A(s) zeta0 + B(s) (law 1 is affine: A is the variational equation's d zeta / d zeta(0))
    must stay positive (else the robot falls back) and R_z(s), affine in zeta(s), too (else the foot
    takes off): each s bounds zeta0 on one side, and the basin is the intersection. The binding s is
    found on the grid and refined continuously: in a kernel for a real zero dynamics
    (:func:`copwalk.problem.law1.zeta0_bounds`, the same bits), else on :class:`_Curve`. Returns
    (basin_min, basin_max) in sdot_k(1), NaNs if ``x_ref`` does not complete.
    """
    lo, hi = curve_zeta0_bounds(_Curve(zdyn, x_ref)) if zdyn.is_complex else law1.zeta0_bounds(zdyn, x_ref)
    if not lo < hi:
        return math.nan, math.nan
    return zdyn.alpha * math.sqrt(2.0 * lo), zdyn.alpha * math.sqrt(2.0 * hi)


def _affine_phi(zdyn: ZeroDynamics, affine, x: float) -> float:
    """phi(x) of law 1 as :meth:`ZeroDynamics.return_map` computes it, operation for operation, on one
    float (Brent's method calls it a dozen times: ~1 us each instead of ~15 us of numpy)."""
    a, b, lo, hi = affine
    t = x / zdyn.alpha
    z0 = 0.5 * (t * t)
    if z0 > lo * (1.0 + AFFINE_MARGIN) and z0 < hi * (1.0 - AFFINE_MARGIN):
        return math.sqrt(2.0 * abs(a * z0 + b))
    return float(zdyn.return_map(x)[0])


def search_cycle(zdyn: ZeroDynamics, basin: bool = True) -> CycleSearch:
    """Scan sdot_k(1) geometrically and refine every sign change of phi(x) - x (Brent's method; for
    law 1, whose map is affine in zeta, the closed form zeta_c(1) = b / (1 - a / alpha^2)); take the
    first stable fixed point (else the first), with its exact slope. With ``basin``, the edges of the
    run of completing values that holds it (the largest run if there is no fixed point): for law 1
    from the conditions linear in zeta(0) (:func:`law1_basin`), for law 2 by bisection on the outcome."""
    x = _SCAN
    affine = zdyn.law1_affine if zdyn.affine else None
    if affine is None:
        codes, y, _ = zdyn.steps(x / zdyn.alpha, durations=False)
        ok = codes == 0
        phi = lambda v: zdyn.return_map(v)[0]  # noqa: E731
    else:  # law 1: no step run but near the basin's edges, the same numbers
        ok, y = zdyn._affine_outcomes(0.5 * (x / zdyn.alpha) ** 2, *affine)
        phi = functools.partial(_affine_phi, zdyn, affine)
    nan = math.nan
    if not ok.any():
        return CycleSearch(Outcome.NO_STEP, nan, nan, nan, nan)
    g = np.where(ok, y - x, np.nan)
    track = zdyn.affine  # law 1's closed forms: a step affine in zeta(0)
    fixed = []
    for i in np.flatnonzero(ok[:-1] & ok[1:] & (np.sign(g[:-1]) != np.sign(g[1:]))):
        root = brentq(lambda v: phi(v) - v, x[i], x[i + 1], xtol=1e-14, rtol=1e-14)
        if track:  # the closed form, from the affine map at the bracketed root
            a, b = affine_map(zdyn, root)
            closed = math.sqrt(2.0 * b / (1.0 - a / zdyn.alpha ** 2))
            root = closed if abs(closed - root) <= 1e-9 * root else root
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
        if track:
            basin_min, basin_max = law1_basin(zdyn, float(anchor if anchor is not None else x[i0]))
        else:
            lo = i0
            while lo > 0 and ok[lo - 1]:
                lo -= 1
            hi = i0
            while hi < len(x) - 1 and ok[hi + 1]:
                hi += 1
            basin_min = float(_bisect_outcome(zdyn, x[lo], x[lo - 1]) if lo > 0 else x[lo])
            basin_max = float(_bisect_outcome(zdyn, x[hi], x[hi + 1]) if hi < len(x) - 1 else x[hi])
            # the bisected edges refined on the continuous zero dynamics
            basin_min = float(np.real(edge_newton(zdyn, basin_min, "lower"))) if lo > 0 else basin_min
            basin_max = float(np.real(edge_newton(zdyn, basin_max, "upper"))) if hi < len(x) - 1 else basin_max
    if anchor is None:
        return CycleSearch(Outcome.NO_CYCLE, nan, nan, basin_min, basin_max, tuple(fixed), tuple(slopes))
    return CycleSearch(Outcome.CYCLE, float(anchor), float(slopes[fixed.index(anchor)]), basin_min, basin_max,
                       tuple(fixed), tuple(slopes))
