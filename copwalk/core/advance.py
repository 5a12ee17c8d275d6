"""The stretch of the hybrid loop (:mod:`copwalk.core.hybrid`) between two events: accepted DOPRI5 steps
with their tangent columns until a guard crosses, in one kernel compiled apart without reference
counts (:func:`advance_to_event`, called once per event by the driver; why: copwalk.core.hybrid).

``loop``, ``opt``, ``work``, ``run`` are copwalk.core.hybrid's ``Loop``, ``Options``, ``Work`` and ``Run``.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from copwalk.core.jit import inline_kernel, nrt_free_jit

from copwalk.core import status
from copwalk.core.closed_loop import A_SAT, E_IMPACT, N_AUX, N_X
from copwalk.core.dopri import EPS, attempt, step_factor, tangent_error
from copwalk.core.events import N_G, first_event
from copwalk.core.laws import MODE_HEEL, MODE_TOE
from copwalk.core.step_table import T_LIMIT_TIME, T_SAT_TIME, update_stats, write_point
from copwalk.core.variational import N_V

# ---- counts (Run.counts, returned): right-hand side evaluations, steps, switches ------------------
C_RHS = 0
C_ACCEPTED = 1
C_REJECTED = 2
C_SWITCHES = 3
N_C = 4

Phase = namedtuple("Phase", ("step", "row", "ground", "s_push", "mode", "mode_events"))
Phase.__doc__ = """What holds between two events of a step: its number (1-based) and table row, its
ground, the push's phase (2: none left), law 2's branch in use and whether its switches are events."""
Segment = namedtuple("Segment", ("reason", "t", "h_abs", "tan_err", "n_rec", "armed", "best", "theta", "t_new", "h",
                                 "min_step"))
Segment.__doc__ = """The integration between two events, in and out of :func:`advance_to_event`: why it
returned (status.AT_EVENT, NO_STEP, AT_MAX_TIME, RECORD_FULL), the time, the next step size, the
tangents' accumulated error, the points recorded, whether the impact guard is armed; at an event, its
guard, its theta in the accepted step [t, t_new] of size h, and the smallest step size at t."""


@inline_kernel
def advance(loop, opt, work, run, t, h_abs, mode, jac, grads):
    """One accepted DOPRI5 step from (t, run.y) with its tangent columns, after SciPy's step-size
    control has rejected as many attempts as it takes: the trial point in ``work`` (y_new, K, aux_new).
    Returns (accepted: false once the step size underflows or the step budget is spent; t_new; h; the
    next step size; the smallest step size at t)."""
    counts = run.counts
    y = run.y
    f = run.f
    min_step = 10.0 * EPS * max(abs(t), 1e-300)
    rejected = False
    accepted = False
    h = 0.0
    t_new = t
    while not accepted:
        if h_abs < min_step or counts[C_ACCEPTED] + counts[C_REJECTED] >= opt.max_steps:
            break
        t_new = t + h_abs
        if t_new > opt.t_max:
            t_new = opt.t_max
        h = t_new - t
        h_abs = h
        en = attempt(loop, work, y, f, h, opt.rtol, opt.atol, mode, opt.ncol, opt.forced, jac, grads)
        counts[C_RHS] += 6
        h_abs *= step_factor(en, rejected)
        if en < 1.0:
            accepted = True
        else:
            rejected = True
            counts[C_REJECTED] += 1
    if accepted:
        counts[C_ACCEPTED] += 1
    return accepted, t_new, h, h_abs, min_step


@inline_kernel
def limit_times(table, row, mode, dt, aux_from, aux_to):
    """The step's time with law 2's CoP on a foot limit and with a torque at its limit (trapezoid)."""
    if mode == MODE_HEEL or mode == MODE_TOE:
        table[row, T_LIMIT_TIME] += dt
    table[row, T_SAT_TIME] += 0.5 * dt * ((aux_from[A_SAT] != 0.0) + (aux_to[A_SAT] != 0.0))


@inline_kernel
def accept(opt, work, run, row, t, t_new, h, mode, armed):
    """Move the run to the end of the accepted step [t, t_new] (no event on it). Returns (whether the
    impact guard is armed now, the tangents' local error estimate of the step)."""
    n = N_X + N_V * opt.ncol
    K = work.K  # every array out of its tuple once: each access of a field costs a reference count
    y_new = work.y_new
    aux_new = work.aux_new
    g_new = work.g_new
    y = run.y
    f = run.f
    aux = run.aux
    g_old = run.g_old
    err = tangent_error(K, h, N_X, n) if opt.ncol > 0 else 0.0
    limit_times(run.table, row, mode, t_new - t, aux, aux_new)
    for i in range(n):
        y[i] = y_new[i]
        f[i] = K[6, i]
    for i in range(N_AUX):
        aux[i] = aux_new[i]
    for i in range(N_G):
        g_old[i] = g_new[i]
    if not armed and g_new[E_IMPACT] > 0.0:
        armed = True
    update_stats(run.stats, aux)
    return armed, err


@nrt_free_jit
def advance_to_event(loop, opt, work, run, rec, phase, seg, jac, grads):
    """Accepted steps from ``seg``'s time on until a guard crosses, no step is accepted, the time is up or
    the record buffer is full (:class:`Segment`). One kernel compiled apart, without reference counts,
    for the whole stretch: the stage kernels it inlines cost no call and no count per step."""
    y = run.y
    aux = run.aux
    t = seg.t
    h_abs = seg.h_abs
    tan_err = seg.tan_err
    n_rec = seg.n_rec
    armed = seg.armed
    mode = phase.mode
    best = np.int64(-1)
    theta = 0.0
    while True:
        accepted, t_new, h, h_abs, min_step = advance(loop, opt, work, run, t, h_abs, mode, jac, grads)
        if not accepted:
            return Segment(np.int64(status.NO_STEP), t, h_abs, tan_err, n_rec, armed, best, theta, t_new, h, min_step)
        best, theta, n_loc = first_event(loop, work, y, h, run.g_old, mode, phase.ground, phase.s_push, armed,
                                         phase.mode_events)
        run.counts[C_RHS] += n_loc
        if best >= 0:
            return Segment(np.int64(status.AT_EVENT), t, h_abs, tan_err, n_rec, armed, best, theta, t_new, h, min_step)
        armed, err = accept(opt, work, run, phase.row, t, t_new, h, mode, armed)
        if opt.ncol > 0:
            tan_err += err
        t = t_new
        if opt.record:
            if n_rec >= rec.shape[1]:
                return Segment(np.int64(status.RECORD_FULL), t, h_abs, tan_err, n_rec, armed, best, theta, t_new, h,
                               min_step)
            write_point(rec, n_rec, t, y, aux, phase.step)
            n_rec += 1
        if t >= opt.t_max:
            return Segment(np.int64(status.AT_MAX_TIME), t, h_abs, tan_err, n_rec, armed, best, theta, t_new, h,
                           min_step)
