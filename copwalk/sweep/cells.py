"""The sweep cell types: ``poincare``, ``simulate``, ``basin``, ``mfpt``, ``push`` and ``optimize``
(docs/sweeps.md, docs/robustness.md, docs/optimize.md).

Each is one :func:`copwalk.sweep.registry.register` call and its run function
``run(cfg, task) -> (Outcome, {field: value})``: the fields it leaves out keep their fill value, and
a :class:`copwalk.outcomes.NoCycleError` it raises makes a ``no_cycle`` cell. A new cell type is one
more such pair in this module.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from typing import TYPE_CHECKING

import numpy as np

from copwalk.outcomes import CONTACT_FAILURES, FAILURES, Outcome
from copwalk.sweep.registry import CellType, Field, Option, is_int, is_real, register

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config
    from copwalk.sweep.run import ComputeTask
    from copwalk.sweep.spec import SweepSpec

DEFAULT_CONVERGED_TOL = 1e-2
SATURATION_MARGIN = 1e-3  # m: a CoP this close to the heel or the toe counts as on the limit


# ---------------------------------------------------------------------------------------------------
# options of the spec


def _parse_steps(v) -> int:
    if not is_int(v) or v < 1:
        raise ValueError(f"expected an integer >= 1, got {v!r}")
    return int(v)


def _parse_tol(v) -> float:
    if not is_real(v) or not 0 < float(v) < 1:
        raise ValueError(f"expected a relative tolerance 0 < tol < 1, got {v!r}")
    return float(v)


STEPS = Option("steps", None, _parse_steps)  # steps per run (None: each cell's sim.steps)
CONVERGED_TOL = Option("converged_tol", DEFAULT_CONVERGED_TOL, _parse_tol)


def _run_width(spec: "SweepSpec") -> int:
    """The most steps any cell of a simulate or basin sweep can run."""
    steps = spec.option("steps")
    if steps is not None:
        return steps
    swept = [v for axis in spec.axes for j in range(len(axis)) for k, v in axis.overrides(j).items()
             if k.replace(" ", "") == "sim.steps"]
    if not swept:  # every cell runs the base's sim.steps
        return spec.base.sim.steps
    return max([v for v in swept if is_int(v) and v >= 1] or [1])  # other values: invalid cells


def _short_runs(spec: "SweepSpec") -> tuple[dict, float]:
    """Warm-up runs of at most 2 steps; a run of N steps costs about N/2 times more."""
    n = spec.option("steps") or spec.base.sim.steps
    return {"steps": min(n, 2)}, max(n, 2) / min(n, 2)


# ---------------------------------------------------------------------------------------------------
# poincare: the reduced model's return map


POINCARE_FIELDS = (
    Field("fixed_point", "f8", "1/s", "sdot_c(1), the return map's (first stable) fixed point"),
    Field("slope", "f8", "", "Delta = phi'(sdot_c(1)); |Delta| < 1: stable, 0: one-step convergence"),
    Field("basin_min", "f8", "1/s", "smallest sdot_k(1) whose next step completes"),
    Field("basin_max", "f8", "1/s", "largest sdot_k(1) whose next step completes"),
    Field("step_duration", "f8", "s", "duration of the cyclic step"),
    Field("step_length", "f8", "m", "step length of the path"),
    Field("mean_speed", "f8", "m/s", "step length / cyclic step duration"),
    Field("min_rz", "f8", "N", "smallest normal ground reaction along the cycle"),
    Field("max_friction", "f8", "", "largest |R_x / R_z| along the cycle"),
    Field("cop_min", "f8", "m", "smallest CoP position along the cycle"),
    Field("cop_max", "f8", "m", "largest CoP position along the cycle"),
    Field("max_torque", "f8", "N m", "largest |joint torque| along the cycle"),
    Field("n_fixed_points", "i8", "", "number of fixed points of the return map"),
)


def run_poincare(cfg: "Config", task: "ComputeTask"):
    from copwalk.analysis.poincare import analyse

    r = analyse(cfg)
    vals = {f.name: getattr(r, f.name) for f in POINCARE_FIELDS if f.name != "n_fixed_points"}
    vals["n_fixed_points"] = len(r.fixed_points)
    return r.outcome, vals


register(CellType(
    "poincare", POINCARE_FIELDS, (Outcome.CYCLE, Outcome.NO_CYCLE, Outcome.NO_STEP), run_poincare,
    modules=("copwalk.analysis.poincare",), heatmap=("fixed_point", "mean_speed", "slope"),
    help="fixed point, slope, basin, speed",
))


# ---------------------------------------------------------------------------------------------------
# simulate: one full-order run per cell


SIMULATE_FIELDS = (
    Field("outcome", "i8", "", "copwalk.outcomes.Outcome code of the run"),
    Field("steps_completed", "i8", "", "steps completed before the run ended"),
    Field("sdot0", "f8", "1/s", "initial sdot(0) = sim.speed_factor x the reduced cycle's sdot(0)"),
    Field("sdot_final", "f8", "1/s", "sdot_k(1) of the last completed step"),
    Field("sdot_end", "f8", "1/s", "sdot_k(1) of each completed step k (NaN after the run ended)", per_step=True),
    Field("cop_min", "f8", "m", "smallest CoP position of the run"),
    Field("cop_max", "f8", "m", "largest CoP position of the run"),
    Field("mean_speed", "f8", "m/s", "mean forward speed of the run"),
    Field("cop_saturation", "f8", "", "fraction of the run's time with the CoP within SATURATION_MARGIN "
          "(1 mm) of the heel or the toe"),
    *(Field(f"q{i}_{end}", "f8", "deg", f"{'smallest' if end == 'min' else 'largest'} q{i} of the run (recorded)",
            since="2026-12-24") for i in range(1, 6) for end in ("min", "max")),
    Field("joint_excess", "f8", "deg", "largest excursion of a joint beyond robot.joint_limits over the run "
          "(negative: the smallest margin to a limit; NaN without limits)", since="2026-12-24"),
)


def _simulation(cfg: "Config", task: "ComputeTask"):
    """The run of a simulate or basin cell and its values (the time series give the CoP saturation)."""
    from copwalk.analysis.simulate import simulate

    if getattr(cfg.path, "toe_roll", None) is not None:  # the contact-mode simulator
        return _toe_simulation(cfg, task)
    sim = simulate(cfg, steps=task.option("steps"), record=True)
    sdot_end = np.asarray(sim.sdot_end, dtype=np.float64).ravel()
    row = np.full(task.width, np.nan)
    row[: min(task.width, sdot_end.size)] = sdot_end[: task.width]
    saturation = math.nan
    t = np.asarray(sim.t, dtype=np.float64)
    if t.size > 1 and t[-1] > t[0]:  # time-weighted, each recorded point holding until the next
        cop = np.asarray(sim.cop, dtype=np.float64)[:-1]
        foot = cfg.robot.foot
        on_limit = (cop <= -foot.heel + SATURATION_MARGIN) | (cop >= foot.toe - SATURATION_MARGIN)
        dt = np.diff(t)
        saturation = float(dt[on_limit].sum() / dt.sum())
    return sim, {"outcome": int(sim.outcome), "steps_completed": int(sim.steps_completed), "sdot0": float(sim.sdot0),
                 "sdot_final": float(sdot_end[-1]) if sdot_end.size else math.nan, "sdot_end": row,
                 "cop_min": float(sim.cop_min), "cop_max": float(sim.cop_max), "mean_speed": float(sim.mean_speed),
                 "cop_saturation": saturation, **_joint_values(sim.joints)}


def _toe_simulation(cfg: "Config", task: "ComputeTask"):
    """The run of a simulate or basin cell with path.toe_roll (copwalk.analysis.toe_run): the outcome,
    steps, sdot and mean speed; it records no time series, so the CoP's and the joints' ranges and the
    CoP saturation keep their fill (NaN)."""
    from types import SimpleNamespace

    from copwalk.analysis.simulate import simulate

    sim = simulate(cfg, steps=task.option("steps"))
    sdot_end = np.asarray(sim.sdot_end, dtype=np.float64).ravel()
    row = np.full(task.width, np.nan)
    row[: min(task.width, sdot_end.size)] = sdot_end[: task.width]
    run = SimpleNamespace(outcome=Outcome(sim.code), cycle_sdot_end=sim.cycle_sdot_end, sdot_end=sdot_end)
    return run, {"outcome": int(run.outcome), "steps_completed": int(sim.steps_completed), "sdot0": float(sim.sdot0),
                 "sdot_final": float(sdot_end[-1]) if sdot_end.size else math.nan, "sdot_end": row,
                 "mean_speed": float(sim.mean_speed)}


def _joint_values(report) -> dict:
    """The run's recorded joint range (deg) and its largest excursion beyond robot.joint_limits."""
    if report.range is None:
        return {}
    out = {f"q{i + 1}_{end}": float(report.range[i, k]) for i in range(5) for k, end in enumerate(("min", "max"))}
    if report.limits is not None:
        excess = float(np.max(np.maximum(report.limits[:, 0] - report.range[:, 0],
                                         report.range[:, 1] - report.limits[:, 1])))
        out["joint_excess"] = excess if math.isfinite(excess) else math.nan
    return out


