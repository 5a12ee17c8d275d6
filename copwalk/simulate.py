"""Full-order walking simulation: the closed loop of Sects. 3.2 and 4 on the plant of Sect. 6.

>>> from copwalk import load_config
>>> from copwalk.simulate import simulate
>>> sim = simulate(load_config())                 # the paper's Fig. 7 run: law 1, 20 steps
>>> sim.outcome, sim.steps_completed, sim.sdot_end[-1]
>>> quick = simulate(cfg, steps=5, record=False)  # no time series (sweeps)

The controller computes with the nominal model (``Biped.from_config(cfg)``), the plant integrates
with the plant vector (``plant=True``, i.e. with ``plant_error``); the reported CoP and reaction are
the plant's. The run starts on the path at s = 0 with sdot(0) = ``sim.speed_factor`` x the reduced
model's cyclic sdot(0) (its fixed point sdot_c(1) / alpha), plus ``sim.joint_offset`` and
``sim.velocity_error``. It ends after ``sim.steps`` impacts, or earlier with an outcome
(:class:`copwalk.outcomes.Outcome`): failure is data, nothing here raises on physics. The numerics are
:mod:`copwalk.core.hybrid`; docs/simulation.md describes the loop, the integrator and the choices.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from copwalk.core import hybrid as hy
from copwalk.outcomes import Outcome

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config
    from copwalk.poincare import ZeroDynamics

# choices of the closed loop that are not configuration keys (docs/simulation.md)
DELTA = 1e-4  # rad: sign(x)|x|^a regularised as x (x^2 + DELTA^2)^((a-1)/2)
SCUFF_S = 0.9  # a touch-down of the swing foot before this s is a scuff
MISSED_S = 1.2  # no impact by this s: guard missed
COP_TOL = 1e-6  # m: the CoP may exceed the foot by this much (law 2 puts it exactly on the edge)
SING_TOL = 1e-6  # |D| / (|N0 + l Nl| |q'|) of eq. (22) below which law 1 is singular
MAX_STEPS = 5_000_000  # integrator steps per run before giving up (NOT_FINITE)

# per-step table: (field, column of copwalk.core.hybrid, units, description)
STEP_FIELDS = (
    ("number", hy.T_STEP, "", "step number, 1-based"),
    ("t_start", hy.T_T0, "s", "time the step began"),
    ("sdot_start", hy.T_SD0, "1/s", "sdot at the start of the step (s = 0)"),
    ("t_impact", hy.T_TIMPACT, "s", "impact time (NaN if the step did not complete)"),
    ("duration", hy.T_DURATION, "s", "step duration (until the impact or the end of the run)"),
    ("sdot_end", hy.T_SD1, "1/s", "sdot_k(1): sdot just before the impact"),
    ("s_end", hy.T_S1, "", "s at the impact"),
    ("impulse_x", hy.T_IX, "N s", "impact impulse I_R2 on the new stance foot, x"),
    ("impulse_z", hy.T_IZ, "N s", "impact impulse I_R2, z (> 0 for a valid impact)"),
    ("takeoff_velocity", hy.T_VOLD, "m/s", "vertical velocity of the leaving ankle just after the impact"),
    ("min_rz", hy.T_MINRZ, "N", "minimum normal reaction R_z"),
    ("max_friction", hy.T_MAXFRIC, "", "maximum |R_x / R_z| (friction coefficient needed)"),
    ("cop_min", hy.T_COPMIN, "m", "minimum CoP l (plant) during the step"),
    ("cop_max", hy.T_COPMAX, "m", "maximum CoP l (plant) during the step"),
    ("max_torque", hy.T_MAXTQ, "N m", "maximum |Gamma_i| over the joints"),
    ("work", hy.T_WORK, "J", "work of the torques over the step (integral of Gamma . dq)"),
    ("impact_loss", hy.T_LOSS, "J", "kinetic energy lost at the impact"),
    ("energy_start", hy.T_E0, "J", "mechanical energy at the start (potential from the ground)"),
    ("energy_end", hy.T_E1, "J", "mechanical energy just before the impact"),
    ("error_start", hy.T_ERR0, "rad", "max |q - q^d(s)| at the start of the step"),
    ("error_end", hy.T_ERR1, "rad", "max |q - q^d(s)| just before the impact (or at the end)"),
    ("ankle_x", hy.T_ANKLE_X, "m", "world x of the stance ankle during the step"),
    ("ankle_z", hy.T_ANKLE_Z, "m", "world z of the stance ankle during the step"),
    ("step_length", hy.T_LENGTH, "m", "swing-ankle x relative to the stance ankle at the impact"),
)


@dataclass(frozen=True)
class StepTable:
    """One row per step begun (the last one may be the step in which the run failed)."""

    number: np.ndarray
    t_start: np.ndarray
    sdot_start: np.ndarray
    t_impact: np.ndarray
    duration: np.ndarray
    sdot_end: np.ndarray
    s_end: np.ndarray
    impulse_x: np.ndarray
    impulse_z: np.ndarray
    takeoff_velocity: np.ndarray
    min_rz: np.ndarray
    max_friction: np.ndarray
    cop_min: np.ndarray
    cop_max: np.ndarray
    max_torque: np.ndarray
    work: np.ndarray
    impact_loss: np.ndarray
    energy_start: np.ndarray
    energy_end: np.ndarray
    error_start: np.ndarray
    error_end: np.ndarray
    ankle_x: np.ndarray
    ankle_z: np.ndarray
    step_length: np.ndarray

    @classmethod
    def from_array(cls, table: np.ndarray) -> "StepTable":
        values = {name: np.ascontiguousarray(table[:, col]) for name, col, _, _ in STEP_FIELDS}
        values["number"] = values["number"].astype(np.int64)
        return cls(**values)

    def __len__(self) -> int:
        return len(self.number)


@dataclass(frozen=True)
class Simulation:
    """A full-order run: outcome, per-step table and (unless ``record=False``) the time series.

    Times in s, angles in rad, velocities in rad/s, torques in N m, lengths in m, forces in N.
    Time series have one row per recorded point: the start of each step, every accepted integrator
    step and every event (an impact gives two rows at the same t: before, with the old step number,
    and after, relabelled, with the new one).
    """

    outcome: Outcome
    outcome_time: float  # s
    outcome_step: int  # 1-based step in which the run ended (the last step if COMPLETED)
    outcome_s: float  # s where it ended (at the last impact if COMPLETED)
    steps_requested: int
    steps_completed: int
    sdot_end: np.ndarray  # sdot_k(1) of each completed step, 1/s
    steps: StepTable
    t: np.ndarray
    q: np.ndarray  # (n, 5)
    dq: np.ndarray
    ddq: np.ndarray
    torque: np.ndarray  # (n, 5)
    cop: np.ndarray  # plant CoP l, m
    reaction: np.ndarray  # (n, 2) plant R = (R_x, R_z), N
    s: np.ndarray
    ds: np.ndarray  # sdot
    step: np.ndarray  # step number of each row
    work: np.ndarray  # work of the torques since the step began, J
    law: int
    alpha: float
    sdot0: float  # initial sdot(0)
    cycle_sdot_end: float  # the reduced model's fixed point sdot_c(1)
    final_state: np.ndarray  # (13,) q, dq, s, sdot, W at the end (post-impact if COMPLETED)
    rhs_evaluations: int
    accepted_steps: int
    rejected_steps: int
    config_yaml: str = field(default="", repr=False)

    # ---- derived metrics --------------------------------------------------------------------
    @property
    def completed(self) -> StepTable:
        """The rows of the completed steps."""
        n = self.steps_completed
        return StepTable(**{f.name: getattr(self.steps, f.name)[:n] for f in dataclasses.fields(StepTable)})

    @property
    def distance(self) -> float:
        """Distance walked by the completed steps, m."""
        return float(np.sum(self.steps.step_length[: self.steps_completed]))

    @property
    def mean_speed(self) -> float:
        """Distance of the completed steps over the time to the last impact, m/s (NaN if none)."""
        n = self.steps_completed
        if n == 0:
            return math.nan
        return self.distance / float(self.steps.t_impact[n - 1] - self.steps.t_start[0])

    def _over_steps(self, name: str, fn) -> float:
        v = getattr(self.steps, name)
        v = v[np.isfinite(v)]
        return float(fn(v)) if v.size else math.nan

    @property
    def cop_min(self) -> float:
        return self._over_steps("cop_min", np.min)

    @property
    def cop_max(self) -> float:
        return self._over_steps("cop_max", np.max)

    @property
    def max_torque(self) -> float:
        return self._over_steps("max_torque", np.max)

    @property
    def friction_needed(self) -> float:
        """max |R_x / R_z| over the run."""
        return self._over_steps("max_friction", np.max)

    @property
    def min_rz(self) -> float:
        return self._over_steps("min_rz", np.min)

    def convergence_step(self, rtol: float = 1e-3) -> int | None:
        """First completed step k from which every sdot_j(1), j >= k, is within ``rtol`` of the last.

        None if fewer than two steps completed, or if only the last step is within ``rtol`` of itself
        (the run ended before it settled).
        """
        v = self.sdot_end
        if len(v) < 2:
            return None
        close = np.abs(v / v[-1] - 1.0) <= rtol
        k = len(v)
        while k > 0 and close[k - 1]:
            k -= 1
        return k + 1 if k + 1 < len(v) else None

    def summary(self) -> dict:
        """The JSON summary of `copwalk simulate --json`."""
        out = {
            "outcome": self.outcome.label,
            "message": self.outcome.message,
            "outcome_time": _num(self.outcome_time),
            "outcome_step": int(self.outcome_step),
            "outcome_s": _num(self.outcome_s),
            "steps": int(self.steps_completed),
            "steps_requested": int(self.steps_requested),
            "law": int(self.law),
            "sdot0": _num(self.sdot0),
            "cycle_sdot_end": _num(self.cycle_sdot_end),
            "sdot_end": [float(v) for v in self.sdot_end],
            "step_duration": [_num(v) for v in self.steps.duration[: self.steps_completed]],
            "convergence_step": self.convergence_step(),
            "mean_speed": _num(self.mean_speed),
            "cop_min": _num(self.cop_min),
            "cop_max": _num(self.cop_max),
            "max_torque": _num(self.max_torque),
            "friction_needed": _num(self.friction_needed),
            "min_rz": _num(self.min_rz),
            "rhs_evaluations": int(self.rhs_evaluations),
        }
        return out


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


# ---------------------------------------------------------------------------------------------------
# setting a run up


@dataclass(frozen=True)
class SimulationSetup:
    """Everything the kernel :func:`copwalk.core.hybrid.simulate_steps` needs, from one config."""

    x0: np.ndarray  # (13,) initial state
    pc: np.ndarray  # controller's parameter vector
    pp: np.ndarray  # plant's parameter vector
    coeffs: np.ndarray  # q^d(s) polynomial coefficients (5, 5)
    ctrl: np.ndarray  # control vector (copwalk.core.hybrid.K_*)
    cop_s: np.ndarray  # l^d(s) knots (or breakpoints)
    cop_l: np.ndarray
    tgt_s: np.ndarray  # law 2's sdot_c(s) table (empty for law 1)
    tgt_v: np.ndarray
    tgt_d: np.ndarray
    steps: int
    rtol: float
    atol: float
    max_time: float
    law: int
    alpha: float
    sdot0: float
    cycle_sdot_end: float
    reduced: "ZeroDynamics" = field(repr=False, default=None)
    config_yaml: str = field(repr=False, default="")

    def replace(self, **changes) -> "SimulationSetup":
        return dataclasses.replace(self, **changes)

    def with_ctrl(self, **values) -> "SimulationSetup":
        """A copy with control-vector entries changed, e.g. ``with_ctrl(K_IMPACT_H=-0.05)``."""
        ctrl = self.ctrl.copy()
        for key, value in values.items():
            ctrl[getattr(hy, key)] = value
        return self.replace(ctrl=ctrl)

    def state(self, q, dq, s: float = 0.0) -> np.ndarray:
        """A full state (q, dq, s, sdot) with sdot the least-squares projection of dq on q'(s)."""
        x = np.zeros(hy.N_X)
        x[hy.X_Q : hy.X_Q + 5] = q
        x[hy.X_DQ : hy.X_DQ + 5] = dq
        x[hy.X_S] = s
        _, d1, _ = _path_point(self.coeffs, s)
        x[hy.X_SD] = float(d1 @ np.asarray(dq, float) / (d1 @ d1))
        return x


