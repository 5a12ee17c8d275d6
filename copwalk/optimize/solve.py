"""Solving the gait design: SLSQP from each start with the exact gradients of
:class:`copwalk.optimize.design.Design`, the iteration history kept, the starts run through an
injected ``map`` (``builtins.map``, or a process pool's, as sweeps do: copwalk.sweep.executor_map).
"""

from __future__ import annotations

import builtins
import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize as sopt

from copwalk.optimize.design import GROUPS, Design

FEAS_TOL = 1e-6  # a constraint group counts as met when its scaled violation is below this


@dataclass(frozen=True)
class History:
    """One row per SLSQP iteration (row 0: the start)."""

    objective: np.ndarray  # (iterations,), scaled objective
    violations: dict  # group -> (iterations,) largest scaled violation
    parameters: np.ndarray  # (iterations, n) in the config's units
    keys: tuple[str, ...]


@dataclass(frozen=True)
class StartOutcome:
    """One start of the optimisation."""

    index: int
    start: np.ndarray  # parameter values at the start (config units)
    values: np.ndarray  # at the end
    objective_start: float  # scaled
    objective: float  # scaled
    feasible: bool
    max_violation: float
    success: bool
    message: str
    iterations: int
    evaluations: int
    seconds: float
    history: History = field(repr=False)


def _history(design: Design, xs: list) -> History:
    rows = [design.violations(x) for x in xs]
    names = [g for g in GROUPS if g in rows[0]]
    return History(objective=np.array([design.evaluate(x)["f"] for x in xs]),
                   violations={g: np.array([r[g] for r in rows]) for g in names},
                   parameters=np.array([design.values(x) for x in xs]), keys=tuple(v.key for v in design.vars))


def run_start(design: Design, x0, index: int = 0) -> StartOutcome:
    """SLSQP from the scaled point x0 (exact gradients; objective and constraints from one evaluation)."""
    t0 = time.perf_counter()
    x0 = np.asarray(x0, float)
    xs = [x0.copy()]
    evals = [0]

    def f(x):
        evals[0] += 1
        return design.evaluate(x)["f"]

    cons = [{"type": "ineq", "fun": lambda x: design.evaluate(x)["c"], "jac": lambda x: design.gradient(x)["dc"]}]
    res = sopt.minimize(f, x0, jac=lambda x: design.gradient(x)["df"], method="SLSQP", constraints=cons,
                        bounds=design.bounds, callback=lambda xk: xs.append(np.array(xk, float)),
                        options={"maxiter": design.opt.max_iter, "ftol": 1e-9})
    x = np.asarray(res.x, float)
    if not np.array_equal(xs[-1], x):
        xs.append(x)
    viol = design.violations(x)
    worst = max(viol.values())
    message = str(res.message)
    if worst > FEAS_TOL:  # SLSQP's iterates need not be feasible: keep the best feasible one seen, if any
        feasible = [(design.evaluate(p)["f"], i) for i, p in enumerate(xs) if max(design.violations(p).values()) <= FEAS_TOL]
        if feasible:
            _, i = min(feasible)
            x = xs[i]
            worst = max(design.violations(x).values())
            message += f"; its last iterate is infeasible, the best feasible iterate ({i}) kept"
    return StartOutcome(index=index, start=design.values(x0), values=design.values(x),
                        objective_start=design.evaluate(x0)["f"], objective=design.evaluate(x)["f"],
                        feasible=worst <= FEAS_TOL, max_violation=worst, success=bool(res.success),
                        message=message, iterations=int(getattr(res, "nit", len(xs) - 1)),
                        evaluations=evals[0], seconds=time.perf_counter() - t0, history=_history(design, xs))


def start_points(design: Design) -> list[np.ndarray]:
    """The config's gait, then ``starts - 1`` uniform perturbations of every free angle by up to
    ``perturb`` degrees (alpha and the CoP by the same fraction of their scales), seeded."""
    opt = design.opt
    rng = np.random.default_rng(opt.seed)
    points = [np.zeros(len(design.vars))]
    for _ in range(opt.starts - 1):
        u = rng.uniform(-1.0, 1.0, len(design.vars))
        step = np.array([opt.perturb if v.section == "path" and v.name != "alpha" else opt.perturb / 5.0 * v.scale
                         for v in design.vars]) / design.scales
        points.append(u * step)
    return points


def _one(task) -> StartOutcome:
    cfg, speed, j_scale, index, x0 = task
    return run_start(Design(cfg, speed=speed, j_scale=j_scale), x0, index)


@dataclass(frozen=True)
class Optimisation:
    """Every start's outcome and the best feasible one."""

    design: Design = field(repr=False)
    starts: list
    best: StartOutcome | None  # the feasible start of lowest objective (None: none feasible)

    @property
    def best_config(self):
        return None if self.best is None else self.design.config((self.best.values - self.design.x0_values)
                                                                 / self.design.scales)


def optimise(cfg, map=builtins.map, speed: float | None = None, starts=None) -> Optimisation:  # noqa: A002
    """Optimise ``cfg.optimize``'s objective from ``cfg``'s gait (and its perturbations) through ``map``.

    ``speed`` overrides optimize.speed; ``starts`` (scaled points) overrides the random starts."""
    design = Design(cfg, speed=speed)
    points = start_points(design) if starts is None else list(starts)
    tasks = [(cfg, design.speed, design.j_scale, i, x) for i, x in enumerate(points)]
    outcomes = sorted(map(_one, tasks), key=lambda o: o.index)
    feasible = [o for o in outcomes if o.feasible and math.isfinite(o.objective)]
    best = min(feasible, key=lambda o: o.objective) if feasible else None
    return Optimisation(design, outcomes, best)