def run_simulate(cfg: "Config", task: "ComputeTask"):
    sim, vals = _simulation(cfg, task)
    return sim.outcome, vals


_FULL_ORDER = ("copwalk.analysis.poincare", "copwalk.analysis.simulate")

register(CellType(
    "simulate", SIMULATE_FIELDS, (Outcome.COMPLETED, *FAILURES, Outcome.NO_CYCLE), run_simulate,
    options=(STEPS,), width=_run_width, modules=_FULL_ORDER, warm=_short_runs,
    heatmap=("sdot_final", "mean_speed", "steps_completed"), help="outcome, steps, final sdot, CoP range",
    later=(*CONTACT_FAILURES, Outcome.HEEL_DOWN),  # heel_down: path.toe_roll
))


# ---------------------------------------------------------------------------------------------------
# basin: a full-order run per cell, labelled by whether it joins the reduced cycle


BASIN_FIELDS = SIMULATE_FIELDS + (
    Field("cycle_sdot1", "f8", "1/s", "sdot_c(1) of the reduced (zero-dynamics) cycle the run started from"),
    Field("cycle_slope", "f8", "", "slope of the reduced return map at sdot_c(1)"),
    Field("rel_error", "f8", "", "|sdot_final - cycle_sdot1| / cycle_sdot1"),
    Field("steps_to_converge", "i8", "", "first step k from which every |sdot_j(1) - sdot_c(1)| <= "
          "converged_tol * sdot_c(1) (-1: never within the run)"),
)

