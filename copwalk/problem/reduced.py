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
from scipy import optimize

from copwalk.core import zd_laws
from copwalk.core import zero_dynamics as zd

from copwalk.core import zd_table as zt
from copwalk.core.biped import P_LMAX, P_LMIN
from copwalk.core.laws import LF_AFFINE, LP_FLAGS, LP_KVS, law_code
from copwalk.outcomes import Outcome
from copwalk.problem.reference import ReferencePath

# sdot_k(1) scanned for the basin and the fixed point (1/s); the bracket is then refined by bisection
SCAN_MIN = 0.02
SCAN_MAX = 60.0
SCAN_POINTS = 400
AFFINE_SCAN = 48  # sdot_k(1) scanned for a completing step of law 1, from which its affine map is taken
# law 1's affine outcomes are used only this far (relative, in zeta(0)) inside the basin's edges; nearer
# them the kernel decides, so an outcome never depends on the edges' refinement (1e-9 relative)
AFFINE_MARGIN = 1e-6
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
        x = np.geomspace(SCAN_MIN, SCAN_MAX, AFFINE_SCAN)
        codes = self._kernel_steps(0.5 * (x / self.alpha) ** 2)[0]
        ok = np.flatnonzero(codes == 0)
        if not ok.size:
            return None
        x_ref = float(x[ok[len(ok) // 2]])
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


class _Curve:
    """A recorded step with its variational columns, interpolated continuously in s: zeta and
    d zeta/d zeta(0) by cubic Hermite through the table's interval ends (values and slopes in s,
    4th order), R_z from the model's coefficients computed at s. Real or complex (complex-step)."""

    def __init__(self, zdyn: ZeroDynamics, x: float):
        self.zdyn = zdyn
        self.z0 = 0.5 * (x / zdyn.alpha_value) ** 2
        out = zd_laws.run_step(zdyn.table, zdyn.lp, self.z0, zdyn.l_min, zdyn.l_max, True, zdyn.p,
                               zdyn.reference.coeffs, zdyn.cop)
        self.code, rec = out[0], out[9]
        self.s = np.real(rec[:, zd.RC_S])
        self.zeta = 0.5 * rec[:, zd.RC_SDOT] ** 2
        self.dzeta_ds = rec[:, zd.RC_SDDOT]
        self.tangent = rec[:, zd.RC_DZETA]  # d zeta / d zeta(0)
        self.dtangent_ds = rec[:, zd.RC_DSDD] * self.tangent
        self.rz = rec[:, zd.RC_RZ]
        self.drz = rec[:, zd.RC_DRZ]  # d R_z / d zeta(0)
        self.n_int = len(self.s) // 3

    def interval(self, s: float) -> int:
        return int(min(max(np.searchsorted(self.s[2::3], s), 0), self.n_int - 1))

    def _hermite(self, i, s, values, slopes):
        a, b = 3 * i, 3 * i + 2
        h = self.s[b] - self.s[a]
        return _hermite(values[a], values[b], slopes[a] * h, slopes[b] * h, (s - self.s[a]) / h)

    def at(self, quantity: str, s: float):
        """(value, d value / d zeta(0)) of "zeta" or "rz" at s."""
        i = self.interval(s)
        z = self._hermite(i, s, self.zeta, self.dzeta_ds)
        dz = self._hermite(i, s, self.tangent, self.dtangent_ds)
        if quantity == "zeta":
            return z, dz
        zdyn = self.zdyn
        row = zt.build_table(zdyn.p, zdyn.reference.coeffs, zdyn.cop, zdyn.lp, np.array([s, s, s]))[0]
        sdd, _, rz, _, natural, _ = zd_laws.sddot_at_row(row, z, zdyn.lp, zdyn.l_min, zdyn.l_max)
        drz = (row[zt.C_DL] * zd_laws.dsddot_at_row(row, z, zdyn.lp, zdyn.l_min, zdyn.l_max, natural)
               + 2.0 * row[zt.C_AL]) * dz
        return rz, drz

    def binding(self, quantity: str, side: str):
        """The s where the bound on zeta(0) that ``quantity`` > 0 sets is tightest on ``side`` ("lower"
        or "upper"): the recorded point, refined by Brent's method on the interpolants. Returns
        (s, bound) or (nan, nan) if the quantity sets no bound on that side."""
        from scipy.optimize import minimize_scalar

        values, slopes = (self.zeta, self.tangent) if quantity == "zeta" else (self.rz, self.drz)
        d = np.real(slopes)
        b = np.real(self.z0) - np.real(values) / np.where(d != 0.0, d, np.nan)
        mask = d > 0.0 if side == "lower" else d < 0.0
        if not mask.any():
            return math.nan, math.nan
        r0 = int(np.nanargmax(np.where(mask, b, -np.inf)) if side == "lower" else np.nanargmin(np.where(mask, b, np.inf)))
        sign = -1.0 if side == "lower" else 1.0
        best_s, best = self.s[r0], b[r0]
        for i in sorted({min(max(r0 // 3 + k, 0), self.n_int - 1) for k in (-1, 0, 1)}):
            def f(s):
                v, dv = self.at(quantity, s)
                dv = float(np.real(dv))
                return sign * (float(np.real(self.z0)) - float(np.real(v)) / dv) if dv * -sign > 0 else math.inf
            res = minimize_scalar(f, bounds=(self.s[3 * i], self.s[3 * i + 2]), method="bounded",
                                  options={"xatol": 1e-12})
            candidate = sign * res.fun  # the bound at the refined s
            if (candidate > best) if side == "lower" else (candidate < best):
                best_s, best = float(res.x), candidate
        return best_s, best


def law1_basin(zdyn: ZeroDynamics, x_ref: float) -> tuple[float, float]:
    """Law 1's basin (sdot_k(1) whose next step completes) from conditions along s linear in zeta(0).

    zeta(s) = A(s) zeta0 + B(s) (law 1 is affine: A is the variational equation's d zeta / d zeta(0))
    must stay positive (else the robot falls back) and R_z(s), affine in zeta(s), too (else the foot
    takes off): each s bounds zeta0 on one side, and the basin is the intersection. The binding s is
    found on the grid and refined continuously (:class:`_Curve`). Returns (basin_min, basin_max) in
    sdot_k(1), NaNs if ``x_ref`` does not complete.
    """
    curve = _Curve(zdyn, x_ref)
    if curve.code != 0:
        return math.nan, math.nan
    lo, hi = 0.0, math.inf
    for quantity in ("zeta", "rz"):
        for side in ("lower", "upper"):
            _, bound = curve.binding(quantity, side)
            if math.isfinite(bound):
                lo, hi = (max(lo, bound), hi) if side == "lower" else (lo, min(hi, bound))
    if not lo < hi:
        return math.nan, math.nan
    return zdyn.alpha * math.sqrt(2.0 * lo), zdyn.alpha * math.sqrt(2.0 * hi)


EDGE_INSETS = (1e-6, 1e-10)  # relative: where each Newton step on a basin edge's condition starts


def edge_newton(zdyn: ZeroDynamics, x_edge: float, side: str):
    """A basin edge on the continuous zero dynamics: Newton on the condition that fails there (the
    minimum over s of zeta, or of R_z, is zero), from just inside the bracketing edge ``x_edge``
    (bisection on the step's outcome), the minimum located on the interpolants (:class:`_Curve`).
    On a complex-step zero dynamics the result is complex and its imaginary part carries the
    derivative of the edge (the implicit function theorem). ``side``: "lower" or "upper"."""
    real = zdyn.real()
    sign = 1.0 if side == "lower" else -1.0
    x_out = x_edge * (1.0 - sign * 1e-9)
    failure = Outcome(int(real.steps(np.array([x_out / real.alpha]))[0][0]))
    quantity = "rz" if failure == Outcome.TOOK_OFF else "zeta"
    x = x_edge
    for inset in EDGE_INSETS:  # each Newton step starts a little inside the basin, where the step completes
        x = x + sign * inset * float(np.real(x))
        inside = _Curve(real, float(np.real(x)))
        if inside.code != 0:
            return x
        s_bind, _ = inside.binding(quantity, side)
        curve = _Curve(zdyn, x) if zdyn.is_complex or np.iscomplexobj(x) else inside
        if not math.isfinite(s_bind) or curve.code != 0:
            return x
        _, dvalue = curve.at(quantity, s_bind)
        value = _minimum_value(curve, quantity, s_bind)
        x = x - value / (dvalue * x / zdyn.alpha_value ** 2)  # d/dx = d/dzeta(0) x / alpha^2
    return x


VERTEX_H = 1e-5  # the half-width in s of the parabola through the minimum (see _minimum_value)


def _minimum_value(curve: _Curve, quantity: str, s_bind: float):
    """The minimum over s of ``quantity`` near ``s_bind``, as the vertex of the parabola through
    s_bind - h, s_bind, s_bind + h.

    The value at s_bind alone would do for the real edge (s_bind is the minimiser to ~1e-9, and the
    value is stationary there), but not for its derivative: d/dtheta of the value at a fixed s is off by
    (d2 value / ds dtheta) (s_bind - s*), 2e-6 relative on law 1's upper edge. The vertex carries the
    motion of the minimiser, so the complex step differentiates the minimum itself. Where the minimum
    sits on an end of the step (no parabola), the end's value is the minimum and is differentiated as is.
    """
    h = VERTEX_H
    v0, _ = curve.at(quantity, s_bind)
    if not (curve.s[0] < s_bind - h and s_bind + h < curve.s[-1]):
        return v0
    vm, _ = curve.at(quantity, s_bind - h)
    vp, _ = curve.at(quantity, s_bind + h)
    curvature = vp - 2.0 * v0 + vm
    if not np.real(curvature) > 0.0:
        return v0
    return v0 - (vp - vm) ** 2 / (8.0 * curvature)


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
    codes, y, _ = zdyn.steps(x / zdyn.alpha, durations=False)
    ok = codes == 0
    nan = math.nan
    if not ok.any():
        return CycleSearch(Outcome.NO_STEP, nan, nan, nan, nan)
    g = np.where(ok, y - x, np.nan)
    law1 = zdyn.affine  # law 1's closed forms: a step affine in zeta(0)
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
            # the bisected edges refined on the continuous zero dynamics
            basin_min = float(np.real(edge_newton(zdyn, basin_min, "lower"))) if lo > 0 else basin_min
            basin_max = float(np.real(edge_newton(zdyn, basin_max, "upper"))) if hi < len(x) - 1 else basin_max
    if anchor is None:
        return CycleSearch(Outcome.NO_CYCLE, nan, nan, basin_min, basin_max, tuple(fixed), tuple(slopes))
    return CycleSearch(Outcome.CYCLE, float(anchor), float(slopes[fixed.index(anchor)]), basin_min, basin_max,
                       tuple(fixed), tuple(slopes))