def _path_point(coeffs, s):
    from copwalk.core.path import path_point

    return path_point(coeffs, float(s))


def reduced_cycle(zdyn: "ZeroDynamics") -> tuple[float, float]:
    """(fixed point sdot_c(1), slope) of the reduced return map; NaNs if there is none.

    The first stable fixed point found on a geometric scan of sdot_k(1), refined by Brent's method
    (the same search as `copwalk poincare`).
    """
    from scipy import optimize

    x = np.geomspace(0.02, 60.0, 400)
    codes, y, _ = zdyn.steps(x / zdyn.alpha)
    ok = codes == 0
    g = y - x
    roots = []
    for i in range(len(x) - 1):
        if ok[i] and ok[i + 1] and np.sign(g[i]) != np.sign(g[i + 1]):
            roots.append(optimize.brentq(lambda v: zdyn.return_map(v)[0] - v, x[i], x[i + 1],
                                         xtol=1e-14, rtol=1e-14))
    best = (math.nan, math.nan)
    for r in roots:
        h = 1e-5 * r
        yy = zdyn.return_map(np.array([r - h, r + h]))
        slope = float((yy[1] - yy[0]) / (2 * h))
        if math.isnan(best[0]):
            best = (r, slope)
        if abs(slope) < 1.0:
            return r, slope
    return best


