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
from copwalk.core.laws import LAW_TRACK, LP_KVS, law_code
from copwalk.outcomes import Outcome
from copwalk.problem.reference import ReferencePath

# sdot_k(1) scanned for the basin and the fixed point (1/s); the bracket is then refined by bisection
SCAN_MIN = 0.02
SCAN_MAX = 60.0
SCAN_POINTS = 400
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
    def kvs(self) -> float:
        return float(np.real(self.lp[LP_KVS]))

    def step(self, sdot0: float, record: bool = False) -> Step:
        code, s_ev, zeta1, t, min_rz, fric, tq, lo, hi, rec = zd.run_step(
            self.table, self.lp, 0.5 * sdot0 * sdot0, self.l_min, self.l_max, record, self.p,
            self.reference.coeffs, self.cop)
        outcome = Outcome(code)
        sdot1 = np.sqrt(2.0 * zeta1) if outcome == Outcome.COMPLETED else math.nan
        if not isinstance(sdot1, complex) and not np.iscomplexobj(sdot1):
            sdot1 = float(sdot1)
        return Step(outcome, s_ev, sdot0, sdot1, t, min_rz, fric, tq, lo, hi, rec if record else None)

    @property
    def is_complex(self) -> bool:
        return self.table.dtype.kind == "c"

    def real(self) -> "ZeroDynamics":
        """The same zero dynamics with the real parts of a complex-step one (its value)."""
        if not self.is_complex:
            return self
        import dataclasses

        reference = dataclasses.replace(self.reference, coeffs=np.ascontiguousarray(self.reference.coeffs.real))
        return ZeroDynamics(np.ascontiguousarray(self.table.real), np.ascontiguousarray(self.lp.real),
                            np.ascontiguousarray(self.p.real), np.ascontiguousarray(self.cop.real), self.l_min,
                            self.l_max, self.alpha, reference, self.target)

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


def return_map_and_slope(zdyn: ZeroDynamics, x: float) -> tuple[float, float]:
    """(phi(x), phi'(x)) exactly: the step run once in complex arithmetic from sdot_k(1) = x + i h,
    which carries the derivative of every operation of the RK4 step (its law-2 switches located),
    with no subtraction and so no step-size error (complex-step differentiation). NaNs if it fails."""
    zeta0 = 0.5 * ((x + 1j * COMPLEX_STEP) / zdyn.alpha) ** 2
    code, _, zeta1, *_ = zd.run_step(zdyn.table, zdyn.lp, zeta0, zdyn.l_min, zdyn.l_max, False, zdyn.p,
                                     zdyn.reference.coeffs, zdyn.cop)
    if code != 0:
        return math.nan, math.nan
    sdot1 = np.sqrt(2.0 * zeta1)
    return float(sdot1.real), float(sdot1.imag / COMPLEX_STEP)


def slope(zdyn: ZeroDynamics, x: float) -> float:
    """phi'(x), exactly (:func:`return_map_and_slope`)."""
    return return_map_and_slope(zdyn, x)[1]


def affine_map(zdyn: ZeroDynamics, x: float) -> tuple[float, float]:
    """Law 1's step in zeta = sdot^2 / 2 is affine, zeta(1) = a zeta(0) + b (eq. 25 is linear in zeta,
    and so is RK4 on it): (a, b), from one complex step at a completing sdot_k(1) = x."""
    zeta0 = 0.5 * (x / zdyn.alpha) ** 2
    code, _, zeta1, *_ = zd.run_step(zdyn.table, zdyn.lp, zeta0 + 1j * COMPLEX_STEP, zdyn.l_min, zdyn.l_max,
                                     False, zdyn.p, zdyn.reference.coeffs, zdyn.cop)
    if code != 0:
        return math.nan, math.nan
    a = zeta1.imag / COMPLEX_STEP
    return float(a), float(zeta1.real - a * zeta0)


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
    step = zdyn.step(x / zdyn.alpha)
    return x + (step.sdot1 - x) / (1.0 - cycle.slope)


