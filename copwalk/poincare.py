"""Zero dynamics, Poincare return map, fixed point, slope and basin of both control laws (Sects. 3-5).

With the joints on the path, one step maps sdot(0) to sdot(1) through the zero dynamics (25) (law 1)
or (28)-(31) (law 2); the impact gives sdot_{k+1}(0) = sdot_k(1) / alpha, so the return map is
phi: sdot_k(1) -> sdot_{k+1}(1). Its fixed point is the cyclic gait and |phi'| there its rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, asdict
from typing import TYPE_CHECKING

import numpy as np
from scipy import integrate, optimize

from copwalk.core import zero_dynamics as zd
from copwalk.model import Biped
from copwalk.outcomes import Outcome
from copwalk.reference import ReferencePath, build_reference

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config

# sdot_k(1) scanned for the basin and the fixed point (1/s); the bracket is then refined by bisection
SCAN_MIN = 0.02
SCAN_MAX = 60.0
SCAN_POINTS = 400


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
    curve: np.ndarray | None = None  # (rows, N_REC): s, sdot, sddot, l, R_z, R_x, t


@dataclass(frozen=True)
class ZeroDynamics:
    """The tabulated zero dynamics of one path, profile and control law."""

    table: np.ndarray
    law: int
    kvs: float
    l_min: float
    l_max: float
    alpha: float
    sdot_c: np.ndarray  # law 2 target at the table points (zeros for law 1)
    dsdot_c: np.ndarray
    reference: ReferencePath = field(repr=False)
    target: str = "none"

    def step(self, sdot0: float, record: bool = False) -> Step:
        code, s_ev, zeta1, t, min_rz, fric, tq, lo, hi, rec = zd.run_step(
            self.table, self.law, 0.5 * sdot0 * sdot0, self.sdot_c, self.dsdot_c, self.kvs,
            self.l_min, self.l_max, record,
        )
        outcome = Outcome(code)
        sdot1 = math.sqrt(2.0 * zeta1) if outcome == Outcome.COMPLETED else math.nan
        return Step(outcome, s_ev, sdot0, sdot1, t, min_rz, fric, tq, lo, hi, rec if record else None)

    def steps(self, sdot0s: np.ndarray):
        """Outcome codes and sdot(1) for many sdot(0) (one jitted call)."""
        z0 = 0.5 * np.asarray(sdot0s, float) ** 2
        codes, _, z1, dur = zd.step_batch(self.table, self.law, z0, self.sdot_c, self.dsdot_c, self.kvs,
                                          self.l_min, self.l_max)
        sdot1 = np.where(codes == 0, np.sqrt(np.abs(2.0 * z1)), np.nan)
        return codes, sdot1, dur

    def return_map(self, sdot_end) -> np.ndarray:
        """phi(sdot_k(1)) = sdot_{k+1}(1), nan where the step fails."""
        x = np.atleast_1d(np.asarray(sdot_end, float))
        return self.steps(x / self.alpha)[1]


def zero_dynamics(config: "Config", law: int | None = None, grid: int | None = None) -> ZeroDynamics:
    """Tabulate the zero dynamics of ``config`` (law from the config unless given)."""
    biped = Biped.from_config(config)
    ref = build_reference(config, biped)
    s_points, l_points = ref.grid(grid or config.analysis.grid)
    table = zd.build_table(biped.params, ref.coeffs, s_points, l_points)
    law = law or config.control.law
    _, l_min, l_max = biped.foot
    zeros = np.zeros(table.shape[0])
    law1 = ZeroDynamics(table, 1, 0.0, l_min, l_max, ref.alpha, zeros, zeros, ref)
    if law == 1:
        return law1
    target = config.control.target
    if isinstance(target, str):  # "cyclic": law 1's cycle for the same path and profile
        analysis = _fixed_point_and_basin(law1)
        if analysis["status"] != "cycle":
            raise NoCycleError("control.target: law 2's target is law 1's cycle, but law 1 has no cycle "
                               "for this path and CoP profile; give a constant target instead")
        cyc = law1.step(analysis["fixed_point"] / ref.alpha, record=True).curve
        sdot_c = cyc[:, zd.R_SDOT].copy()
        dsdot_c = cyc[:, zd.R_SDDOT] / sdot_c
        label = "cyclic"
    else:
        sdot_c = np.full(table.shape[0], float(target))
        dsdot_c = zeros.copy()
        label = f"{float(target):g}"
    return ZeroDynamics(table, 2, float(config.control.kvs), l_min, l_max, ref.alpha,
                        np.ascontiguousarray(sdot_c), np.ascontiguousarray(dsdot_c), ref, label)


class NoCycleError(ValueError):
    """Law 2's cyclic target needs a law-1 cycle that does not exist."""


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