@functools.lru_cache(maxsize=16)
def _reduced_model_cached(robot, path, cop, law, kvs, target, grid, cfg) -> tuple:
    from copwalk.poincare import zero_dynamics

    zdyn = zero_dynamics(cfg.cfg)
    return zdyn, reduced_cycle(zdyn)[0]


def _reduced_model(cfg: "Config"):
    """(ZeroDynamics, fixed point) of the controller's reduced model, cached on the config sections
    it depends on (robot, path, cop, law, kvs, target, grid), so that a sweep over the plant error or
    the initial state tabulates it once per process."""
    c = cfg.control
    key = (cfg.robot, cfg.path, cfg.cop, c.law, c.kvs, c.target, cfg.analysis.grid)
    return _reduced_model_cached(*key, _Unhashed(cfg))


class _Unhashed:
    """Carries the config through lru_cache without being part of the key."""

    __slots__ = ("cfg",)

    def __init__(self, cfg):
        self.cfg = cfg

    def __hash__(self):
        return 0

    def __eq__(self, other):
        return isinstance(other, _Unhashed)


class NoCycle(Exception):
    """The reduced model has no cyclic gait, so sim.speed_factor has nothing to scale."""


def prepare(cfg: "Config", steps: int | None = None, zdyn: "ZeroDynamics | None" = None) -> SimulationSetup:
    """The kernel inputs of ``cfg``: parameter vectors, path, CoP profile, law-2 target, x0.

    Raises :class:`copwalk.reference.PathError` for an inadmissible path and :class:`NoCycle` (or
    :class:`copwalk.poincare.NoCycleError`) when the reduced model has no cycle.
    """
    from copwalk.config import to_yaml
    from copwalk.core import zero_dynamics as zdk
    from copwalk.model import Biped

    if zdyn is None:
        zdyn, fixed_point = _reduced_model(cfg)
    else:
        fixed_point, _ = reduced_cycle(zdyn)
    ref = zdyn.reference
    pc = Biped.from_config(cfg).params
    pp = Biped.from_config(cfg, plant=True).params
    law = int(zdyn.law)
    if not math.isfinite(fixed_point):
        raise NoCycle(f"law {law}: the reduced return map has no fixed point, so the initial "
                      "sdot(0) = sim.speed_factor x cyclic sdot(0) is undefined")
    cop = ref.cop
    if cop.kind == "piecewise_constant":
        cop_kind, cop_s, cop_l = 1, cop.s, cop.l
    else:
        cop_kind, cop_s, cop_l = 0, cop.s, cop.l
    if law == 2:
        s_tab = zdyn.table[:, zdk.C_S]
        keep = np.concatenate([[True], np.diff(s_tab) > 0.0])
        tgt_s, tgt_v, tgt_d = s_tab[keep], zdyn.sdot_c[keep], zdyn.dsdot_c[keep]
    else:
        tgt_s = tgt_v = tgt_d = np.zeros(0)
    nominal = bool(np.array_equal(pc, pp))
    ctrl = hy.control_vector(law, cfg.control.epsilon, cfg.control.nu, cfg.control.kvs, ref.impact_height,
                             delta=DELTA, scuff_s=SCUFF_S, missed_s=MISSED_S, cop_tol=COP_TOL,
                             sing_tol=SING_TOL, cop_kind=cop_kind, nominal=nominal, max_steps=MAX_STEPS)
    sim = cfg.sim
    sdot0 = sim.speed_factor * fixed_point / zdyn.alpha
    q0, d1, _ = ref.point(0.0)
    x0 = np.zeros(hy.N_X)
    x0[hy.X_Q : hy.X_Q + 5] = q0 + np.radians(sim.joint_offset)
    x0[hy.X_DQ : hy.X_DQ + 5] = d1 * sdot0 + np.radians(sim.velocity_error)
    x0[hy.X_SD] = sdot0
    f64 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    return SimulationSetup(
        x0=x0, pc=pc, pp=pp, coeffs=f64(ref.coeffs), ctrl=ctrl, cop_s=f64(cop_s), cop_l=f64(cop_l),
        tgt_s=f64(tgt_s), tgt_v=f64(tgt_v), tgt_d=f64(tgt_d), steps=int(steps or sim.steps),
        rtol=float(sim.rtol), atol=float(sim.atol), max_time=float(sim.max_time), law=law,
        alpha=float(zdyn.alpha), sdot0=float(sdot0), cycle_sdot_end=float(fixed_point), reduced=zdyn,
        config_yaml=to_yaml(cfg),
    )


