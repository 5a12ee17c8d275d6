"""Before and after: each gait summarised by the independent analyses (copwalk.analysis.poincare on
analysis.grid, the full-order simulation), the optimum's config re-validated as any file would be."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from copwalk.core.laws import LF_AFFINE
from copwalk.optimize.design import Design, joint_limit_label
from copwalk.optimize.gait import Evaluator, Gait, gait_sensitivity, walked_cycle
from copwalk.problem.laws import law_of

VERIFY_STEPS = 20
VERIFY_SPEED_FACTOR = 1.1  # the full-order check starts 10 % above the cyclic sdot(0)
CLEARANCE_CHECK = 4001  # s points of the re-analysis's clearance check (the optimiser's: 201)
ACTIVE_TOL = 1e-4  # a group is active when its smallest scaled value is below this
SUMMARY_KEYS = ("J", "mean_speed", "fixed_point", "slope", "basin_min", "basin_max", "max_torque", "min_rz",
                "max_friction", "min_clearance_margin", "step_duration", "step_length", "gsn")


@dataclass(frozen=True)
class GaitReport:
    """One gait: the summary numbers, its cyclic step and the active constraint groups."""

    summary: dict  # SUMMARY_KEYS -> float
    active: tuple[str, ...]
    fine_violations: dict  # group -> largest scaled violation on analysis.grid and 4001 clearance points
    curves: dict = field(repr=False)  # s, sdot, torque (n, 5), rz, rx, cop on analysis.grid
    coeffs: np.ndarray = field(repr=False)  # the path's polynomial coefficients (stick diagrams)
    config_yaml: str = ""


@dataclass(frozen=True)
class Verification:
    passed: bool
    outcome: str
    steps: int
    converged_from: int | None
    max_torque: float
    cop_min: float
    cop_max: float
    message: str
    friction_needed: float = math.nan  # max |R_x / R_z| over the run, against optimize.mu


def report(cfg, design: Design) -> GaitReport:
    """The summary of ``cfg``'s gait: J and the constraint margins on analysis.grid, the fixed point,
    slope and basin from :func:`copwalk.analysis.poincare.analyse`. Every number and curve is of the
    cycle the robot walks (:func:`~copwalk.optimize.gait.walked_cycle`): the closed form while its CoP
    stays on the foot, else (law 2 saturated: a start, never an optimum, whose CoP is kept inside)
    the kernels' cycle, and NaN without one."""
    from copwalk.analysis.poincare import analyse
    from copwalk.config import to_yaml
    from copwalk.errors import ConfigError
    from copwalk.problem.paths import path_type_of

    evaluator = Evaluator(cfg, cfg.analysis.grid, clearance_points=CLEARANCE_CHECK)
    closed: Gait = evaluator.gait(cfg)
    walked = walked_cycle(cfg, closed, cfg.analysis.grid)
    g = closed if walked is None else walked
    sinus = cfg.optimize.clearance * np.sin(np.pi * g.clearance_s)
    summary = {"J": float(g.J), "min_clearance_margin": float(np.min(g.swing_height - sinus)),
               "gsn": float(np.real(gait_sensitivity(g)["gsn"])) if law_of(g.law).has(LF_AFFINE) else math.nan}  # law 1's (design.py)
    try:  # the independent analysis (a start need not be an admissible path: then NaN)
        pr = analyse(cfg)
        summary.update({k: float(getattr(pr, k)) for k in ("mean_speed", "fixed_point", "slope", "basin_min",
                                                          "basin_max", "max_torque", "min_rz", "max_friction",
                                                          "step_duration", "step_length")})
    except ConfigError:
        summary.update({"mean_speed": float(g.speed), "fixed_point": float(g.fixed_point), "slope": float(g.slope),
                        "basin_min": math.nan, "basin_max": math.nan, "max_torque": float(np.abs(g.torque).max()),
                        "min_rz": float(g.rz.min()), "max_friction": float(np.max(np.abs(g.rx / g.rz))),
                        "step_duration": float(g.duration), "step_length": float(g.step_length)})
    summary = {k: summary[k] for k in SUMMARY_KEYS}
    _, fine = design.terms(g, safe=False)  # every constraint again on the finer grid, no safety margins
    fine_violations = {k: float(max(0.0, -np.min(np.real(v)))) for k, v in fine.items()}
    x = (np.array([float(v.get(cfg)) for v in design.vars]) - design.x0_values) / design.scales
    # the optimiser's own values where the closed form is the motion; else the walked cycle's
    groups = design.evaluate(x)["groups"] if walked is closed else design.terms(g)[1]
    active = tuple(k for k, v in groups.items() if np.min(v) < ACTIVE_TOL and k != "joint_limits")  # named below
    box = tuple(v.key for v, xi, (lo, hi) in zip(design.vars, x, design.bounds)
                if (lo is not None and xi - lo < 1e-6) or (hi is not None and hi - xi < 1e-6))
    active = active + tuple(f"bound {k}" for k in box)
    active = active + active_joint_limits(design, groups)
    curves = {"s": np.real(g.s), "sdot": np.sqrt(np.maximum(2.0 * np.real(g.zeta), 0.0)), "torque": np.real(g.torque),
              "rz": np.real(g.rz), "rx": np.real(g.rx), "cop": np.real(g.cop)}
    if walked is None:  # no cycle is walked: nothing to show of the closed form, which is not a motion
        summary["J"] = math.nan
        curves = {k: v if k == "s" else np.full_like(v, math.nan) for k, v in curves.items()}
    coeffs = path_type_of(cfg.path).construct(evaluator.p, cfg.path).coeffs
    return GaitReport(summary, active, fine_violations, curves, np.real(coeffs), to_yaml(cfg))


