"""Gait design (`copwalk optimize`, docs/optimize.md): the reference path and CoP profile that minimise
the paper's torque criterion (or the slope, or maximise the basin) under the robot's constraints.

>>> from copwalk import load_config
>>> from copwalk.optimize import design_gait
>>> result = design_gait(load_config("configs/rabbit-point-foot.yaml"))
>>> result.best_config, result.before.summary, result.after.summary, result.verification

Layers: :mod:`~copwalk.optimize.gait` (law 1's cycle in closed form on the zero-dynamics table,
dtype-generic), :mod:`~copwalk.optimize.design` (variables, objective, constraints, complex-step
gradients), :mod:`~copwalk.optimize.solve` (SLSQP, starts through an injected ``map``),
:mod:`~copwalk.optimize.report` (before / after by the independent analyses, the full-order check).
Analysis-level numerics: no click, h5py or matplotlib here.
"""

from __future__ import annotations

import builtins
import dataclasses
from dataclasses import dataclass, field

from copwalk.optimize.report import GaitReport, Verification, report, validated, verify
from copwalk.optimize.solve import Optimisation, StartOutcome, optimise


@dataclass(frozen=True)
class DesignResult:
    """What `copwalk optimize` reports and stores."""

    optimisation: Optimisation = field(repr=False)
    speed: float  # the required mean speed, m/s
    before: GaitReport
    after: GaitReport | None  # None when no start ended feasible
    verification: Verification | None
    best_config: object | None  # the optimum as a validated Config
    error: str = ""  # why there is no optimum ("" if there is one)
    stages: tuple = ()  # optimize.degree: (degree, J of its optimum or nan) of each degree on the way

    @property
    def starts(self) -> list[StartOutcome]:
        return self.optimisation.starts

    @property
    def outcome(self):
        """OPTIMAL (a feasible optimum that passed the full-order check), UNVERIFIED (it failed the
        check) or INFEASIBLE (no optimum): copwalk.outcomes.Outcome, as a sweep cell stores it."""
        from copwalk.outcomes import Outcome

        if self.best_config is None:
            return Outcome.INFEASIBLE
        return Outcome.OPTIMAL if self.verification.passed else Outcome.UNVERIFIED


def design_gait(cfg, map=builtins.map, speed: float | None = None, starts=None) -> DesignResult:  # noqa: A002
    """Optimise ``cfg.optimize``'s objective from ``cfg``'s gait, then summarise before and after and run
    the full-order check on the optimum. With ``optimize.degree``, a Bezier path of that degree
    (:func:`design_by_degree`)."""
    if cfg.optimize.degree is not None:
        return design_by_degree(cfg, map=map, speed=speed, starts=starts)
    return _design(cfg, map, speed, starts)


def at_degree(cfg, degree: int):
    """``cfg`` with its path as a Bezier path of ``degree``: the same curve (converted, then raised by
    exact degree elevation), completed; the four-point decision variables become path.bezier."""
    import numpy as np

    from copwalk.config import PathConfig
    from copwalk.optimize.design import FOUR_POINT_FREE
    from copwalk.problem import Problem
    from copwalk.problem.paths import elevate, monomial_to_bezier

    ctrl = monomial_to_bezier(Problem.from_config(cfg).reference.coeffs)
    if ctrl.shape[1] - 1 > degree:
        raise ValueError(f"optimize.degree: {degree} is below the path's own degree {ctrl.shape[1] - 1}")
    while ctrl.shape[1] - 1 < degree:
        ctrl = elevate(ctrl)
    rows = tuple(tuple(float(x) for x in row) for row in np.degrees(np.real(ctrl)))
    free: list[str] = []
    for item in cfg.optimize.free:
        item = "path.bezier" if item.split("[")[0] in FOUR_POINT_FREE else item
        if item not in free:
            free.append(item)
    return dataclasses.replace(cfg, path=PathConfig(bezier=rows),
                               optimize=dataclasses.replace(cfg.optimize, free=tuple(free), degree=None))


def design_by_degree(cfg, map=builtins.map, speed: float | None = None, starts=None) -> DesignResult:  # noqa: A002
    """``optimize.degree``: optimise at the start's degree, raise the optimum by one degree (the same curve,
    so a feasible start of the same objective), optimise again, up to the degree asked; a degree whose
    optimum is worse than its start keeps the start, so the degree-M optimum is never worse than the
    degree-(M - 1) one. Returns the last degree's result with the first one's "before"."""
    import math

    from copwalk.problem import Problem

    target = cfg.optimize.degree
    degree = Problem.from_config(cfg).reference.coeffs.shape[1] - 1
    current = at_degree(cfg, degree)
    first = result = _design(current, map, speed, starts)
    stages = [(degree, _objective(result))]
    while degree < target and result.best_config is not None:
        degree += 1
        start = at_degree(result.best_config, degree)
        start = dataclasses.replace(start, optimize=dataclasses.replace(start.optimize, starts=1))
        nxt = _design(start, map, result.speed, None)
        if nxt.best_config is None or not _objective(nxt) <= _objective(result) * (1 + 1e-12):
            kept = dataclasses.replace(start, optimize=dataclasses.replace(start.optimize, max_iter=0))
            nxt = _design(kept, map, result.speed, None)  # the raised optimum itself, checked
        result = nxt
        stages.append((degree, _objective(result)))
    if degree < target:  # stopped: no optimum to raise
        stages.append((target, math.nan))
    return dataclasses.replace(result, before=first.before, stages=tuple(stages))


def _objective(result: DesignResult) -> float:
    """The optimum's objective in its own units (J, slope^2, the GSN, minus the basin's width or log ratio):
    each degree's Design scales it by its own start."""
    import math

    best, design = result.optimisation.best, result.optimisation.design
    if best is None:
        return math.nan
    scale = {"torque": design.j_scale, "gsn": design.gsn_scale, "basin": design.width_scale,
             "basin_ratio": design.ratio_scale}.get(design.opt.objective, 1.0)
    return float(best.objective) * scale


def _design(cfg, map, speed, starts) -> DesignResult:  # noqa: A002
    from copwalk.errors import ConfigError

    opt = optimise(cfg, map=map, speed=speed, starts=starts)
    design = opt.design
    before = report(cfg, design)
    if opt.best is None:
        return DesignResult(opt, design.speed, before, None, None, None, "no start ended feasible")
    try:
        best = validated(opt.best_config)
    except ConfigError as exc:
        return DesignResult(opt, design.speed, before, None, None, None, f"the optimum is not a valid config: {exc}")
    return DesignResult(opt, design.speed, before, report(best, design), verify(best), best)


def check_gait(cfg):
    """``cfg``'s gait as it is, without optimising: (its GaitReport, the full-order Verification).
    Raises ConfigError if it is not a valid, admissible config."""
    from copwalk.optimize.design import Design

    again = validated(cfg)
    return report(again, Design(again)), verify(again)


def continuation(cfg, speeds, map=builtins.map) -> list[DesignResult]:  # noqa: A002
    """A family of gaits over ``speeds`` (m/s), each started from its neighbour's optimum (one start
    each; a speed with no feasible optimum restarts the next one from the last feasible)."""
    out = []
    current = dataclasses.replace(cfg, optimize=dataclasses.replace(cfg.optimize, starts=1))
    for v in speeds:
        res = design_gait(current, map=map, speed=float(v))
        out.append(res)
        if res.best_config is not None:
            current = res.best_config
    return out


__all__ = ["DesignResult", "GaitReport", "Verification", "check_gait", "continuation", "design_gait"]