def run(setup: SimulationSetup, record: bool = True, x0: np.ndarray | None = None,
        steps: int | None = None) -> Simulation:
    """Run the kernel on a prepared setup (optionally from another state or for another count)."""
    x0 = setup.x0 if x0 is None else np.ascontiguousarray(x0, dtype=np.float64)
    n = int(setup.steps if steps is None else steps)
    code, t, step, s_end, x_end, _, table, rec, counts = hy.simulate_steps(
        x0, 0.0, np.zeros(2), setup.pc, setup.pp, setup.coeffs, setup.ctrl, setup.cop_s, setup.cop_l,
        setup.tgt_s, setup.tgt_v, setup.tgt_d, n, setup.rtol, setup.atol, setup.max_time, bool(record),
    )
    outcome = Outcome(int(code))
    steps_table = StepTable.from_array(table)
    done = int(np.sum(np.isfinite(steps_table.t_impact)))
    cols = rec  # (N_R, points): each series is a view of its rows
    return Simulation(
        outcome=outcome, outcome_time=float(t), outcome_step=int(step), outcome_s=float(s_end),
        steps_requested=n, steps_completed=done, sdot_end=steps_table.sdot_end[:done].copy(),
        steps=steps_table, t=cols[hy.R_T], q=cols[hy.R_Q : hy.R_Q + 5].T, dq=cols[hy.R_DQ : hy.R_DQ + 5].T,
        ddq=cols[hy.R_DDQ : hy.R_DDQ + 5].T, torque=cols[hy.R_TQ : hy.R_TQ + 5].T, cop=cols[hy.R_COP],
        reaction=cols[hy.R_RX : hy.R_RZ + 1].T, s=cols[hy.R_S], ds=cols[hy.R_SD],
        step=cols[hy.R_STEP].astype(np.int64), work=cols[hy.R_W], law=setup.law,
        alpha=setup.alpha, sdot0=setup.sdot0, cycle_sdot_end=setup.cycle_sdot_end, final_state=x_end.copy(),
        rhs_evaluations=int(counts[0]), accepted_steps=int(counts[1]), rejected_steps=int(counts[2]),
        config_yaml=setup.config_yaml,
    )


