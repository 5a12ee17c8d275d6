"""Full-order walking simulation: the closed loop of Sects. 3.2 and 4 on the plant of Sect. 6.

>>> from copwalk import load_config
>>> from copwalk.analysis.simulate import simulate
>>> sim = simulate(load_config())                 # the paper's Fig. 7 run: law 1, 20 steps
>>> sim.outcome, sim.steps_completed, sim.sdot_end[-1]
>>> quick = simulate(cfg, steps=5, record=False)  # no time series (sweeps)

The controller computes with the nominal model (``problem.pc``), the plant integrates with the plant
vector (``problem.pp``, i.e. with ``plant_error``); the reported CoP and reaction are the plant's. The
run starts at :meth:`copwalk.problem.Problem.initial_state` (on the path at s = 0 with
sdot(0) = ``sim.speed_factor`` x the reduced model's cyclic sdot(0), plus ``sim.joint_offset`` and
``sim.velocity_error``). It ends after ``sim.steps`` impacts, or earlier with an outcome
(:class:`copwalk.outcomes.Outcome`): failure is data, nothing here raises on physics. The numerics are
:mod:`copwalk.core.hybrid`; docs/simulation.md describes the loop, the integrator and the choices.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from copwalk.analysis.correction import correction_summary
from copwalk.analysis.joints import JointReport, limits_of, recorded_range
from copwalk.analysis.terrain import terrain_heights
from copwalk.config import Config, to_yaml
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core import step_table as st
from copwalk.outcomes import NoCycleError, Outcome
from copwalk.problem import Problem

# per-step table: (field, column of copwalk.core.hybrid, units, description)
STEP_FIELDS = (
    ("number", st.T_STEP, "", "step number, 1-based"),
    ("t_start", st.T_T0, "s", "time the step began"),
    ("sdot_start", st.T_SD0, "1/s", "sdot at the start of the step (s = 0)"),
    ("t_impact", st.T_TIMPACT, "s", "impact time (NaN if the step did not complete)"),
    ("duration", st.T_DURATION, "s", "step duration (until the impact or the end of the run)"),
    ("sdot_end", st.T_SD1, "1/s", "sdot_k(1): sdot just before the impact"),
    ("s_end", st.T_S1, "", "s at the impact"),
    ("impulse_x", st.T_IX, "N s", "impact impulse I_R2 on the new stance foot, x"),
    ("impulse_z", st.T_IZ, "N s", "impact impulse I_R2, z (> 0 for a valid impact)"),
    ("takeoff_velocity", st.T_VOLD, "m/s", "vertical velocity of the leaving ankle just after the impact"),
    ("min_rz", st.T_MINRZ, "N", "minimum normal reaction R_z"),
    ("max_friction", st.T_MAXFRIC, "", "maximum |R_x / R_z| (friction coefficient needed)"),
    ("cop_min", st.T_COPMIN, "m", "minimum CoP l (plant) during the step"),
    ("cop_max", st.T_COPMAX, "m", "maximum CoP l (plant) during the step"),
    ("max_torque", st.T_MAXTQ, "N m", "maximum |Gamma_i| over the joints"),
    ("work", st.T_WORK, "J", "work of the torques over the step (integral of Gamma . dq)"),
    ("impact_loss", st.T_LOSS, "J", "kinetic energy lost at the impact"),
    ("energy_start", st.T_E0, "J", "mechanical energy at the start (potential from the ground)"),
    ("energy_end", st.T_E1, "J", "mechanical energy just before the impact"),
    ("error_start", st.T_ERR0, "rad", "max |q - q^d(s)| at the start of the step"),
    ("error_end", st.T_ERR1, "rad", "max |q - q^d(s)| just before the impact (or at the end)"),
    ("ankle_x", st.T_ANKLE_X, "m", "world x of the stance ankle during the step"),
    ("ankle_z", st.T_ANKLE_Z, "m", "world z of the stance ankle during the step"),
    ("step_length", st.T_LENGTH, "m", "swing-ankle x relative to the stance ankle at the impact"),
    ("saturation_time", st.T_SAT_TIME, "s", "time with a torque at the actuator limit (actuators.torque_limit)"),
)
PAPER_TORQUE_LIMIT = 150.0  # N m: the paper's actuators (Sect. 5.1), what the summary warns about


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
    saturation_time: np.ndarray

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
    ground: np.ndarray = field(default_factory=lambda: np.zeros(0))  # m, each step's landing height (terrain)
    torque_limit: float = math.inf  # N m, the plant's actuator limit (inf: none)
    terrain_seed: int = 0
    joint_limits: np.ndarray | None = None  # (5, 2) deg: robot.joint_limits (None: not set, or from config_yaml)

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

    def torque_warnings(self) -> list[str]:
        """One line when a step saturates (a limit set) or, with no limit, exceeds the paper's 150 N m."""
        st_ = self.steps
        if math.isfinite(self.torque_limit):
            # a step may end at the instant it saturates (a guard violated at its start): its max torque shows it
            sat = (np.nan_to_num(st_.saturation_time) > 0.0) | (np.nan_to_num(st_.max_torque) >= self.torque_limit)
            if not sat.any():
                return []
            k = np.flatnonzero(sat) + 1
            timed = sat & (np.nan_to_num(st_.saturation_time) > 0.0)
            text = (f"torque saturated at the {self.torque_limit:g} N m limit in {int(sat.sum())} of {len(st_)} "
                    f"steps (steps {_ranges(k)})")
            if timed.any():
                text += f", {float(np.nansum(st_.saturation_time)):.4g} s in all"
            instant = np.flatnonzero(sat & ~timed) + 1
            if instant.size:  # at the limit for no time: the instant a guard failed (the run's end)
                ended = instant[-1] == len(st_) and self.outcome != Outcome.COMPLETED
                when = f" ({self.outcome.label} at t = {self.outcome_time:.4g} s)" if ended else ""
                text += f"; step{'s' if instant.size > 1 else ''} {_ranges(instant)} only at an instant{when}"
            return [text]
        over = np.nan_to_num(st_.max_torque) > PAPER_TORQUE_LIMIT
        if not over.any():
            return []
        k = np.flatnonzero(over) + 1
        return [f"max |torque| {self.max_torque:.4g} N m exceeds the paper's {PAPER_TORQUE_LIMIT:g} N m actuators "
                f"in {int(over.sum())} of {len(st_)} steps (steps {_ranges(k)}); no limit set "
                f"(actuators.torque_limit)"]

    @property
    def joints(self) -> JointReport:
        """The recorded q's range against robot.joint_limits; not available without a time series. A
        run read back from a file (which stores no limits) takes them from its config."""
        limits = self.joint_limits
        if limits is None and self.config_yaml:
            import yaml

            from copwalk.config import config_from_dict

            limits = limits_of(config_from_dict(yaml.safe_load(self.config_yaml)).robot)
        return JointReport(recorded_range(self.q), limits, unavailable="no time series recorded (record=False)")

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
            "torque_limit": _num(self.torque_limit),
            "saturation_time": [_num(v) for v in self.steps.saturation_time],
            "ground": [float(v) for v in self.ground],
            "warnings": self.torque_warnings(),
        }
        out.update(self.joints.summary())
        out.update(correction_summary(self.config_yaml))  # nothing at the default
        return out


