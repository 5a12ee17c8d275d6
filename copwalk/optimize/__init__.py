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
    the full-order check on the optimum."""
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