def _fixed_point_and_basin(zdyn: ZeroDynamics) -> dict:
    x = np.geomspace(SCAN_MIN, SCAN_MAX, SCAN_POINTS)
    codes, y, _ = zdyn.steps(x / zdyn.alpha)
    ok = codes == 0
    out = {"status": "no_step", "fixed_point": math.nan, "slope": math.nan, "basin_min": math.nan,
           "basin_max": math.nan, "fixed_points": [], "slopes": []}
    if not ok.any():
        return out
    g = np.where(ok, y - x, np.nan)
    fixed = []
    for i in range(len(x) - 1):
        if ok[i] and ok[i + 1] and np.sign(g[i]) != np.sign(g[i + 1]):
            root = optimize.brentq(lambda v: zdyn.return_map(v)[0] - v, x[i], x[i + 1], xtol=1e-14, rtol=1e-14)
            fixed.append(root)
    slopes = [_slope(zdyn, r) for r in fixed]
    # the run of completing values that contains the (first stable) fixed point, or the largest run
    stable = [r for r, d in zip(fixed, slopes) if abs(d) < 1.0]
    anchor = stable[0] if stable else (fixed[0] if fixed else None)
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
    basin_min = _bisect_outcome(zdyn, x[lo], x[lo - 1]) if lo > 0 else x[lo]
    basin_max = _bisect_outcome(zdyn, x[hi], x[hi + 1]) if hi < len(x) - 1 else x[hi]
    out.update(basin_min=float(basin_min), basin_max=float(basin_max), fixed_points=fixed, slopes=slopes)
    if anchor is not None:
        out.update(status="cycle", fixed_point=float(anchor), slope=float(slopes[fixed.index(anchor)]))
    else:
        out["status"] = "no_cycle"
    return out


def _slope(zdyn: ZeroDynamics, x: float) -> float:
    """phi'(x) by central differences."""
    h = 1e-5 * x
    y = zdyn.return_map(np.array([x - h, x + h]))
    return float((y[1] - y[0]) / (2.0 * h))


