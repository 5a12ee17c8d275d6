"""The full-order analyses with path.toe_roll: the contact-mode simulator behind `copwalk simulate` and
`copwalk poincare --full-order` (copwalk.analysis.simulate.simulate routes here and
copwalk.analysis.full_order to copwalk.analysis.toe_monodromy when the config has a toe roll).

The simulator is copwalk.analysis.toe_contact.simulate_toe (SciPy-driven; the plant decides the contact
mode); each completed step reports where the rotation started (s, t and early / at_s_r / late, or none
for a step that landed flat) and the outcome is one of its labels (completed, heel_down, toe_stays,
took_off, ...). Rough ground (``terrain``) is each step's landing height (copwalk.analysis.toe_push);
what the simulator does not model is refused in one line (ProblemError, exit 2): the post-impact
correction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from copwalk.analysis import toe_record
from copwalk.analysis.terrain import terrain_heights
from copwalk.analysis.toe_contact import simulate_toe
from copwalk.config import to_yaml
from copwalk.core import closed_loop as cl
from copwalk.outcomes import NoCycleError
from copwalk.problem import Problem, ProblemError


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def check_supported(problem: Problem) -> None:
    """ProblemError (one line) for what the contact-mode simulator does not take."""
    cfg = problem.config
    refusals = []
    if getattr(cfg.control, "correction", "none") != "none":
        refusals.append(("control.correction", "the toe roll's contact-mode simulator has no post-impact "
                         "correction: control.correction=none"))
    for key, text in refusals:
        err = cfg.error(key, text)
        raise ProblemError(err.source, err.key, err.problem)


@dataclass(frozen=True)
class ToeSimulation:
    """A full-order run with toe roll: the outcome label, per completed step sdot_k(1) and where the
    rotation started, the foot angle at the landing and the old toe's velocity after it."""

    outcome: str  # a label of copwalk.analysis.toe_contact (completed, heel_down, toe_stays, ...)
    outcome_time: float  # s
    steps_requested: int
    sdot0: float  # 1/s
    cycle_sdot_end: float  # the reduced model's fixed point sdot_c(1)
    sdot_end: np.ndarray  # (n,) 1/s
    rotation_s: np.ndarray  # (n,) s where the plant started pivoting (NaN: landed flat)
    rotation_t: np.ndarray  # (n,) s
    start_mode: tuple  # (n,) early / at_s_r / late / none / given
    qf_impact: np.ndarray  # (n,) rad
    v_toe_z: np.ndarray  # (n,) m/s, the old toe's vertical velocity after the landing
    s_r: float
    law: int
    rhs_evaluations: int = 0
    config_yaml: str = field(default="", repr=False)
    v_toe_x: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (n,) m/s, its horizontal velocity
    t_impact: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (n,) s, each completed step's landing
    step_length: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (n,) m, flat stance ankle to the next
    # the time series of copwalk.analysis.toe_record.SERIES ({} unless recorded: simulate_toe_roll(record=True))
    series: dict = field(default_factory=dict, repr=False)

    # the result kind `copwalk plot` draws it as (a copwalk-simulate file with a /toe_roll group)
    plot_kind = "toe-simulate"

    @property
    def recorded(self) -> bool:
        return bool(self.series) and len(self.series["t"]) > 0

    @property
    def steps_completed(self) -> int:
        return len(self.sdot_end)

    @property
    def code(self) -> int:
        """The outcome's copwalk.outcomes.Outcome code (copwalk.analysis.toe_push.outcome_code)."""
        from copwalk.analysis.toe_push import outcome_code

        return outcome_code(self.outcome)

    @property
    def mean_speed(self) -> float:
        """Distance of the completed steps over the time to the last impact, m/s (NaN if none), as
        copwalk.analysis.simulate.Simulation's."""
        n = self.steps_completed
        return float(np.sum(self.step_length[:n]) / self.t_impact[n - 1]) if n and len(self.t_impact) >= n else math.nan

    def summary(self) -> dict:
        return {
            "outcome": self.outcome, "outcome_time": _num(self.outcome_time), "law": self.law,
            "steps_requested": self.steps_requested, "steps_completed": self.steps_completed,
            "sdot0": _num(self.sdot0), "cycle_sdot_end": _num(self.cycle_sdot_end),
            "sdot_end": [_num(v) for v in self.sdot_end], "toe_roll_start": self.s_r,
            "rotation_s": [_num(v) for v in self.rotation_s], "rotation_t": [_num(v) for v in self.rotation_t],
            "rotation_start": list(self.start_mode), "qf_impact_deg": [_num(np.degrees(v)) for v in self.qf_impact],
            "toe_velocity_z": [_num(v) for v in self.v_toe_z], "simulator": "toe_contact (scipy RK45)",
            "rhs_evaluations": self.rhs_evaluations,
        }

    def text_lines(self) -> list[str]:
        n = self.steps_completed
        lines = [f"  simulator        contact modes decided by the plant (toe roll from s_r = {self.s_r:g}; "
                 f"SciPy RK45, {'time series recorded' if self.series else 'no time series'})"]
        if self.outcome == "no_cycle":
            lines.append("  outcome          no_cycle: no reduced cycle to start from: nothing simulated")
            return lines
        lines.append(f"  start            sdot(0) = {self.sdot0:.6g} 1/s (reduced cycle sdot_c(1) = "
                     f"{self.cycle_sdot_end:.6g} 1/s)")
        if self.outcome == "completed":
            lines.append(f"  outcome          completed: {n} of {self.steps_requested} steps in {self.outcome_time:.4g} s")
        else:
            lines.append(f"  outcome          {self.outcome} in step {n + 1} at t = {self.outcome_time:.4g} s; "
                         f"{n} of {self.steps_requested} steps completed")
        for k in range(n):
            where = ("landed flat (no rotation)" if self.start_mode[k] == "none" else
                     f"rotation from s = {self.rotation_s[k]:.6g} at t = {self.rotation_t[k]:.6g} s "
                     f"({self.start_mode[k]})")
            lines.append(f"  step {k + 1:<3d}        sdot(1) = {self.sdot_end[k]:.9g} 1/s, {where}, q_f = "
                         f"{np.degrees(self.qf_impact[k]):.4g} deg at the landing, old toe up at "
                         f"{self.v_toe_z[k]:.3g} m/s")
        return lines


