"""The full-order hybrid system driven by ``scipy.integrate.solve_ivp``: an independent integrator and
event locator for the cross-check of :mod:`copwalk.core.hybrid` (tests) and its benchmark."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from copwalk.core import closed_loop as cl
from copwalk.core import correction as co
from copwalk.core.resets import impact_restart
from copwalk.core.laws import MODE_NATURAL
from copwalk.outcomes import Outcome
from copwalk.problem import Problem


def simulate_scipy(problem: Problem, steps: int | None = None, method: str = "RK45",
                   rtol: float | None = None, atol: float | None = None, x0: np.ndarray | None = None) -> dict:
    """The hybrid loop of :func:`run` with ``scipy.integrate.solve_ivp`` as integrator.

    Same right-hand side (:func:`copwalk.core.closed_loop.closed_loop`), same guards (one event function
    each, direction -1, terminal), same impact and restart (:func:`copwalk.core.resets.impact_restart`).
    The impact guard is armed by a first, upward, lift-off event. Returns a dict with ``outcome``,
    ``t``, ``sdot_end`` (per completed step), ``t_impact``, ``x_impact`` (pre-impact states),
    ``nfev`` and ``solutions`` (the solve_ivp results of each phase).
    """
    sim = problem.config.sim
    rtol = sim.rtol if rtol is None else rtol
    atol = sim.atol if atol is None else atol
    n_steps = int(sim.steps if steps is None else steps)
    ctrl = problem.ctrl.copy()  # a step's post-impact correction is written into it (control.correction)
    args = (problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.lp, ctrl, MODE_NATURAL)
    corrected = ctrl[cl.K_CORR + co.C_ON] != 0.0
    q0, d1, _ = problem.reference.point(0.0)
    closed_loop = cl.closed_loop
    guards = cl.guards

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
    missed = guard(cl.E_MISSED)
    missed.terminal, missed.direction = True, -1
    failures.append((missed, Outcome.GUARD_MISSED))
    lift = guard(cl.E_IMPACT)
    lift.terminal, lift.direction = True, 1
    impact = guard(cl.E_IMPACT)
    impact.terminal, impact.direction = True, -1

    x = problem.initial_state() if x0 is None else np.array(x0, dtype=np.float64)
    t = 0.0
    out = {"outcome": Outcome.COMPLETED, "sdot_end": [], "t_impact": [], "x_impact": [], "nfev": 0,
           "solutions": []}
    fail_events = [ev for ev, _ in failures]
    for _ in range(n_steps):
        if corrected:  # as core.correction_tangents.start: from the step's initial state, if it starts at s = 0
            b = (co.coefficients(x[cl.X_Q:cl.X_Q + 5], x[cl.X_DQ:cl.X_DQ + 5], x[cl.X_SD], q0, d1,
                                 ctrl[cl.K_CORR + co.C_BLEND]) if x[cl.X_S] == 0.0 else np.zeros((5, co.N_BERN)))
            ctrl[cl.K_CORR + co.C_B:cl.K_CORR + co.C_B + co.N_B] = b.ravel()
        # phase 1: until the swing foot is above the impact surface (arming), phase 2: until the impact
        phases = (lift, impact) if guard(cl.E_IMPACT)(t, x) <= 0.0 else (impact,)
        for ev in phases:
            sol = solve_ivp(fun, (t, sim.max_time), x, method=method, rtol=rtol, atol=atol,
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
        if x[cl.X_S] < ctrl[cl.K_SCUFF_S]:
            out.update(outcome=Outcome.SCUFF, t=t)
            return out
        out["sdot_end"].append(x[cl.X_SD])
        out["t_impact"].append(t)
        out["x_impact"].append(x.copy())
        x = impact_restart(problem.pp, problem.reference.coeffs, x, problem.restart)[0]
    out["t"] = t
    out["x_end"] = x
    out["sdot_end"] = np.array(out["sdot_end"])
    out["t_impact"] = np.array(out["t_impact"])
    return out