@dataclass(frozen=True)
class PoincareResult:
    """Everything `copwalk poincare` reports and stores."""

    law: int
    kvs: float
    target: str
    alpha: float
    status: str  # "cycle", "no_cycle" or "no_step"
    fixed_point: float  # sdot_c(1), 1/s
    slope: float  # Delta = phi'(sdot_c(1))
    basin_min: float  # smallest sdot_k(1) whose next step completes
    basin_max: float
    fixed_points: np.ndarray
    slopes: np.ndarray
    step_duration: float
    step_length: float
    mean_speed: float  # step length / step duration
    min_clearance: float  # swing-foot height above the impact surface on s in [0.1, 0.9], m
    min_rz: float
    max_friction: float
    cop_min: float
    cop_max: float
    max_torque: float
    cycle: np.ndarray  # (rows, N_REC) recorded cycle step (empty if none)
    phase_sdot0: np.ndarray  # (n,) sdot(0) of the phase-plane curves
    phase_curves: np.ndarray  # (n, rows, N_REC)
    phase_outcomes: np.ndarray  # (n,) Outcome codes
    map_x: np.ndarray  # sdot_k(1)
    map_y: np.ndarray  # phi(sdot_k(1)), nan where the step fails
    map_outcomes: np.ndarray
    region_s: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (n_s,)
    region_sdot: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (n_sdot,)
    region: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), bool))  # (n_s, n_sdot) admissible
    floquet: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))  # full-order multipliers, if any
    config_yaml: str = ""

    def summary(self) -> dict:
        """The JSON summary of `copwalk poincare --json`."""
        keys = ("law", "status", "fixed_point", "slope", "basin_min", "basin_max", "step_duration",
                "step_length", "mean_speed", "min_clearance", "min_rz", "max_friction", "cop_min", "cop_max", "max_torque")
        out = {k: _jsonable(getattr(self, k)) for k in keys}
        out["alpha"] = self.alpha
        out["fixed_points"] = [float(v) for v in self.fixed_points]
        out["slopes"] = [float(v) for v in self.slopes]
        if self.law == 2:
            out["kvs"] = self.kvs
            out["target"] = self.target
        return out


def _jsonable(v):
    if isinstance(v, (np.floating, float)):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def admissible_region(zdyn: ZeroDynamics, sdot_max: float, n_s: int = 101, n_sdot: int = 121):
    """Where in the (s, sdot) plane the CoP can stay on the foot with R_z > 0.

    On the path, R_z(l) = (El D0 - Dl E0) / (D0 + l Dl) with E0 = A0 sdot^2 + G0, El = Al sdot^2 + Gl:
    the numerator does not depend on l. Law 1 needs R_z(l^d(s)) > 0; law 2 needs some l in
    ]-l_min, l_max[ with R_z(l) > 0, i.e. a denominator of the numerator's sign somewhere on the foot.
    Returns (s (n_s,), sdot (n_sdot,), mask (n_s, n_sdot)).
    """
    t = zdyn.table
    rows = np.unique(np.linspace(0, t.shape[0] - 1, n_s).round().astype(int))
    s = t[rows, zd.C_S]
    sdot = np.linspace(0.0, sdot_max, n_sdot)
    sd2 = sdot[None, :] ** 2
    col = lambda c: t[rows, c][:, None]  # noqa: E731
    e0 = col(zd.C_A0) * sd2 + col(zd.C_G0)
    el = col(zd.C_AL) * sd2 + col(zd.C_GL)
    num = el * col(zd.C_D0) - col(zd.C_DL) * e0
    if zdyn.law == 1:
        mask = num / (col(zd.C_D0) + col(zd.C_LD) * col(zd.C_DL)) > 0.0
    else:
        mask = np.zeros(num.shape, bool)
        for l in np.linspace(-zdyn.l_min, zdyn.l_max, 61)[1:-1]:
            mask |= num / (col(zd.C_D0) + l * col(zd.C_DL)) > 0.0
    return s, sdot, mask


