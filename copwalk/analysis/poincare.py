"""The Poincare analysis of both control laws (Sects. 3-5): fixed point, slope, basin, phase-plane
curves, the sampled return map and the admissible region, as one :class:`PoincareResult`.

The reduced model and the fixed-point search are :mod:`copwalk.problem.reduced`; this module runs
them over a :class:`copwalk.problem.Problem` and gathers what ``copwalk poincare`` reports and stores.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from copwalk.analysis.joints import JointReport, limits_of, path_range
from copwalk.config import Config, to_yaml
from copwalk.core import zero_dynamics as zd
from copwalk.core import zd_table as zt
from copwalk.core.laws import LAW_TRACK
from copwalk.outcomes import Outcome
from copwalk.problem import Problem
from copwalk.problem.laws import law_of
from copwalk.problem.reduced import SCAN_MAX, SCAN_MIN, ZeroDynamics, search_cycle

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.analysis.sensitivity import Sensitivity


@dataclass(frozen=True)
class PoincareResult:
    """Everything `copwalk poincare` reports and stores."""

    law: int
    kvs: float
    target: str
    alpha: float
    outcome: Outcome  # CYCLE, NO_CYCLE or NO_STEP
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
    sensitivity: "Sensitivity | None" = None  # derivatives by config key, if asked (poincare --sensitivity)
    config_yaml: str = ""
    joint_range: np.ndarray | None = None  # (5, 2) deg: q^d(s) over s in [0, 1] (None: from config_yaml)
    joint_limits: np.ndarray | None = None  # (5, 2) deg: robot.joint_limits (None: not set)

    @property
    def joints(self) -> JointReport:
        """The path's joint range against robot.joint_limits (a result read back from a file, which
        stores neither, recomputes both from its config)."""
        if self.joint_range is not None or not self.config_yaml:
            return JointReport(self.joint_range, self.joint_limits)
        import yaml

        from copwalk.config import config_from_dict

        cfg = config_from_dict(yaml.safe_load(self.config_yaml))
        return JointReport(path_range(Problem.from_config(cfg).reference.coeffs), limits_of(cfg.robot))

    @property
    def status(self) -> str:
        """The outcome's label: "cycle", "no_cycle" or "no_step"."""
        return self.outcome.label

    def summary(self) -> dict:
        """The JSON summary of `copwalk poincare --json`."""
        keys = ("law", "status", "fixed_point", "slope", "basin_min", "basin_max", "step_duration",
                "step_length", "mean_speed", "min_clearance", "min_rz", "max_friction", "cop_min", "cop_max", "max_torque")
        out = {k: _jsonable(getattr(self, k)) for k in keys}
        out["alpha"] = self.alpha
        out["fixed_points"] = [float(v) for v in self.fixed_points]
        out["slopes"] = [float(v) for v in self.slopes]
        law = law_of(self.law)
        out.update(law.parameters(self, None if all(hasattr(self, k) for k in law.keys) else self._control))
        out.update(self.joints.summary())
        return out

    @property
    def _control(self):
        """The config's control section (for a law parameter the result does not carry), or None."""
        if not self.config_yaml:
            return None
        import yaml

        from copwalk.config import config_from_dict

        return config_from_dict(yaml.safe_load(self.config_yaml)).control


def _jsonable(v):
    if isinstance(v, (np.floating, float)):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def admissible_region(zdyn: ZeroDynamics, sdot_max: float, n_s: int = 101, n_sdot: int = 121):
    """Where in the (s, sdot) plane the law can walk with the CoP on the foot and R_z > 0, as the law
    says (:meth:`copwalk.problem.laws.ControlLaw.admissible`). Returns (s (n_s,), sdot (n_sdot,), mask
    (n_s, n_sdot))."""
    t = np.real(zdyn.table)
    rows = np.unique(np.linspace(0, t.shape[0] - 1, n_s).round().astype(int))
    sdot = np.linspace(0.0, sdot_max, n_sdot)
    return t[rows, zt.C_S], sdot, law_of(zdyn.law).admissible(zdyn, rows, sdot)