def _no_cycle_result(cfg: "Config", steps: int | None) -> Simulation:
    from copwalk.config import to_yaml

    empty = np.zeros(0)
    table = StepTable.from_array(np.zeros((0, hy.N_T)))
    return Simulation(
        outcome=Outcome.NO_CYCLE, outcome_time=0.0, outcome_step=1, outcome_s=0.0,
        steps_requested=int(steps or cfg.sim.steps), steps_completed=0, sdot_end=empty, steps=table,
        t=empty, q=np.zeros((0, 5)), dq=np.zeros((0, 5)), ddq=np.zeros((0, 5)), torque=np.zeros((0, 5)),
        cop=empty, reaction=np.zeros((0, 2)), s=empty, ds=empty, step=np.zeros(0, np.int64), work=empty,
        law=int(cfg.control.law), alpha=float(cfg.path.alpha), sdot0=math.nan, cycle_sdot_end=math.nan,
        final_state=np.full(hy.N_X, np.nan), rhs_evaluations=0, accepted_steps=0, rejected_steps=0,
        config_yaml=to_yaml(cfg),
    )


def simulate(cfg: "Config", steps: int | None = None, record: bool = True) -> Simulation:
    """Simulate ``steps`` (default ``cfg.sim.steps``) walking steps of the full-order closed loop.

    ``record=False`` skips the time series (the per-step table and the outcome are always kept).
    If the reduced model has no cycle to start from, the result has outcome ``NO_CYCLE`` and no steps.
    Raises :class:`copwalk.reference.PathError` only for an inadmissible path (a config error).
    """
    from copwalk.poincare import NoCycleError

    try:
        setup = prepare(cfg, steps)
    except (NoCycle, NoCycleError):
        return _no_cycle_result(cfg, steps)
    return run(setup, record=record)