_REDUCED: OrderedDict = OrderedDict()  # per worker: reduced cycle of recent configs (basin cells share it)
_REDUCED_SIZE = 64


def _reduced_cycle(cfg: "Config") -> tuple[float, float]:
    """(sdot_c(1), slope) of the zero dynamics of ``cfg``; NoCycleError propagates; NaN if no cycle."""
    from copwalk.analysis.poincare import analyse

    key = (cfg.robot, cfg.path, cfg.cop, cfg.control, cfg.plant_error, cfg.analysis)  # all but sim
    if key in _REDUCED:
        _REDUCED.move_to_end(key)
        return _REDUCED[key]
    r = analyse(cfg)
    value = (float(r.fixed_point), float(r.slope))
    _REDUCED[key] = value
    if len(_REDUCED) > _REDUCED_SIZE:
        _REDUCED.popitem(last=False)
    return value


def run_basin(cfg: "Config", task: "ComputeTask"):
    sim, vals = _simulation(cfg, task)
    _, slope = _reduced_cycle(cfg) if sim.outcome != Outcome.NO_CYCLE else (math.nan, math.nan)
    cycle = float(sim.cycle_sdot_end)  # the reduced cycle the run was started from
    vals.update(cycle_sdot1=cycle, cycle_slope=slope)
    if sim.outcome != Outcome.COMPLETED:
        return sim.outcome, vals
    sdot_end = np.asarray(sim.sdot_end, dtype=np.float64).ravel()
    converged = False
    if math.isfinite(cycle) and sdot_end.size:
        within = np.abs(sdot_end - cycle) <= task.option("converged_tol") * cycle
        vals["rel_error"] = abs(float(sdot_end[-1]) - cycle) / cycle
        if within[-1]:
            k = len(within) - 1
            while k > 0 and within[k - 1]:
                k -= 1
            vals["steps_to_converge"] = k + 1
            converged = True
    return (Outcome.CONVERGED if converged else Outcome.WALKING), vals


register(CellType(
    "basin", BASIN_FIELDS, (Outcome.CONVERGED, Outcome.WALKING, *FAILURES, Outcome.NO_CYCLE), run_basin,
    options=(STEPS, CONVERGED_TOL), width=_run_width, modules=_FULL_ORDER, warm=_short_runs,
    reset=_REDUCED.clear, heatmap=("sdot_final", "steps_to_converge", "cycle_slope"),
    help="full simulations labelled converged / walking / fell_back / took_off / ...",
    later=(*CONTACT_FAILURES, Outcome.HEEL_DOWN),  # heel_down: path.toe_roll
))