def _ranges(k) -> str:
    """'1-3, 7' from sorted step numbers."""
    out, start, prev = [], None, None
    for v in list(k) + [None]:
        if start is not None and (v is None or v != prev + 1):
            out.append(f"{start}" if start == prev else f"{start}-{prev}")
            start = None
        if v is not None and start is None:
            start = v
        prev = v
    return ", ".join(out)


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


# ---------------------------------------------------------------------------------------------------
# running


def no_push() -> np.ndarray:
    """The push array of a run without a push (copwalk.core.hybrid.PU_*)."""
    push = np.zeros(hy.N_PU)
    push[hy.PU_COL] = 1e9  # no tangent column receives an impulse response
    push[hy.PU_FORCED] = 1e9  # nor the forcing of an ankle-torque offset
    return push


def run(problem: Problem, steps: int | None = None, record: bool = True, x0: np.ndarray | None = None,
        ground: np.ndarray | None = None, push: np.ndarray | None = None) -> Simulation:
    """Run the kernel on ``problem`` from ``x0`` (default: its initial state) for ``steps`` steps
    (default sim.steps), on flat ground unless ``ground`` gives each landing's height (m), with an
    optional ``push`` (copwalk.core.hybrid.PU_*). Raises NoCycleError when x0 is not given and
    there is no reduced cycle."""
    sim = problem.config.sim
    x0 = problem.initial_state() if x0 is None else np.ascontiguousarray(x0, dtype=np.float64)
    n = int(sim.steps if steps is None else steps)
    ground = np.zeros(n) if ground is None else np.ascontiguousarray(ground, dtype=np.float64)
    push = no_push() if push is None else np.ascontiguousarray(push, dtype=np.float64)
    code, t, step, s_end, x_end, _, table, rec, counts, _, _, _ = hy.simulate_steps(
        x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.closed_loop_lp,
        problem.ctrl, n, sim.rtol, sim.atol, sim.max_time, bool(record), 0, ground, problem.restart, push,
        *hy.tangent_work(0),
    )
    outcome = Outcome(int(code))
    steps_table = StepTable.from_array(table)
    done = int(np.sum(np.isfinite(steps_table.t_impact)))
    cols = rec  # (N_TS, points): each series is a view of its rows
    return Simulation(
        outcome=outcome, outcome_time=float(t), outcome_step=int(step), outcome_s=float(s_end),
        steps_requested=n, steps_completed=done, sdot_end=steps_table.sdot_end[:done].copy(),
        steps=steps_table, t=cols[st.TS_T], q=cols[st.TS_Q : st.TS_Q + 5].T, dq=cols[st.TS_DQ : st.TS_DQ + 5].T,
        ddq=cols[st.TS_DDQ : st.TS_DDQ + 5].T, torque=cols[st.TS_TQ : st.TS_TQ + 5].T, cop=cols[st.TS_COP],
        reaction=cols[st.TS_RX : st.TS_RZ + 1].T, s=cols[st.TS_S], ds=cols[st.TS_SD],
        step=cols[st.TS_STEP].astype(np.int64), work=cols[st.TS_W], law=problem.law.code,
        alpha=problem.alpha, sdot0=float(x0[cl.X_SD]), cycle_sdot_end=float(problem.cycle.fixed_point),
        final_state=x_end[: cl.N_X].copy(), rhs_evaluations=int(counts[0]), accepted_steps=int(counts[1]),
        rejected_steps=int(counts[2]), config_yaml=to_yaml(problem.config), ground=ground.copy(),
        torque_limit=float(problem.ctrl[cl.K_TQ_LIMIT]), terrain_seed=int(problem.config.terrain.seed),
        joint_limits=limits_of(problem.config.robot),
    )