def law1_basin(zdyn: ZeroDynamics, x_ref: float) -> tuple[float, float]:
    """Law 1's basin (sdot_k(1) whose next step completes) from conditions along s linear in zeta(0).

    zeta(s) = A(s) zeta0 + B(s) (law 1 is affine) must stay positive (else the robot falls back) and
    R_z(s), affine in zeta(s), too (else the foot takes off): each s bounds zeta0 on one side, and
    the basin is the intersection. A, B and R_z come exactly from one complex-step run at a completing
    ``x_ref``; the binding s is found on the grid and refined continuously (Brent's method): zeta(s)
    on the cubic Hermite interpolant through the nodes' values and slopes (4th order), R_z from the
    model's coefficients computed at that s. Returns (basin_min, basin_max) in sdot_k(1), NaNs if
    ``x_ref`` does not complete.
    """
    from scipy.optimize import minimize_scalar

    z_ref = 0.5 * (x_ref / zdyn.alpha) ** 2
    code, *_, rec = zd.run_step(zdyn.table, zdyn.lp, z_ref + 1j * COMPLEX_STEP, zdyn.l_min, zdyn.l_max, True,
                                zdyn.p, zdyn.reference.coeffs, zdyn.cop)
    if code != 0:
        return math.nan, math.nan
    s_rows = rec[:, zd.RC_S].real
    zeta = 0.5 * rec[:, zd.RC_SDOT] ** 2  # complex: value at z_ref + i h dzeta/dzeta0
    slope_s = rec[:, zd.RC_SDDOT]  # d zeta / ds = sddot, affine in zeta0 too
    rz = rec[:, zd.RC_RZ]

    def bound(value: complex) -> tuple[float, float]:
        """(zeta0 where an affine quantity vanishes, its slope d/dzeta0)."""
        d = value.imag / COMPLEX_STEP
        return (z_ref - value.real / d if d != 0.0 else math.copysign(math.inf, -value.real)), d

    def on_interval(i: int, s: float) -> complex:
        """zeta(s) in interval i (rows 3i .. 3i + 2), complex as the nodes."""
        a, b = 3 * i, 3 * i + 2
        h = s_rows[b] - s_rows[a]
        return _hermite(zeta[a], zeta[b], slope_s[a] * h, slope_s[b] * h, (s - s_rows[a]) / h)

    def rz_at(i: int, s: float) -> complex:
        row = zd.build_table(zdyn.p, zdyn.reference.coeffs, zdyn.cop, zdyn.lp, np.array([s, s, s]))[0]
        z = on_interval(i, s)
        sd2 = 2.0 * z
        sdd = -((row[zd.C_A0] + row[zd.C_LD] * row[zd.C_AL]) * sd2 + row[zd.C_G0] + row[zd.C_LD] * row[zd.C_GL]) / (
            row[zd.C_D0] + row[zd.C_LD] * row[zd.C_DL])
        return row[zd.C_DL] * sdd + row[zd.C_AL] * sd2 + row[zd.C_GL]

    lo, hi = 0.0, math.inf
    n_int = len(s_rows) // 3
    for quantity in ("zeta", "rz"):
        values = zeta if quantity == "zeta" else rz
        bounds = [bound(v) for v in values]
        lower = [(b, r) for r, (b, d) in enumerate(bounds) if d > 0.0]
        upper = [(b, r) for r, (b, d) in enumerate(bounds) if d < 0.0]
        for side, items in (("lower", lower), ("upper", upper)):
            if not items:
                continue
            b0, r0 = max(items) if side == "lower" else min(items)
            best = b0
            for i in sorted({min(max(r0 // 3 + k, 0), n_int - 1) for k in (-1, 0, 1)}):  # the row's intervals
                f = on_interval if quantity == "zeta" else rz_at
                sign = -1.0 if side == "lower" else 1.0
                res = minimize_scalar(lambda s: sign * bound(f(i, s))[0], bounds=(s_rows[3 * i], s_rows[3 * i + 2]),
                                      method="bounded", options={"xatol": 1e-12})
                value = sign * res.fun
                best = max(best, value) if side == "lower" else min(best, value)
            if side == "lower":
                lo = max(lo, best)
            else:
                hi = min(hi, best)
    if not lo < hi:
        return math.nan, math.nan
    return zdyn.alpha * math.sqrt(2.0 * lo), zdyn.alpha * math.sqrt(2.0 * hi)


def _hermite(za, zb, dza, dzb, u):
    u2 = u * u
    u3 = u2 * u
    return (2 * u3 - 3 * u2 + 1) * za + (u3 - 2 * u2 + u) * dza + (-2 * u3 + 3 * u2) * zb + (u3 - u2) * dzb


def search_cycle(zdyn: ZeroDynamics, basin: bool = True) -> CycleSearch:
    """Scan sdot_k(1) geometrically and refine every sign change of phi(x) - x (Brent's method; for
    law 1, whose map is affine in zeta, the closed form zeta_c(1) = b / (1 - a / alpha^2)); take the
    first stable fixed point (else the first), with its exact slope. With ``basin``, the edges of the
    run of completing values that holds it (the largest run if there is no fixed point): for law 1
    from the conditions linear in zeta(0) (:func:`law1_basin`), for law 2 by bisection on the outcome."""
    x = np.geomspace(SCAN_MIN, SCAN_MAX, SCAN_POINTS)
    codes, y, _ = zdyn.steps(x / zdyn.alpha)
    ok = codes == 0
    nan = math.nan
    if not ok.any():
        return CycleSearch(Outcome.NO_STEP, nan, nan, nan, nan)
    g = np.where(ok, y - x, np.nan)
    law1 = zdyn.law == LAW_TRACK
    fixed = []
    for i in range(len(x) - 1):
        if ok[i] and ok[i + 1] and np.sign(g[i]) != np.sign(g[i + 1]):
            root = optimize.brentq(lambda v: zdyn.return_map(v)[0] - v, x[i], x[i + 1], xtol=1e-14, rtol=1e-14)
            if law1:  # the closed form, from the affine map at the bracketed root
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
        if law1:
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
    if anchor is None:
        return CycleSearch(Outcome.NO_CYCLE, nan, nan, basin_min, basin_max, tuple(fixed), tuple(slopes))
    return CycleSearch(Outcome.CYCLE, float(anchor), float(slopes[fixed.index(anchor)]), basin_min, basin_max,
                       tuple(fixed), tuple(slopes))
