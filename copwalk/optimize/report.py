"""Before and after: each gait summarised by the independent analyses (copwalk.analysis.poincare on
analysis.grid, the full-order simulation), the optimum's config re-validated as any file would be."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from copwalk.core.laws import LF_AFFINE
from copwalk.optimize.design import Design
from copwalk.problem.laws import law_of
from copwalk.optimize.gait import Evaluator, Gait, gait_sensitivity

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


def report(cfg, design: Design) -> GaitReport:
    """The summary of ``cfg``'s gait: J and the constraint margins on analysis.grid (this module's
    closed form), the fixed point, slope and basin from :func:`copwalk.analysis.poincare.analyse`."""
    from copwalk.analysis.poincare import analyse
    from copwalk.config import to_yaml
    from copwalk.errors import ConfigError
    from copwalk.problem.reference import path_coefficients

    evaluator = Evaluator(cfg, cfg.analysis.grid, clearance_points=CLEARANCE_CHECK)
    g: Gait = evaluator.gait(cfg)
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
    groups = design.evaluate(x)["groups"]
    active = tuple(k for k, v in groups.items() if np.min(v) < ACTIVE_TOL)
    box = tuple(v.key for v, xi, (lo, hi) in zip(design.vars, x, design.bounds)
                if (lo is not None and xi - lo < 1e-6) or (hi is not None and hi - xi < 1e-6))
    active = active + tuple(f"bound {k}" for k in box)
    curves = {"s": np.real(g.s), "sdot": np.sqrt(np.maximum(2.0 * np.real(g.zeta), 0.0)), "torque": np.real(g.torque),
              "rz": np.real(g.rz), "rx": np.real(g.rx), "cop": np.real(g.cop)}
    path = cfg.path
    coeffs = path_coefficients(evaluator.p, path.q_end_rad, path.dq_end_rad, path.q_mid_rad, path.alpha)
    return GaitReport(summary, active, fine_violations, curves, np.real(coeffs), to_yaml(cfg))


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
    converge, with |torque| <= optimize.torque_limit (the CoP on the foot: else the run stops)."""
    from copwalk.analysis.simulate import simulate

    sim_cfg = dataclasses.replace(cfg, sim=dataclasses.replace(cfg.sim, steps=VERIFY_STEPS,
                                                               speed_factor=VERIFY_SPEED_FACTOR))
    sim = simulate(sim_cfg)
    conv = sim.convergence_step() if sim.steps_completed else None
    completed = sim.outcome.label == "completed"
    torque_ok = float(sim.max_torque) <= cfg.optimize.torque_limit
    passed = bool(completed and conv is not None and torque_ok)
    why = [] if passed else [w for w, bad in (("did not complete: " + sim.outcome.message, not completed),
                                              ("did not converge", completed and conv is None),
                                              (f"max |torque| {float(sim.max_torque):.4g} N m over the limit",
                                               not torque_ok)) if bad]
    return Verification(passed, sim.outcome.label, int(sim.steps_completed), conv, float(sim.max_torque),
                        float(sim.cop_min), float(sim.cop_max), "; ".join(why) or "ok")


def finite(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None