# ---------------------------------------------------------------------------------------------------
# the same hybrid system driven by scipy.integrate.solve_ivp (cross-check and benchmark)


def simulate_scipy(setup: SimulationSetup, steps: int | None = None, method: str = "RK45",
                   rtol: float | None = None, atol: float | None = None) -> dict:
    """The hybrid loop of :func:`run` with ``scipy.integrate.solve_ivp`` as integrator.

    Same right-hand side (:func:`copwalk.core.hybrid.closed_loop`), same guards (one event function
    each, direction -1, terminal), same impact and restart (:func:`copwalk.core.hybrid.impact_restart`).
    The impact guard is armed by a first, upward, lift-off event. Returns a dict with ``outcome``,
    ``t``, ``sdot_end`` (per completed step), ``t_impact``, ``x_impact`` (pre-impact states),
    ``nfev`` and ``solutions`` (the solve_ivp results of each phase).
    """
    from scipy.integrate import solve_ivp

    rtol = setup.rtol if rtol is None else rtol
    atol = setup.atol if atol is None else atol
    n_steps = int(setup.steps if steps is None else steps)
    args = (setup.pc, setup.pp, setup.coeffs, setup.ctrl, setup.cop_s, setup.cop_l, setup.tgt_s,
            setup.tgt_v, setup.tgt_d)
    ctrl = setup.ctrl
    closed_loop = hy.closed_loop
    guards = hy.guards

    def fun(t, x):
        return closed_loop(x, *args)[0]

    def guard(i):
        def g(t, x):
            _, aux, _ = closed_loop(x, *args)
            return guards(x, aux, ctrl)[i]
        return g

    failures = []
    codes = (Outcome.TOOK_OFF, Outcome.COP_OUTSIDE, Outcome.COP_OUTSIDE, Outcome.FELL_BACK, Outcome.SINGULAR)
    for i, code in enumerate(codes):
        ev = guard(i)
        ev.terminal, ev.direction = True, -1
        failures.append((ev, code))
    missed = guard(hy.E_MISSED)
    missed.terminal, missed.direction = True, -1
    failures.append((missed, Outcome.GUARD_MISSED))
    lift = guard(hy.E_IMPACT)
    lift.terminal, lift.direction = True, 1
    impact = guard(hy.E_IMPACT)
    impact.terminal, impact.direction = True, -1

    x = setup.x0.copy()
    t = 0.0
    out = {"outcome": Outcome.COMPLETED, "sdot_end": [], "t_impact": [], "x_impact": [], "nfev": 0,
           "solutions": []}
    fail_events = [ev for ev, _ in failures]
    for _ in range(n_steps):
        # phase 1: until the swing foot is above the impact surface (arming), phase 2: until the impact
        phases = (lift, impact) if guard(hy.E_IMPACT)(t, x) <= 0.0 else (impact,)
        for ev in phases:
            sol = solve_ivp(fun, (t, setup.max_time), x, method=method, rtol=rtol, atol=atol,
                            events=fail_events + [ev])
            out["nfev"] += sol.nfev
            out["solutions"].append(sol)
            if sol.status == -1:
                out.update(outcome=Outcome.NOT_FINITE, t=sol.t[-1])
                return out
            hit = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
            if not hit:
                out.update(outcome=Outcome.MAX_TIME, t=sol.t[-1])
                return out
            t_ev, i_ev = min(hit)
            x = sol.y_events[i_ev][0].copy()
            t = t_ev
            if i_ev < len(failures):
                out.update(outcome=failures[i_ev][1], t=t)
                return out
        if x[hy.X_S] < ctrl[hy.K_SCUFF_S]:
            out.update(outcome=Outcome.SCUFF, t=t)
            return out
        out["sdot_end"].append(x[hy.X_SD])
        out["t_impact"].append(t)
        out["x_impact"].append(x.copy())
        x = hy.impact_restart(setup.pp, setup.coeffs, x)[0]
    out["t"] = t
    out["x_end"] = x
    out["sdot_end"] = np.array(out["sdot_end"])
    out["t_impact"] = np.array(out["t_impact"])
    return out