# ---------------------------------------------------------------------------------------------------
# mfpt: the Markov chain of one (terrain, law) cell; push: one push-recovery curve


MFPT_FIELDS = (
    Field("mfpt", "f8", "steps", "1 / (1 - lambda_2) of the chain (inf: above the resolvable bound)"),
    Field("start_expected_steps", "f8", "steps", "expected steps to failure from the cycle's sdot"),
    Field("lambda2", "f8", "", "largest eigenvalue of the chain's transient block"),
    Field("resolvable_bound", "f8", "steps", "MFPTs above it are not told from infinity"),
    Field("stationary_mean", "f8", "1/s", "mean sdot of the quasi-stationary distribution at the section"),
)


def run_mfpt(cfg: "Config", task: "ComputeTask"):
    from copwalk.analysis.mfpt import build_chain

    r = build_chain(cfg)  # serial inside the cell: the sweep's map runs the cells
    return Outcome.COMPLETED, {f.name: float(getattr(r, f.name)) for f in MFPT_FIELDS}


register(CellType(
    "mfpt", MFPT_FIELDS, (Outcome.COMPLETED, Outcome.NO_CYCLE), run_mfpt,
    modules=("copwalk.analysis.mfpt",), heatmap=("mfpt", "start_expected_steps", "stationary_mean"),
    help="mean first-passage time on the cell's terrain (Markov chain over sdot)",
))

PUSH_FIELDS = (
    Field("forward_min", "f8", "N s", "smallest survived forward impulse over the phases"),
    Field("backward_min", "f8", "N s", "smallest survived backward impulse over the phases"),
    Field("forward_mean", "f8", "N s", "mean survived forward impulse over the phases"),
    Field("backward_mean", "f8", "N s", "mean survived backward impulse over the phases"),
)


def run_push(cfg: "Config", task: "ComputeTask"):
    from copwalk.analysis.push import push_curve

    c = push_curve(cfg)
    return Outcome.COMPLETED, {"forward_min": float(c.forward.min()), "backward_min": float(c.backward.min()),
                               "forward_mean": float(c.forward.mean()), "backward_mean": float(c.backward.mean())}


register(CellType(
    "push", PUSH_FIELDS, (Outcome.COMPLETED, Outcome.NO_CYCLE), run_push,
    modules=("copwalk.analysis.push",), heatmap=("forward_mean", "backward_mean", "forward_min"),
    help="push-recovery curve of the cell (survived impulses over the phases)",
))


# ---------------------------------------------------------------------------------------------------
# optimize: one gait design per cell (copwalk.optimize; each cell's optimize section, e.g. optimize.speed)


OPTIMIZE_FIELDS = (
    Field("J", "f8", "N^2 m s", "(1/d) int |Gamma|^2 dt of the optimum (analysis.grid)"),
    Field("J_start", "f8", "N^2 m s", "the same for the cell's starting gait"),
    Field("mean_speed", "f8", "m/s", "mean speed of the optimum"),
    Field("slope", "f8", "", "Delta of the optimum"),
    Field("basin_min", "f8", "1/s", "law 1's basin of the optimum"),
    Field("basin_max", "f8", "1/s", ""),
    Field("max_torque", "f8", "N m", "largest |joint torque| along the optimum's cycle"),
    Field("iterations", "i8", "", "SLSQP iterations of the best start"),
    Field("seconds", "f8", "s", "time of all the cell's starts"),
)


def run_optimize(cfg: "Config", task: "ComputeTask"):
    from copwalk.optimize import design_gait

    res = design_gait(cfg)
    vals = {"J_start": res.before.summary["J"], "seconds": sum(o.seconds for o in res.starts)}
    if res.after is None:
        return Outcome.INFEASIBLE, vals
    vals.update({k: res.after.summary[k] for k in ("J", "mean_speed", "slope", "basin_min", "basin_max",
                                                    "max_torque")})
    vals["iterations"] = res.optimisation.best.iterations
    return (Outcome.OPTIMAL if res.verification.passed else Outcome.UNVERIFIED), vals


register(CellType(
    "optimize", OPTIMIZE_FIELDS, (Outcome.OPTIMAL, Outcome.UNVERIFIED, Outcome.INFEASIBLE), run_optimize,
    modules=("copwalk.optimize",), heatmap=("J", "mean_speed", "slope"),
    help="gait design per cell (copwalk optimize): J, speed, slope, basin of the optimum",
))