def _no_cycle_result(cfg: "Config", steps: int | None, alpha: float) -> Simulation:
    empty = np.zeros(0)
    table = StepTable.from_array(np.zeros((0, st.N_T)))
    return Simulation(
        outcome=Outcome.NO_CYCLE, outcome_time=0.0, outcome_step=1, outcome_s=0.0,
        steps_requested=int(steps or cfg.sim.steps), steps_completed=0, sdot_end=empty, steps=table,
        t=empty, q=np.zeros((0, 5)), dq=np.zeros((0, 5)), ddq=np.zeros((0, 5)), torque=np.zeros((0, 5)),
        cop=empty, reaction=np.zeros((0, 2)), s=empty, ds=empty, step=np.zeros(0, np.int64), work=empty,
        law=int(cfg.control.law), alpha=float(alpha), sdot0=math.nan, cycle_sdot_end=math.nan,
        final_state=np.full(cl.N_X, np.nan), rhs_evaluations=0, accepted_steps=0, rejected_steps=0,
        config_yaml=to_yaml(cfg),
    )


def simulate(cfg: "Config | Problem", steps: int | None = None, record: bool = True) -> "Simulation | ToeSimulation":
    """Simulate ``steps`` (default ``cfg.sim.steps``) walking steps of the full-order closed loop, on the
    ground of the config's ``terrain`` (heights drawn from ``terrain.seed``).

    ``record=False`` skips the time series (the per-step table and the outcome are always kept).
    If the reduced model has no cycle to start from, the result has outcome ``NO_CYCLE`` and no steps.
    Raises :class:`copwalk.problem.ProblemError` only for an inadmissible path (a config error). With
    ``path.toe_roll`` the run is copwalk.analysis.toe_run's (the contact-mode simulator: a
    ToeSimulation, its time series those of copwalk.analysis.toe_record).
    """
    problem = cfg if isinstance(cfg, Problem) else Problem.from_config(cfg)
    n = int(problem.config.sim.steps if steps is None else steps)
    if getattr(problem.config.path, "toe_roll", None) is not None:  # contact modes: the SciPy-driven plant
        from copwalk.analysis.toe_run import simulate_toe_roll

        return simulate_toe_roll(problem, n, record=record)
    try:
        return run(problem, n, record=record, ground=terrain_heights(problem, n))
    except NoCycleError:
        return _no_cycle_result(problem.config, steps, problem.alpha)
