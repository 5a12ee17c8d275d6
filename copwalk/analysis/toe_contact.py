"""The full-order plant with toe roll: the contact mode decided by the plant, driven by SciPy.

A reference implementation of the toe-rotation sub-phase in the full-order hybrid system (the
numba loop of copwalk.core.hybrid knows only the flat foot), in the shape of
:mod:`copwalk.analysis.scipy_check`: ``scipy.integrate.solve_ivp`` with one terminal event per
guard (direction -1).

Modes of a step. The controller uses the flat-foot law (copwalk.core.closed_loop) while s < s_r and
the foot is flat, the pivot law (copwalk.core.toe_loop: sddot from the foot row) once s >= s_r or the
foot turns. The plant's contact is flat until the flat contact would need the CoP beyond the toe,
then it pivots about the toe; it is flat again only through a heel impact (q_f back to 0), which is
the labelled failure ``heel_down`` for now. So a step is

* ``flat``: flat plant, flat law, until s = s_r (the controller's switch) or the CoP passes the toe
  (the plant's switch: the rotation starts early), or a failure. "Passes" is by the closed loop's
  K_COP_TOL (1e-6 m): law 2 holds the CoP exactly on the toe when it saturates there, which is still
  a flat contact, and round-off must not turn it into a rotation;
* at s = s_r with the foot flat: the pivot law's torques either need the CoP beyond the toe (the
  flat plant's own CoP with those torques is past l_max: the plant pivots at once) or not, and then
* ``late``: flat plant, pivot law, until the CoP reaches the toe (the rotation starts late);
* ``pivot``: the plant turns about its toe under the pivot law until the impact or a failure
  (the heel down, the toe lifting, ...).

The impact with the foot on its toe is copwalk.core.toe_impact (the foot's rate kept across it); the
old toe must then move upwards, else the step ends ``toe_stays`` (a label: no kernel code yet).
Each step reports where the rotation started (s and t; NaN if it never did). A step never starts on a
guard (the numba loop's rule, copwalk.core.events.violated; solve_ivp's events see crossings only): a
failure guard already violated at a step's start ends the run there, and a CoP beyond the toe there
makes the plant pivot at once (early).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from copwalk.analysis import toe_push as tp
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core import status
from copwalk.core import toe_loop as tl
from copwalk.core.biped import P_LMAX, P_LMIN, P_TOE_START
from copwalk.core.laws import MODE_NATURAL
from copwalk.core.footing import contact_guard, landing_code, touchdown_code
from copwalk.core.toe_impact import FOOT_RATE_KEPT, toe_impact
from copwalk.core.toe_model import ankle_from_toe_into
from copwalk.problem import Problem

FLAT_FAILURES = {cl.E_TOOK_OFF: "took_off", cl.E_HEEL: "cop_outside", cl.E_FELL: "fell_back",
                 cl.E_SING: "singular", cl.E_MISSED: "guard_missed", cl.E_SLIP: "slipped"}
PIVOT_FAILURES = {cl.E_TOOK_OFF: "took_off", cl.E_HEEL: "heel_down", cl.E_FELL: "fell_back",
                  cl.E_SING: "singular", cl.E_MISSED: "guard_missed", cl.E_SLIP: "slipped"}


def _event(fn, direction=-1):
    fn.terminal, fn.direction = True, direction
    return fn


def _flat_plant_pivot_law(problem, x, ctrl):
    """dx/dt (N_X) and the guards of the flat plant under the pivot law (the ``late`` mode): the pivot
    law's torques at q_f = 0, the flat plant's dynamics and CoP."""
    y = np.zeros(tl.N_XT)
    y[:cl.N_X] = x
    dxt, aux, _ = tl.pivot_closed_loop(y, problem.pc, problem.pp, problem.reference.coeffs, ctrl)
    torque = aux[cl.A_TQ:cl.A_TQ + 5].copy()
    dq = x[5:10].copy()
    ddq, l, rz = tp.late_dynamics(problem.pp, x, torque, ctrl)  # with a finite push's force
    dx = np.concatenate([dq, ddq, [x[cl.X_SD], dxt[cl.X_SD], torque @ dq]])
    g = np.ones(cl.N_EV)
    g[cl.E_TOOK_OFF] = rz
    tol = ctrl[cl.K_COP_TOL]
    g[cl.E_HEEL] = (l + problem.pp[P_LMIN] + tol) * rz
    g[cl.E_TOE] = (problem.pp[P_LMAX] + tol - l) * rz
    g[cl.E_FELL] = x[cl.X_SD]
    g[cl.E_IMPACT] = aux[cl.A_SWING] - aux[tl.A_LAND]
    g[cl.E_MISSED] = ctrl[cl.K_MISSED_S] - x[cl.X_S]
    # E_SLIP stays 1: cop_position gives no R_x (the late mode checks no friction cone yet)
    return dx, g, l


def _run(fun, guard, t, x, t_max, rtol, atol, events, dense=None, record=None):
    """solve_ivp until the first of ``events`` ({name: (guard index or callable, direction)}); with a
    list ``dense``, (t0, t_end, the interpolant) of the run is appended to it; with a callable
    ``record``, it is given the accepted points (times, states) up to the event (the last at it)."""
    fns, names = [], []
    for name, (which, direction) in events.items():
        if callable(which):
            fns.append(_event(lambda tt, xx, f=which: f(xx), direction))
        else:
            fns.append(_event(lambda tt, xx, i=which: guard(xx)[i], direction))
        names.append(name)
    sol = solve_ivp(lambda tt, xx: fun(xx), (t, t_max), x, method="RK45", rtol=rtol, atol=atol, events=fns,
                    dense_output=dense is not None)
    if dense is not None and sol.sol is not None:
        dense.append((t, sol.t[-1], sol.sol))
    if record is not None:
        record(sol.t, sol.y)
    if sol.status == -1:
        return "not_finite", sol.t[-1], sol.y[:, -1], sol.nfev
    hit = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
    if not hit:
        return "max_time", sol.t[-1], sol.y[:, -1], sol.nfev
    t_ev, i_ev = min(hit)
    return names[i_ev], t_ev, sol.y_events[i_ev][0].copy(), sol.nfev


NEEDS_SAMPLES = 200  # points of each mode's run where the torques and the friction needed are read


def _needs(problem, ctrl, dense, flat, pivot_aux) -> dict:
    """max |Gamma_i| and max |R_x / R_z| over the runs in ``dense`` (per mode: (t0, t1, interpolant)):
    the flat loop's and the pivoting loop's own torques and reactions; in the ``late`` mode (flat plant,
    pivot law) the pivot law's torques and the flat plant's reaction (copwalk.core.biped)."""
    from copwalk.core.biped import com_terms, ground_reaction
    from copwalk.core.biped import forward_dynamics as fd

    tq, fr = 0.0, 0.0
    for mode, runs in dense.items():
        for t0, t1, sol in runs:
            for tt in np.linspace(t0, t1, NEEDS_SAMPLES):
                x = sol(tt)
                if mode == "flat":
                    aux = flat(x)[1]
                    torque, rx, rz = aux[cl.A_TQ:cl.A_TQ + 5], aux[cl.A_RX], aux[cl.A_RZ]
                elif mode == "pivot":
                    aux = pivot_aux(x)
                    torque, rx, rz = aux[cl.A_TQ:cl.A_TQ + 5], aux[cl.A_RX], aux[cl.A_RZ]
                else:
                    y = np.zeros(tl.N_XT)
                    y[:cl.N_X] = x
                    torque = tl.pivot_closed_loop(y, problem.pc, problem.pp, problem.reference.coeffs, ctrl)[1][
                        cl.A_TQ:cl.A_TQ + 5].copy()
                    q, dq = x[:5].copy(), x[5:10].copy()
                    _, jac, quad = com_terms(problem.pp, q, dq)
                    rx, rz = ground_reaction(problem.pp, jac, quad, fd(problem.pp, q, dq, torque))
                tq = max(tq, float(np.max(np.abs(torque))))
                fr = max(fr, abs(float(rx / rz)))
    return {"max_torque": tq, "friction_needed": fr}


def simulate_toe(problem: Problem, steps: int = 3, x0: np.ndarray | None = None, ctrl: np.ndarray | None = None,
                 rtol: float | None = None, atol: float | None = None, needs: bool = False,
                 ground: np.ndarray | None = None, push: np.ndarray | None = None, t_max: float | None = None,
                 record: bool = False) -> dict:
    """Run ``steps`` steps of the full-order plant with the contact modes of the module docstring, from
    ``x0``: a flat-foot state (N_X) or one already pivoting (N_XT, q_f > 0); default the problem's start.

    ``ground`` (per step): the landing's height above the stance sole (None: flat ground); ``push``: a
    push array of copwalk.core.hybrid (``PU_*``: an impulse, a finite push, or with ``PU_STOP`` the run's
    end at that phase: copwalk.analysis.toe_push); ``t_max``: the run's time limit (sim.max_time).

    Returns a dict: ``outcome`` (a label), ``t``, ``step`` (1-based, where the run ended), and per
    completed step ``sdot_end`` (sdot at the impact), ``t_impact``, ``step_length`` (flat stance ankle
    to the next), ``rotation_s`` and ``rotation_t`` (where the plant started pivoting), ``start_mode``
    ("early": the CoP reached the toe before s_r, "at_s_r", "late": after it, "push": an impulse turned
    the foot), ``qf_impact``, ``v_toe`` (the old toe's velocity after the impact), ``x_impact`` (the
    15-state before it). With ``needs``, also ``max_torque`` (max |Gamma_i|, N m) and
    ``friction_needed`` (max |R_x / R_z|) of the run, sampled at NEEDS_SAMPLES points of each mode's
    interpolant (copwalk optimize's check). With ``record``, also ``segments``: per run of one mode,
    (mode, step number, times, states), the integrator's accepted points (copwalk.analysis.toe_record
    turns them into the time series); the integration is the same with or without it."""
    sim = problem.config.sim
    rtol = sim.rtol if rtol is None else rtol
    atol = sim.atol if atol is None else atol
    t_max = sim.max_time if t_max is None else t_max
    ctrl = problem.ctrl.copy() if ctrl is None else ctrl
    pc, pp, coeffs, cop, lp = problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.lp
    s_r = float(pc[P_TOE_START])
    out = {k: [] for k in ("sdot_end", "t_impact", "step_length", "rotation_s", "rotation_t", "start_mode",
                           "qf_impact", "v_toe", "x_impact")}
    out["nfev"] = 0
    out["segments"] = []
    ground = np.zeros(0) if ground is None else np.asarray(ground, dtype=np.float64)
    push_step = 0 if push is None else int(push[hy.PU_STEP])
    push_end = math.inf  # a finite push's end (s)

    def flat(x):
        return cl.closed_loop(x, pc, pp, coeffs, cop, lp, ctrl, MODE_NATURAL)

    def flat_fun(x):
        return flat(x)[0]

    def flat_guard(x):
        return cl.guards(x, flat(x)[1], ctrl)

    def pivot_fun(x):
        return tl.pivot_closed_loop(x, pc, pp, coeffs, ctrl)[0]

    def pivot_aux(x):
        return tl.pivot_closed_loop(x, pc, pp, coeffs, ctrl)[1]

    def pivot_guard(x):
        g = np.empty(cl.N_EV)
        tl.pivot_guards_into(x, tl.pivot_closed_loop(x, pc, pp, coeffs, ctrl)[1], ctrl, g)
        return g

    def late_fun(x):
        return _flat_plant_pivot_law(problem, x, ctrl)[0]

    def late_guard(x):
        return _flat_plant_pivot_law(problem, x, ctrl)[1]

    def soles(x):
        aux = np.zeros(cl.N_AUX)
        aux[cl.A_SOLE_HEEL], aux[cl.A_SOLE_TOE] = tp.sole_ends(pc, x)
        return aux

    def on_ground(gfun, h):  # the swing sole against the ground ahead (copwalk.core.footing)
        if h == 0.0:
            return gfun

        def g(x):
            v = gfun(x)
            v[cl.E_IMPACT] = contact_guard(v[cl.E_IMPACT], soles(x), ctrl, h)
            return v
        return g

    dense = {"flat": [], "late": [], "pivot": []} if needs else None

    def finish(outcome, t, step):
        out.update(outcome=outcome, t=t, step=step)
        if needs:
            out.update(_needs(problem, ctrl, dense, flat, pivot_aux))
        for k in ("sdot_end", "t_impact", "step_length", "rotation_s", "rotation_t", "qf_impact"):
            out[k] = np.array(out[k], dtype=float)
        return out

    def start_rotation(x, t, how):
        out["rotation_s"].append(x[cl.X_S])
        out["rotation_t"].append(t)
        out["start_mode"].append(how)

    pivoting = x0 is not None and len(x0) == tl.N_XT and x0[tl.X_QF] > 0.0
    if x0 is None:
        x = problem.initial_state()
    else:
        x = np.array(x0[:tl.N_XT] if pivoting else x0[:cl.N_X], dtype=np.float64)
    t = 0.0
    for k in range(1, steps + 1):
        h = float(ground[k - 1]) if k <= len(ground) else 0.0
        mode, start_mode = ("pivot", "given") if pivoting else ("flat", "")
        if pivoting:
            start_rotation(x, t, start_mode)
            pivoting = False
        guards = {"flat": on_ground(flat_guard, h), "late": on_ground(late_guard, h),
                  "pivot": on_ground(pivot_guard, h)}
        armed = guards[mode](x)[cl.E_IMPACT] > 0.0
        pending = None  # an event true at once: at the step's start, or made so by a push's jump
        if mode == "flat":  # never start on a guard (the numba loop's rule, core.events.violated)
            g0 = guards["flat"](x)
            failed = next((label for i, label in FLAT_FAILURES.items() if g0[i] <= 0.0), None)
            if failed is not None:  # e.g. a lighter plant's CoP beyond the heel just after the impact
                out["x_end"] = x
                return finish(failed, t, k)
            if g0[cl.E_TOE] <= 0.0:  # the flat contact needs the CoP beyond the toe at once: it pivots
                pending = "toe"
        while True:
            fun, guard, fails = {"flat": (flat_fun, guards["flat"], FLAT_FAILURES),
                                 "late": (late_fun, guards["late"], FLAT_FAILURES),
                                 "pivot": (pivot_fun, guards["pivot"], PIVOT_FAILURES)}[mode]
            if pending is None:
                events = {name: (i, -1) for i, name in fails.items()}
                events["impact" if armed else "lift"] = (cl.E_IMPACT, -1 if armed else 1)
                if mode != "pivot":
                    events["toe"] = (cl.E_TOE, -1)
                if mode == "flat":
                    events["s_r"] = (lambda xx: s_r - xx[cl.X_S], -1)
                if k == push_step:
                    events["push"] = (lambda xx: push[hy.PU_S] - xx[cl.X_S], -1)
                limit = min(t_max, push_end)
                keep = (lambda ts, ys, m=mode, n=k: out["segments"].append((m, n, ts, ys))) if record else None
                name, t, x, nfev = _run(fun, guard, t, x, limit, rtol, atol, events,
                                        None if dense is None else dense[mode], keep)
                out["nfev"] += nfev
                if name == "max_time" and t >= push_end:
                    name = "push_end"
            else:
                name, pending = pending, None
            if name == "lift":
                armed = True
                continue
            if name in ("push", "push_end"):
                if name == "push" and push[hy.PU_STOP] == 1.0:  # a Poincare section: the run ends here
                    out["x_end"] = x
                    return finish("completed", t, k)
                push_step = 0 if name == "push" else push_step
                if name == "push_end":
                    ctrl[cl.K_PUSH_FX] = ctrl[cl.K_PUSH_FZ] = 0.0
                    push_end = math.inf
                elif push[hy.PU_DURATION] > 0.0:  # the force I/d from here, for d
                    ctrl[cl.K_PUSH_FX] = push[hy.PU_IX] / push[hy.PU_DURATION]
                    ctrl[cl.K_PUSH_FZ] = push[hy.PU_IZ] / push[hy.PU_DURATION]
                    ctrl[cl.K_PUSH_POINT] = push[hy.PU_POINT]
                    push_end = t + push[hy.PU_DURATION]
                else:
                    jump = tp.pivot_impulse if mode == "pivot" else tp.flat_impulse
                    label, x = jump(pp, x, push[hy.PU_IX], push[hy.PU_IZ], int(push[hy.PU_POINT]), ctrl[cl.K_MU])
                    if label is not None:
                        out["x_end"] = x
                        return finish(label, t, k)
                    if mode != "pivot" and len(x) == tl.N_XT:  # the impulse turned the foot about its toe
                        start_rotation(x, t, "push")
                        start_mode, mode = "push", "pivot"
                        continue
                g = guard(x)  # the jump (of the state or of the force) may end the step at once
                bad = [nm for i, nm in fails.items() if g[i] <= 0.0]
                if bad:
                    out["x_end"] = x
                    return finish(bad[0], t, k)
                if mode != "pivot" and g[cl.E_TOE] <= 0.0:
                    pending = "toe"
                continue
            if name in ("toe", "s_r"):
                if name == "s_r":  # the controller turns to the pivot law: does the foot have to turn?
                    x[cl.X_S] = max(x[cl.X_S], s_r)  # the located root, taken on the rotation's side
                    _, _, l_late = _flat_plant_pivot_law(problem, x, ctrl)
                    if l_late <= pp[P_LMAX] + ctrl[cl.K_COP_TOL]:
                        mode = "late"
                        continue
                start_mode = start_mode or ("early" if mode == "flat" and name == "toe" else
                                            "late" if mode == "late" else "at_s_r")
                start_rotation(x, t, start_mode)
                x = np.concatenate([x, [0.0, 0.0]])
                mode = "pivot"
                continue
            if name != "impact":
                out["x_end"] = x  # the state at the failure
                return finish(name, t, k)
            break
        if h != 0.0:  # on the next foothold, or a stub at its face, or short of the edge
            z = {"flat": flat_guard, "late": late_guard, "pivot": pivot_guard}[mode](x)[cl.E_IMPACT]
            code = touchdown_code(z, soles(x), ctrl, h)
            if code != status.IMPACT:
                out["x_end"] = x
                return finish("stubbed" if code == status.STUBBED else "scuff", t, k)
        if x[cl.X_S] < ctrl[cl.K_SCUFF_S]:
            return finish("scuff", t, k)
        x_pre = x
        if mode != "pivot":  # landed with the foot flat: the flat impact
            out["rotation_s"].append(math.nan)
            out["rotation_t"].append(math.nan)
            out["start_mode"].append("none")
            x = np.concatenate([x, [0.0, 0.0]])
        Q, dQ = tp.to_q(x)
        q_new, dq_new, impulse, _, v_toe, swing = toe_impact(pp, Q, dQ, FOOT_RATE_KEPT)
        if landing_code(impulse[0], impulse[1], ctrl) != status.IMPACT:
            out["x_end"] = x_pre
            return finish("impossible_impact", t, k)
        out["sdot_end"].append(x[cl.X_SD])
        out["t_impact"].append(t)
        out["x_impact"].append(x_pre.copy())
        ank = np.empty(6)
        ankle_from_toe_into(pp, x[tl.X_QF], ank, 0)
        out["step_length"].append(ank[0] + pp[P_LMAX] + swing[0])
        out["qf_impact"].append(x[tl.X_QF])
        out["v_toe"].append(v_toe)
        if mode == "pivot" and not v_toe[1] > 0.0:
            return finish("toe_stays", t, k)
        x_new = np.zeros(cl.N_X)
        x_new[:5], x_new[5:10] = q_new, dq_new
        d1 = coeffs[:, 1]
        x_new[cl.X_SD] = x[cl.X_SD] / problem.restart if problem.restart > 0.0 else float(d1 @ dq_new / (d1 @ d1))
        x = x_new
    out["x_end"] = x
    return finish("completed", t, steps)


def return_map_jacobian(problem: Problem, x0: np.ndarray, h: float = 1e-6, rtol: float = 1e-12,
                        atol: float = 1e-12) -> np.ndarray:
    """Central differences of the full-order return map at the section s = 0 after an impact, in the
    coordinates (q, dq, sdot) (11; s = 0 and W = 0 on the section): the monodromy matrix of one step
    with the flat -> pivot switch, the pivot sub-phase and the toe landing inside. Each column's
    runs must end like the unperturbed one (completed); a failure is a ValueError."""
    idx = list(range(10)) + [cl.X_SD]
    jac = np.empty((11, 11))
    for j, k in enumerate(idx):
        ends = []
        for sign in (1.0, -1.0):
            x = np.array(x0[:cl.N_X], dtype=np.float64)
            x[k] += sign * h
            r = simulate_toe(problem, steps=1, x0=x, rtol=rtol, atol=atol)
            if r["outcome"] != "completed":
                raise ValueError(f"coordinate {k} perturbed by {sign * h:g}: the step ended {r['outcome']}")
            ends.append(r["x_end"][idx])
        jac[:, j] = (ends[0] - ends[1]) / (2.0 * h)
    return jac