def analyse(config: "Config", zdyn: ZeroDynamics | None = None) -> PoincareResult:
    """The Poincare analysis of Sects. 3.3 and 5: fixed point, slope, basin, curves, return map."""
    from copwalk.config import to_yaml

    zdyn = zdyn or zero_dynamics(config)
    fb = _fixed_point_and_basin(zdyn)
    rows = zdyn.table.shape[0]
    nan = math.nan
    metrics = dict(step_duration=nan, mean_speed=nan, min_rz=nan, max_friction=nan, cop_min=nan,
                   cop_max=nan, max_torque=nan)
    cycle = np.zeros((0, zd.N_REC))
    if fb["status"] == "cycle":
        st = zdyn.step(fb["fixed_point"] / zdyn.alpha, record=True)
        cycle = st.curve
        metrics.update(step_duration=st.duration, mean_speed=zdyn.reference.step_length / st.duration,
                       min_rz=st.min_rz, max_friction=st.max_friction, cop_min=st.cop_min,
                       cop_max=st.cop_max, max_torque=st.max_torque)
    # phase-plane family: sdot(0) spread around the basin (some fall back, some take off)
    n = config.analysis.phase_curves
    if math.isfinite(fb["basin_min"]):
        lo0, hi0 = fb["basin_min"] / zdyn.alpha, fb["basin_max"] / zdyn.alpha
        sdot0 = np.linspace(max(0.6 * lo0, 0.05), 1.15 * hi0, n)
    else:
        sdot0 = np.linspace(0.2, 6.0, n)
    curves = np.full((n, rows, zd.N_REC), np.nan)
    outcomes = np.zeros(n, dtype=np.int64)
    for i, v in enumerate(sdot0):
        st = zdyn.step(float(v), record=True)
        curves[i] = st.curve
        outcomes[i] = int(st.outcome)
    m = config.analysis.map_samples
    if math.isfinite(fb["basin_min"]):
        map_x = np.linspace(fb["basin_min"], fb["basin_max"], m)
    else:
        map_x = np.linspace(SCAN_MIN, SCAN_MAX, m)
    codes, map_y, _ = zdyn.steps(map_x / zdyn.alpha)
    top = np.nanmax(curves[:, :, zd.R_SDOT]) if np.isfinite(curves[:, :, zd.R_SDOT]).any() else 6.0
    region_s, region_sdot, region = admissible_region(zdyn, 1.1 * top)
    return PoincareResult(
        law=zdyn.law, kvs=zdyn.kvs, target=zdyn.target, alpha=zdyn.alpha, status=fb["status"],
        fixed_point=fb["fixed_point"], slope=fb["slope"], basin_min=fb["basin_min"],
        basin_max=fb["basin_max"], fixed_points=np.array(fb["fixed_points"], float),
        slopes=np.array(fb["slopes"], float), step_length=zdyn.reference.step_length,
        min_clearance=zdyn.reference.min_clearance,
        cycle=cycle, phase_sdot0=sdot0, phase_curves=curves, phase_outcomes=outcomes,
        map_x=map_x, map_y=map_y, map_outcomes=codes, region_s=region_s, region_sdot=region_sdot,
        region=region, config_yaml=to_yaml(config), **metrics,
    )


def law1_step_quadrature(config: "Config", zeta0: float, epsabs: float = 1e-13) -> float:
    """zeta(1) of law 1 from two quadratures, independent of the tables' RK4 (Sect. 3.3 cross-check).

    With zeta = sdot^2 / 2, (25) is linear: zeta' = -P(s) zeta - Q(s), P = 2 (A0 + l Al) / D,
    Q = (G0 + l Gl) / D, so zeta(1) = e^{-I(1)} (zeta0 - int_0^1 e^{I(s)} Q(s) ds), I(s) = int_0^s P.
    The integrands call the model directly at each s.
    """
    biped = Biped.from_config(config)
    ref = build_reference(config, biped)
    points = list(ref.cop.jumps)

    def coeffs(s: float):
        row = zd.build_table(biped.params, ref.coeffs, np.array([s]), np.array([float(ref.cop(s))]))[0]
        l = row[zd.C_LD]
        den = row[zd.C_D0] + l * row[zd.C_DL]
        return 2.0 * (row[zd.C_A0] + l * row[zd.C_AL]) / den, (row[zd.C_G0] + l * row[zd.C_GL]) / den

    def big_i(s: float) -> float:
        inner = [p for p in points if p < s]
        return integrate.quad(lambda u: coeffs(u)[0], 0.0, s, epsabs=epsabs, epsrel=1e-13, limit=200,
                              points=inner or None)[0]

    i1 = big_i(1.0)
    outer = integrate.quad(lambda s: math.exp(big_i(s)) * coeffs(s)[1], 0.0, 1.0, epsabs=epsabs,
                           epsrel=1e-13, limit=200, points=points or None)[0]
    return math.exp(-i1) * (zeta0 - outer)