def analyse(source: "Config | Problem", grid: int | None = None) -> PoincareResult:
    """The Poincare analysis of Sects. 3.3 and 5: fixed point, slope, basin, curves, return map.

    Raises :class:`copwalk.outcomes.NoCycleError` for law 2's cyclic target without a law-1 cycle.
    """
    problem = source if isinstance(source, Problem) else Problem.from_config(source)
    config = problem.config
    zdyn = problem.zero_dynamics(grid)
    fb = search_cycle(zdyn)
    rows = zdyn.table.shape[0]
    nan = math.nan
    metrics = dict(step_duration=nan, mean_speed=nan, min_rz=nan, max_friction=nan, cop_min=nan,
                   cop_max=nan, max_torque=nan)
    cycle = np.zeros((0, zd.N_RC_CURVE))
    if fb.outcome == Outcome.CYCLE:
        st = zdyn.step(fb.fixed_point / zdyn.alpha, record=True)
        cycle = st.curve[:, : zd.N_RC_CURVE].copy()
        metrics.update(step_duration=st.duration, mean_speed=float(problem.reference.step_length) / st.duration,
                       min_rz=st.min_rz, max_friction=st.max_friction, cop_min=st.cop_min,
                       cop_max=st.cop_max, max_torque=st.max_torque)
    # phase-plane family: sdot(0) spread around the basin (some fall back, some take off)
    n = config.analysis.phase_curves
    if math.isfinite(fb.basin_min):
        lo0, hi0 = fb.basin_min / zdyn.alpha, fb.basin_max / zdyn.alpha
        sdot0 = np.linspace(max(0.6 * lo0, 0.05), 1.15 * hi0, n)
    else:
        sdot0 = np.linspace(0.2, 6.0, n)
    curves = np.full((n, rows, zd.N_RC_CURVE), np.nan)
    outcomes = np.zeros(n, dtype=np.int64)
    for i, v in enumerate(sdot0):
        st = zdyn.step(float(v), record=True)
        curves[i] = st.curve[:, : zd.N_RC_CURVE]
        outcomes[i] = int(st.outcome)
    m = config.analysis.map_samples
    if math.isfinite(fb.basin_min):
        map_x = np.linspace(fb.basin_min, fb.basin_max, m)
    else:
        map_x = np.linspace(SCAN_MIN, SCAN_MAX, m)
    codes, map_y, _ = zdyn.steps(map_x / zdyn.alpha, durations=False)
    top = np.nanmax(curves[:, :, zd.RC_SDOT]) if np.isfinite(curves[:, :, zd.RC_SDOT]).any() else 6.0
    region_s, region_sdot, region = admissible_region(zdyn, 1.1 * top)
    return PoincareResult(
        law=zdyn.law, kvs=zdyn.kvs, target=zdyn.target, alpha=zdyn.alpha, outcome=fb.outcome,
        fixed_point=fb.fixed_point, slope=fb.slope, basin_min=fb.basin_min,
        basin_max=fb.basin_max, fixed_points=np.array(fb.fixed_points, float),
        slopes=np.array(fb.slopes, float), step_length=float(problem.reference.step_length),
        min_clearance=problem.reference.min_clearance,
        cycle=cycle, phase_sdot0=sdot0, phase_curves=curves, phase_outcomes=outcomes,
        map_x=map_x, map_y=map_y, map_outcomes=codes, region_s=region_s, region_sdot=region_sdot,
        region=region, config_yaml=to_yaml(config), joint_range=path_range(problem.reference.coeffs),
        joint_limits=limits_of(config.robot), **metrics,
    )


def law1_step_quadrature(config: "Config", zeta0: float, epsabs: float = 1e-13) -> float:
    """zeta(1) of law 1 from two quadratures, independent of the tables' RK4 (Sect. 3.3 cross-check).

    With zeta = sdot^2 / 2, (25) is linear: zeta' = -P(s) zeta - Q(s), P = 2 (A0 + l Al) / D,
    Q = (G0 + l Gl) / D, so zeta(1) = e^{-I(1)} (zeta0 - int_0^1 e^{I(s)} Q(s) ds), I(s) = int_0^s P.
    The integrands call the model directly at each s.
    """
    from scipy import integrate

    problem = Problem.from_config(config)
    ref = problem.reference
    points = list(ref.breaks)
    lp = problem.sibling(LAW_TRACK).lp

    def coeffs(s: float):
        row = zt.build_table(problem.pc, ref.coeffs, problem.cop, lp, np.array([s, s, s]))[0]
        l = row[zt.C_LD]
        den = row[zt.C_D0] + l * row[zt.C_DL]
        return 2.0 * (row[zt.C_A0] + l * row[zt.C_AL]) / den, (row[zt.C_G0] + l * row[zt.C_GL]) / den

    def big_i(s: float) -> float:
        inner = [p for p in points if p < s]
        return integrate.quad(lambda u: coeffs(u)[0], 0.0, s, epsabs=epsabs, epsrel=1e-13, limit=200,
                              points=inner or None)[0]

    i1 = big_i(1.0)
    outer = integrate.quad(lambda s: math.exp(big_i(s)) * coeffs(s)[1], 0.0, 1.0, epsabs=epsabs,
                           epsrel=1e-13, limit=200, points=points or None)[0]
    return math.exp(-i1) * (zeta0 - outer)