def active_joint_limits(design: Design, groups: dict) -> tuple[str, ...]:
    """Which bound of robot.joint_limits is active in ``groups`` (one block of points per bound)."""
    if "joint_limits" not in groups:
        return ()
    blocks = np.split(np.real(groups["joint_limits"]), len(design.joint_bounds))
    return tuple(joint_limit_label(b) for b, v in zip(design.joint_bounds, blocks) if np.min(v) < ACTIVE_TOL)


def validated(cfg):
    """``cfg`` re-validated from its plain values (as a YAML file of it would be) with its Problem built:
    raises ConfigError / ProblemError like any command."""
    from copwalk.config import config_from_dict
    from copwalk.problem import Problem

    again = config_from_dict(cfg.to_dict(), source=cfg.source)
    Problem.from_config(again)
    return again


def verify(cfg) -> Verification:
    """The full-order check: VERIFY_STEPS steps from sdot(0) = 1.1 x the cyclic one must complete and
    converge, with |torque| <= optimize.torque_limit and the friction needed, max |R_x/R_z|, within
    the optimiser's optimize.mu (the CoP on the foot: else the run stops)."""
    if getattr(cfg.path, "toe_roll", None) is not None:
        return verify_toe(cfg)
    from copwalk.analysis.simulate import simulate

    sim_cfg = dataclasses.replace(cfg, sim=dataclasses.replace(cfg.sim, steps=VERIFY_STEPS,
                                                               speed_factor=VERIFY_SPEED_FACTOR))
    sim = simulate(sim_cfg)
    conv = sim.convergence_step() if sim.steps_completed else None
    completed = sim.outcome.label == "completed"
    torque_ok = float(sim.max_torque) <= cfg.optimize.torque_limit
    friction = float(sim.friction_needed)
    friction_ok = friction <= cfg.optimize.mu  # NaN (no step) fails
    passed = bool(completed and conv is not None and torque_ok and friction_ok)
    why = [] if passed else [w for w, bad in (("did not complete: " + sim.outcome.message, not completed),
                                              ("did not converge", completed and conv is None),
                                              (f"max |torque| {float(sim.max_torque):.4g} N m over the limit",
                                               not torque_ok),
                                              (f"needs |R_x/R_z| = {friction:.4g} > mu = {cfg.optimize.mu:g}",
                                               not friction_ok)) if bad]
    return Verification(passed, sim.outcome.label, int(sim.steps_completed), conv, float(sim.max_torque),
                        float(sim.cop_min), float(sim.cop_max), "; ".join(why) or "ok", friction)


def verify_toe(cfg) -> Verification:
    """:func:`verify` of a toe-roll gait through the SciPy plant with contact modes
    (copwalk.analysis.toe_contact.simulate_toe, the numba loop having no pivot): the same start, steps
    and limits; converged when sdot at the impact stays within 1e-6 relative of the reduced cycle's.
    Its CoP range is the flat contact's heel to the toe (the run stops if the CoP leaves the foot)."""
    from copwalk.analysis.toe_contact import simulate_toe
    from copwalk.problem import Problem

    sim_cfg = dataclasses.replace(cfg, sim=dataclasses.replace(cfg.sim, speed_factor=VERIFY_SPEED_FACTOR))
    problem = Problem.from_config(sim_cfg)
    r = simulate_toe(problem, steps=VERIFY_STEPS, needs=True)
    ends = np.asarray(r["sdot_end"], float)
    fp = float(problem.cycle.fixed_point)
    close = np.abs(ends - fp) <= 1e-6 * fp
    conv = next((k + 1 for k in range(len(ends)) if close[k:].all()), None) if len(ends) else None
    completed = r["outcome"] == "completed"
    torque, friction = float(r["max_torque"]), float(r["friction_needed"])
    torque_ok, friction_ok = torque <= cfg.optimize.torque_limit, friction <= cfg.optimize.mu
    passed = bool(completed and conv is not None and torque_ok and friction_ok)
    starts = sorted(set(r["start_mode"]))
    why = [w for w, bad in ((f"did not complete: {r['outcome']} in step {len(ends) + 1}", not completed),
                            ("did not converge", completed and conv is None),
                            (f"max |torque| {torque:.4g} N m over the limit", not torque_ok),
                            (f"needs |R_x/R_z| = {friction:.4g} > mu = {cfg.optimize.mu:g}", not friction_ok)) if bad]
    msg = "; ".join(why) or "ok"
    msg += f" (rotation started: {', '.join(starts) or 'never'})"
    foot = cfg.robot.foot
    return Verification(passed, r["outcome"], len(ends), conv, torque, -float(foot.heel), float(foot.toe), msg,
                        friction)


def finite(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None