def simulate_toe_roll(problem: Problem, steps: int | None = None, record: bool = False) -> ToeSimulation:
    """``steps`` (default sim.steps) steps of the contact-mode simulator from the problem's start; with
    ``record``, its time series (copwalk.analysis.toe_record; the run itself is the same)."""
    check_supported(problem)
    n = int(problem.config.sim.steps if steps is None else steps)
    common = dict(steps_requested=n, s_r=float(problem.config.path.toe_roll.start), law=problem.law.code,
                  config_yaml=to_yaml(problem.config))
    try:
        x0 = problem.initial_state()
        fixed_point = float(problem.cycle.fixed_point)
    except NoCycleError:
        empty = np.zeros(0)
        return ToeSimulation(outcome="no_cycle", outcome_time=0.0, sdot0=math.nan, cycle_sdot_end=math.nan,
                             sdot_end=empty, rotation_s=empty, rotation_t=empty, start_mode=(), qf_impact=empty,
                             v_toe_z=empty, series=toe_record.series(problem, problem.ctrl, []) if record else {},
                             **common)
    r = simulate_toe(problem, steps=n, x0=x0, ground=terrain_heights(problem, n), record=record)
    k = len(r["sdot_end"])
    recorded = toe_record.series(problem, problem.ctrl, r["segments"]) if record else {}
    return ToeSimulation(
        outcome=r["outcome"], outcome_time=float(r["t"]), sdot0=float(x0[cl.X_SD]), cycle_sdot_end=fixed_point,
        sdot_end=np.asarray(r["sdot_end"], float), rotation_s=np.asarray(r["rotation_s"][:k], float),
        rotation_t=np.asarray(r["rotation_t"][:k], float), start_mode=tuple(r["start_mode"][:k]),
        qf_impact=np.asarray(r["qf_impact"][:k], float),
        v_toe_z=np.array([v[1] for v in r["v_toe"][:k]], dtype=float), rhs_evaluations=int(r["nfev"]),
        v_toe_x=np.array([v[0] for v in r["v_toe"][:k]], dtype=float), t_impact=np.asarray(r["t_impact"][:k], float),
        step_length=np.asarray(r["step_length"][:k], float), series=recorded, **common)


def toe_walk(problem: Problem, x0: np.ndarray, ground: np.ndarray, push: np.ndarray | None, t_max: float):
    """copwalk.analysis.mfpt.walk with path.toe_roll: (Outcome code, steps completed, step where it
    ended, s there, end state) of len(ground) steps of the contact-mode simulator on those heights."""
    from copwalk.analysis.toe_push import outcome_code

    r = simulate_toe(problem, steps=len(ground), x0=x0, ground=ground, push=push, t_max=t_max)
    y = r["x_end"]
    return outcome_code(r["outcome"]), len(r["sdot_end"]), int(r["step"]), float(y[cl.X_S]), y
