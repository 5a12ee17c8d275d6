"""The hybrid system: steps of the closed loop (:mod:`copwalk.core.closed_loop`) separated by impacts,
with the state-transition matrix of :mod:`copwalk.core.variational` carried along on request.

The integrator is SciPy's RK45 (:mod:`copwalk.core.dopri`: Dormand-Prince 5(4), same tableau, error
norm and step-size control). Events follow SciPy's semantics: every guard has the direction -1
(a crossing from > 0 to <= 0); a sign change is bracketed on an accepted step and its root located on
that step's quartic dense output by the Illinois method; the earliest root wins (ties to the lower
guard index). A guard already violated when a step starts ends the run there; the impact guard is
armed only once the swing foot has been above the impact surface.

Two events do not end a step. Law 2's switch of branch of (31) (``E_MODE``): the integration restarts
at the switch in the new branch, so that no step straddles the kink of sddot and the tangents see
each branch's own Jacobian (and the saltation matrix where sddot jumps). A push (``E_PHASE``, at a
given s of a given step): an impulse on the hip or the torso (:mod:`copwalk.core.resets`), or, with
``PU_STOP``, the end of the run there (a mid-step Poincare section, copwalk.analysis.mfpt), or, with
``PU_DURATION`` > 0, the start of a constant force (:mod:`copwalk.core.push_force`) whose end is a time
event: the stretch's time limit becomes the push's end, where the step lands and :func:`end_push`
switches the force off.

At an impact the plant's impact map (12) is applied on the ground of that step (``ground``: the next
foothold's height above the stance sole), s restarts at 0 and sdot by the restart rule of
:func:`copwalk.core.resets.impact_restart`.

Per-step table (``T_*``) and recorded time series (``TS_*``): :mod:`copwalk.core.step_table`.

The loop (:func:`simulate_steps`) is a driver over five kernels, in the shape of SciPy's ``ivp.py``:
:func:`start_step` (the field, the branch of law 2, the table row and the guards at a step's start),
:func:`copwalk.core.advance.advance` (one accepted DOPRI5 step with its tangent columns, rejected
attempts included),
:func:`copwalk.core.events.first_event` (bracket and locate the earliest guard on the dense output),
:func:`switch_or_push` (law 2's switch of branch or the push, after which the integration restarts)
and :func:`impact` (the impact map, the tangents' saltation, the restart); ``accept`` and
:func:`move_to_event` move the run to the accepted point or to the event; ``Phase`` and ``Segment``
carry a stretch between events in and out of ``advance_to_event`` (:mod:`copwalk.core.advance`).
Their arguments are named tuples: :class:`Loop` and :class:`Options` read only, :class:`Work`
scratch, :class:`Run` the run's state and records. The tangent scratch ``jac``, ``grads`` stays a
positional argument of every kernel that reaches the tangents; a plain run passes the arrays too and
skips the tangents at run time (``ncol`` 0), so that plain and tangent runs are one compiled loop
(docs/compile.md, "The cold test suite"). The loop's internal codes are ``status.CONTINUE``, ``IMPACT``
and ``SECTION``.

The stage kernels are inlined in numba's IR (``inline_kernel``): a kernel compiled apart links in and
optimises again the whole closed loop below it; the stretch between two events (``advance``,
``first_event``, ``accept``) is one kernel compiled apart without reference counts,
:func:`copwalk.core.advance.advance_to_event`, called once per event (why, with the measurements:
docs/compile.md, "The hybrid loop's kernels").
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from copwalk.core.jit import inline_kernel, kernel, nrt_free_jit

from copwalk.core import status
from copwalk.core.closed_loop import (A_ERR, A_MODE, A_SWING, E_IMPACT, E_MODE, EVENT_CODE, K_CORR, K_IMPACT_H,
                                      K_MAX_STEPS, K_MU, K_PUSH_FX, K_PUSH_FZ, K_PUSH_POINT, K_SCUFF_S, N_AUX, N_X,
                                      RHS_FULL, RHS_LEAN, W_SIZE, X_S, X_SD, rhs)
from copwalk.core.biped import P_HP
from copwalk.core.footing import impact, touchdown_code
from copwalk.core.advance import C_ACCEPTED, C_REJECTED, C_RHS, C_SWITCHES, N_C  # noqa: F401 (Result.counts' layout)
from copwalk.core.advance import Phase, Segment, advance_to_event, limit_times
from copwalk.core.cl_laws import tag_of
from copwalk.core.dopri import dense_into, initial_step, tangent_error
from copwalk.core.events import E_PHASE, N_G, guards_at, violated
from copwalk.core.laws import LF_BRANCHES, MODE_FREE, MODE_NATURAL, NATURAL, has_flag
from copwalk.core.resets import apply_push, switch_saltation
from copwalk.core.step_table import (N_T, N_TS, T_ANKLE_X, T_ANKLE_Z, T_DURATION, T_E0, T_ERR0, T_LIMIT_TIME, T_S1,
                                     T_SAT_TIME, T_SD0, T_STEP, T_SWITCHES, T_T0, T_WORK, all_finite, end_step,
                                     record_point, step_energy, update_stats)
from copwalk.core.variational import GRAD_SHAPE, JAC_SHAPE, N_V, field
from copwalk.core.correction import C_ON
from copwalk.core.correction_tangents import clear_columns, run_ctrl, switch_guard_tangents
from copwalk.core.correction_tangents import start as correction_start

# ---- a push (E_PHASE): one impulse at a given s of a given step -------------------------------------
PU_STEP = 0  # 1-based step of the push (0: none)
PU_S = 1  # the phase s at which it is applied
PU_IX = 2  # impulse, N s (forward positive)
PU_IZ = 3  # impulse, N s (upward positive)
PU_POINT = 4  # copwalk.core.resets.PUSH_HIP or PUSH_TORSO
PU_COL = 5  # first tangent column that receives the unit-impulse responses (x, z); ncol: none
PU_FORCED = 6  # tangent column forced by a unit offset of the stance-ankle torque (variational.field); ncol: none
PU_STOP = 7  # 1: no impulse, the run ends (COMPLETED) at phase PU_S of step PU_STEP (a Poincare section)
PU_DURATION = 8  # s; > 0: a constant force (PU_IX, PU_IZ) / PU_DURATION from PU_S on for that long
#                  (copwalk.core.push_force; plain runs only: the tangents do not see the force); 0: the impulse
N_PU = 9

# ---- linearisation at each impact (lin[step, L_*, column]; the last column: a unit ground rise) ---
L_TIME = 0  # impact time
L_SDOT = 1  # sdot_k(1)
L_LENGTH = 2  # step length
N_L = 3

RESTART_PROJECT = 0.0  # sdot+ = least-squares projection of dq+ on q'(0) (any other value: sdot-/alpha)
PROBE_T = 1e-7  # s: the branch of law 2 after a switch (or at a step's start) is read this far ahead
MAX_SWITCHES = 10000  # branch switches per run before law 2 is left to the (continuous) projection

# ---- the kernels' arguments (numba passes a named tuple of arrays as one argument) ----------------
Loop = namedtuple("Loop", ("pc", "pp", "coeffs", "cop", "lp", "ctrl", "law"))
Loop.__doc__ = """The closed loop's packed inputs, read only: the controller's and the plant's robot
(core.biped.P_*), the path's coefficients, the CoP profile, the law (core.laws.LP_*), the control
vector (core.closed_loop.K_*), the law's tag (core.cl_laws: its type chooses the law's hooks)."""
Options = namedtuple("Options", ("rtol", "atol", "t_max", "ncol", "forced", "law2", "max_steps", "restart",
                                 "record", "ground", "push"))
Options.__doc__ = """What the run was asked for, read only: tolerances, time limit, tangent columns (the
forced one: ncol for none), whether the law has branches, the integrator's step budget, the restart
rule, whether to record the time series, each step's ground (n_steps,), the push (PU_*)."""
Work = namedtuple("Work", ("K", "y_new", "f_new", "aux_new", "g_new", "y_st", "f_tmp", "aux_tmp", "y_ev", "f_ev",
                           "aux_ev", "g_tmp", "w"))
Work.__doc__ = """Scratch, allocated once per run: DOPRI5's stages K (7, n) and trial point (y_new, f_new,
aux_new, its guards g_new), a stage / probe point (y_st, f_tmp, aux_tmp), the event point (y_ev, f_ev,
aux_ev, g_tmp), the closed loop's workspace w."""
Run = namedtuple("Run", ("y", "f", "aux", "g_old", "stats", "ankle", "counts", "table", "lin", "gcol"))
Run.__doc__ = """The run's state at its current point (y, f = dy/dt, aux, its guards g_old; the step's
running stats; the stance ankle) and its records (counts C_*, the per-step table, the linearisation
at each impact, the post-impact tangent of a ground rise)."""
Result = namedtuple("Result", ("code", "t", "step", "s_end", "y", "ankle", "table", "rec", "counts", "lin", "gcol",
                               "tan_err"))
Result.__doc__ = "What :func:`simulate_steps` returns (a tuple: callers may unpack it)."


@nrt_free_jit
def _branch(y, f, loop, work, law2):
    """Law 2's branch of (31) for the motion from (t, y) on, read PROBE_T ahead on dy/dt = f (a state
    on a switch is ambiguous); MODE_FREE for law 1."""
    if not law2:
        return MODE_FREE
    y_st = work.y_st
    for i in range(N_X):
        y_st[i] = y[i] + PROBE_T * f[i]
    rhs(y_st, work.f_tmp, work.aux_tmp, loop.pc, loop.pp, loop.coeffs, loop.cop, loop.lp, loop.ctrl, work.w,
        RHS_LEAN, NATURAL, loop.law)
    return int(work.aux_tmp[A_MODE])


def tangent_work(ncol: int):
    """(jac, grads) for :func:`simulate_steps`: the tangents' scratch arrays, for a plain run (``ncol``
    0) as well, so that plain and tangent runs share one compiled loop (docs/compile.md)."""
    return np.zeros(JAC_SHAPE), np.zeros(GRAD_SHAPE)


@inline_kernel
def start_step(loop, opt, work, run, row, t, step, ground, s_push, jac, grads):
    """Step ``step`` starts at (t, run.y): the field there in law 2's branch for the motion ahead, the
    start of the table's row, the step's stats and guards. Returns (code: status.CONTINUE, or the
    outcome when the state is not finite, a guard is already violated or the time is up, the row then
    closed; the branch; whether the impact guard is armed; whether law 2's switches are events; the
    first step size)."""
    y = run.y
    f = run.f
    aux = run.aux
    table = run.table
    stats = run.stats
    counts = run.counts
    pc, pp, coeffs, cop, lp, ctrl, law = loop
    correction_start(ctrl, coeffs, y, opt.ncol)  # the post-impact correction of this step, if any
    c0 = rhs(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, NATURAL, law)
    counts[C_RHS] += 1
    mode = _branch(y, f, loop, work, opt.law2)
    if opt.law2 or opt.ncol > 0:  # the field in the branch in use, with the tangents
        c1 = field(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, mode, opt.ncol, opt.forced, jac,
                   grads, law)
        c0 = c1 if c0 == status.COMPLETED else c0
        counts[C_RHS] += 2 if opt.law2 else 1
    table[row, T_STEP] = step
    table[row, T_T0] = t
    table[row, T_SD0] = y[X_SD]
    table[row, T_ERR0] = aux[A_ERR]
    table[row, T_ANKLE_X] = run.ankle[0]
    table[row, T_ANKLE_Z] = run.ankle[1]
    table[row, T_E0] = step_energy(pp, y, run.ankle[1])
    table[row, T_SWITCHES] = 0.0
    table[row, T_LIMIT_TIME] = 0.0
    table[row, T_SAT_TIME] = 0.0
    stats[0] = np.inf
    stats[1] = 0.0
    stats[2] = np.inf
    stats[3] = -np.inf
    stats[4] = 0.0
    update_stats(stats, aux)
    guards_at(y, aux, ctrl, run.g_old, ground, s_push)
    if not (all_finite(y) and all_finite(f)):
        code = status.NOT_FINITE
    elif c0 != status.COMPLETED:
        code = c0
    else:
        code = violated(run.g_old)
    if code == status.CONTINUE and t >= opt.t_max:
        code = status.MAX_TIME
    if code != status.CONTINUE:  # the run ends where the step starts
        end_step(table, row, t, y, aux, stats)
        table[row, T_DURATION] = 0.0
        table[row, T_WORK] = 0.0
        return code, mode, False, False, 0.0
    armed = run.g_old[E_IMPACT] > 0.0
    mode_events = opt.law2 and counts[C_SWITCHES] < MAX_SWITCHES
    if opt.law2 and not mode_events:
        mode = MODE_NATURAL
    h_abs = initial_step(loop, work, y, f, opt.rtol, opt.atol, opt.t_max - t, mode)
    counts[C_RHS] += 1
    return code, mode, armed, mode_events, h_abs


@inline_kernel
def move_to_event(loop, opt, work, run, row, t, t_new, h, theta, mode, jac, grads):
    """Move the run to the event at ``theta`` of the accepted step [t, t_new]: the state on the dense
    output, the field there (in work.f_ev; run.f keeps the step's start until the event is handled).
    Returns (the event's time, the tangents' local error estimate over [t, event])."""
    n = N_X + N_V * opt.ncol
    K = work.K
    y_new = work.y_new
    y_ev = work.y_ev
    aux_ev = work.aux_ev
    y = run.y
    aux = run.aux
    if theta >= 1.0:
        for i in range(n):
            y_ev[i] = y_new[i]
    else:
        dense_into(y, K, h, theta, y_ev)
    field(y_ev, work.f_ev, aux_ev, loop.pc, loop.pp, loop.coeffs, loop.cop, loop.lp, loop.ctrl, work.w, RHS_FULL,
          mode, opt.ncol, opt.forced, jac, grads, loop.law)
    run.counts[C_RHS] += 1
    t_ev = t_new if theta >= 1.0 else t + theta * h
    err = tangent_error(K, h * theta, N_X, n) if opt.ncol > 0 else 0.0
    limit_times(run.table, row, mode, t_ev - t, aux, aux_ev)
    update_stats(run.stats, aux_ev)
    for i in range(n):
        y[i] = y_ev[i]
    for i in range(N_AUX):
        aux[i] = aux_ev[i]
    return t_ev, err


@inline_kernel
def switch_or_push(loop, opt, work, run, row, event, mode, ground, s_push, mode_events, jac, grads):
    """At the run's point, law 2's switch of branch (``event`` E_MODE: the saltation of the tangents)
    or the push (E_PHASE: the impulse); the integration restarts there in the branch ahead. Returns
    (code: status.CONTINUE, or the outcome when the foot cannot take the impulse, the state is not
    finite or the push violates a guard; the branch; s_push; whether switches are still events)."""
    y = run.y
    f = run.f
    aux = run.aux
    pc, pp, coeffs, cop, lp, ctrl, law = loop
    push = opt.push
    if event == E_PHASE and push[PU_DURATION] > 0.0:  # a finite push: its force acts on the plant from here
        force_on(ctrl, push)
        s_push = 2.0
        rhs(y, work.f_ev, work.aux_ev, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, mode, law)
    elif event == E_PHASE:
        ok, irz, l_imp = apply_push(pp, y, push[PU_IX], push[PU_IZ], int(push[PU_POINT]), opt.ncol, int(push[PU_COL]))
        s_push = 2.0
        clear_columns(ctrl, int(push[PU_COL]), 2, opt.ncol)  # the unit responses start mid-step: no db
        if not ok:  # the foot cannot take the impulse flat: lifted (I_Rz <= 0) or tipped
            return status.TOOK_OFF if irz <= 0.0 else status.COP_OUTSIDE, mode, s_push, mode_events
        if abs(l_imp) > ctrl[K_MU] * pp[P_HP]:  # |I_Rx| > mu I_Rz, as the impulsive CoP is -h_p I_Rx / I_Rz
            return status.SLIPPED, mode, s_push, mode_events
        rhs(y, work.f_ev, work.aux_ev, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, mode, law)
    new_mode = _branch(y, work.f_ev, loop, work, opt.law2)
    if event == E_MODE:
        run.counts[C_SWITCHES] += 1
        run.table[row, T_SWITCHES] += 1.0
        if run.counts[C_SWITCHES] >= MAX_SWITCHES:
            mode_events = False
            new_mode = MODE_NATURAL
    mode = new_mode
    field(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, mode, opt.ncol, opt.forced, jac, grads, law)
    run.counts[C_RHS] += 2
    if grads is not None:
        if event == E_MODE and opt.ncol > 0:
            # f_ev: the old branch's field at the switch, f the new one's (grads: either's; the guard's
            # dependence on the correction's coefficients from the field's scratch, before it is reused)
            g_b = np.empty(opt.ncol)
            switch_guard_tangents(y, aux, pc, lp, ctrl, work.w, mode, opt.ncol, law, g_b)
            switch_saltation(y, work.f_ev, f, grads, opt.ncol, g_b)
            field(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, mode, opt.ncol, opt.forced, jac, grads,
                  law)
    if not (all_finite(y) and all_finite(f)):
        return status.NOT_FINITE, mode, s_push, mode_events
    guards_at(y, aux, ctrl, run.g_old, ground, s_push)
    code = status.CONTINUE
    if event == E_PHASE:  # the push may end the step at once (fell back, CoP out, ...)
        code = violated(run.g_old)
    return code, mode, s_push, mode_events


@kernel
def force_on(ctrl, push):
    """A finite push's force F = impulse / duration on its point, into the run's control vector."""
    ctrl[K_PUSH_FX] = push[PU_IX] / push[PU_DURATION]
    ctrl[K_PUSH_FZ] = push[PU_IZ] / push[PU_DURATION]
    ctrl[K_PUSH_POINT] = push[PU_POINT]


@kernel
def force_off(ctrl):
    ctrl[K_PUSH_FX] = 0.0
    ctrl[K_PUSH_FZ] = 0.0


@inline_kernel
def end_push(loop, opt, work, run, mode, ground, s_push, jac, grads):
    """A finite push ends at the run's point: the force leaves the plant (the reaction jumps back by
    it), the field and the guards there are those without it, and the integration restarts. Returns
    (code: status.CONTINUE, or the outcome of a guard the end violates; the branch)."""
    y = run.y
    pc, pp, coeffs, cop, lp, ctrl, law = loop
    force_off(ctrl)
    rhs(y, work.f_ev, work.aux_ev, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, mode, law)
    mode = _branch(y, work.f_ev, loop, work, opt.law2)
    field(y, run.f, run.aux, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_FULL, mode, opt.ncol, opt.forced, jac, grads,
          law)
    run.counts[C_RHS] += 2
    if not (all_finite(y) and all_finite(run.f)):
        return status.NOT_FINITE, mode
    guards_at(y, run.aux, ctrl, run.g_old, ground, s_push)
    return violated(run.g_old), mode


def simulate_steps(y0, t0, ankle0, pc, pp, coeffs, cop, lp, ctrl, n_steps, rtol, atol, t_max, record,
                   ncol, ground, restart, push, jac, grads):
    """Integrate the hybrid closed loop from (t0, y0) for up to ``n_steps`` impacts.

    ``y0``: the state x (N_X) followed by ``ncol`` tangent columns (copwalk.core.variational; ncol = 0
    for a plain run). ``ankle0``: world position of the stance ankle. ``ground`` (n_steps,): height of
    each step's landing above its stance sole. ``restart``: RESTART_PROJECT or alpha (resets).
    ``push`` (N_PU,): the push, if any. ``jac``, ``grads``: the tangents' scratch (:func:`tangent_work`),
    arrays for a plain run as well (None would prune every tangent branch before typing: a second
    compiled loop, which the commands do not use). Returns a
    :class:`Result`: (code, t_end, step (1-based, the step in which the run ended), s_end, y_end,
    ankle_end, table (rows, N_T), rec (N_TS, points): one row per recorded quantity, counts (C_*:
    rhs evaluations, accepted, rejected steps, branch switches), lin (n_steps, N_L, ncol + 1),
    gcol (n_steps, N_V), tangent error: the sum of the tangent columns' local error estimates,
    max-norm). ``y_end`` is the post-impact state for COMPLETED, else the state at the event. ``rec``
    is empty unless ``record``; it holds each step's start, every accepted point and the event points.

    The law of ``lp`` is compiled in (its tag, copwalk.core.cl_laws.tag_of): one loop for the core laws, one
    per law outside core, and an unregistered law is an error here, before anything runs.
    """
    return _simulate_steps(y0, t0, ankle0, pc, pp, coeffs, cop, lp, ctrl, n_steps, rtol, atol, t_max, record, ncol,
                           ground, restart, push, jac, grads, tag_of(lp))


@kernel
def _simulate_steps(y0, t0, ankle0, pc, pp, coeffs, cop, lp, ctrl, n_steps, rtol, atol, t_max, record,
                    ncol, ground, restart, push, jac, grads, law):
    n = N_X + N_V * ncol
    forced = int(min(push[PU_FORCED], ncol))  # ncol: no column is forced
    law2 = has_flag(lp, LF_BRANCHES)
    # the run's own control vector: a finite push writes its force here (K_PUSH_*), each step its correction
    ctrl = run_ctrl(ctrl, ncol) if ctrl[K_CORR + C_ON] != 0.0 else ctrl.copy()
    t_end = np.inf  # the end of a finite push acting (inf: none); the integrator's steps are cut to end on it
    step = np.int64(1)  # run-time ints: a literal 1 or 0 compiles the record kernels once more (docs/compile.md)
    row = np.int64(0)
    loop = Loop(pc, pp, coeffs, cop, lp, ctrl, law)
    opt = Options(rtol, atol, t_max, ncol, forced, law2, int(ctrl[K_MAX_STEPS]), restart, record, ground, push)
    work = Work(np.empty((7, n)), np.empty(n), np.empty(n), np.empty(N_AUX), np.empty(N_G), np.empty(n), np.empty(n),
                np.empty(N_AUX), np.empty(n), np.empty(n), np.empty(N_AUX), np.empty(N_G), np.zeros(W_SIZE))
    run = Run(y0.copy(), np.empty(n), np.empty(N_AUX), np.empty(N_G), np.empty(5), ankle0.copy(),
              np.zeros(N_C, dtype=np.int64), np.full((n_steps + 1, N_T), np.nan),
              np.full((n_steps, N_L, ncol + 1), np.nan), np.full((n_steps, N_V), np.nan))
    y = run.y
    f = run.f
    aux = run.aux
    counts = run.counts
    table = run.table
    rec = np.empty((N_TS, min(1024 * n_steps, 65536) if record else 0))  # grows by doubling
    n_rec = np.int64(0)
    t = t0
    tan_err = 0.0
    code = status.CONTINUE
    s_end = 0.0
    while True:
        if t >= t_end:  # a finite push that ended with the impact: the step starts without it
            t_end = np.inf
            force_off(ctrl)
            opt = Options(rtol, atol, t_max, ncol, forced, law2, int(ctrl[K_MAX_STEPS]), restart, record, ground, push)
        ground_k = ground[step - 1] if step - 1 < ground.shape[0] else 0.0
        s_push = push[PU_S] if int(push[PU_STEP]) == step else 2.0  # 2: beyond any step
        code, mode, armed, mode_events, h_abs = start_step(loop, opt, work, run, row, t, step, ground_k, s_push, jac,
                                                           grads)
        if record:
            rec = record_point(rec, n_rec, t, y, aux, step)
            n_rec += 1
        if code != status.CONTINUE:
            s_end = y[X_S]
            row += 1
            break
        seg = Segment(np.int64(status.CONTINUE), t, h_abs, tan_err, np.int64(n_rec), armed, np.int64(-1), 0.0, t, 0.0,
                      0.0)
        while True:  # the integrator's stretches between events, until an event ends the step
            phase = Phase(step, row, ground_k, s_push, mode, mode_events)
            seg = advance_to_event(loop, opt, work, run, rec, phase, seg, jac, grads)
            t = seg.t
            h_abs = seg.h_abs
            tan_err = seg.tan_err
            n_rec = seg.n_rec
            armed = seg.armed
            if seg.reason == status.RECORD_FULL:  # the accepted point, into a grown buffer
                rec = record_point(rec, n_rec, t, y, aux, step)
                n_rec += 1
                if t < opt.t_max:
                    seg = Segment(np.int64(status.CONTINUE), t, h_abs, tan_err, n_rec, armed, np.int64(-1), 0.0, t,
                                  0.0, 0.0)
                    continue
            if seg.reason == status.NO_STEP:
                code = status.NOT_FINITE
                s_end = y[X_S]
                break
            if seg.reason != status.AT_EVENT and t >= t_end and t < t_max:  # a finite push's end
                t_end = np.inf
                opt = Options(rtol, atol, t_max, ncol, forced, law2, int(ctrl[K_MAX_STEPS]), restart, record, ground,
                              push)
                code, mode = end_push(loop, opt, work, run, mode, ground_k, s_push, jac, grads)
                if record:
                    rec = record_point(rec, n_rec, t, y, aux, step)
                    n_rec += 1
                if code != status.CONTINUE:
                    s_end = y[X_S]
                    break
                seg = Segment(np.int64(status.CONTINUE), t, h_abs, tan_err, n_rec, armed, np.int64(-1), 0.0, t, 0.0,
                              0.0)
                continue
            if seg.reason != status.AT_EVENT:  # AT_MAX_TIME, or RECORD_FULL at the time limit
                code = status.MAX_TIME
                s_end = y[X_S]
                break
            best = seg.best
            t, err = move_to_event(loop, opt, work, run, row, t, seg.t_new, seg.h, seg.theta, mode, jac, grads)
            if ncol > 0:
                tan_err += err
            if record:
                rec = record_point(rec, n_rec, t, y, aux, step)
                n_rec += 1
            s_end = y[X_S]
            if best == E_PHASE and push[PU_STOP] != 0.0:
                code = status.SECTION
                break
            if best == E_MODE or best == E_PHASE:  # not the end of the step: restart the integration there
                code, mode, s_push, mode_events = switch_or_push(loop, opt, work, run, row, best, mode, ground_k,
                                                                 s_push, mode_events, jac, grads)
                if code != status.CONTINUE:
                    s_end = y[X_S]
                    break
                if best == E_PHASE and push[PU_DURATION] > 0.0:  # the step size is cut to end on the push's end
                    t_end = t + push[PU_DURATION]
                    opt = Options(rtol, atol, min(t_end, t_max), ncol, forced, law2, int(ctrl[K_MAX_STEPS]), restart,
                                  record, ground, push)
                h_abs = max(h_abs, 1e3 * seg.min_step)
                seg = Segment(np.int64(status.CONTINUE), t, h_abs, tan_err, n_rec, armed, np.int64(-1), 0.0, t, 0.0,
                              0.0)
                continue
            if best == E_IMPACT:  # the sole met the ground: a landing, a stub or a short touch-down
                code = touchdown_code(aux[A_SWING] - ctrl[K_IMPACT_H], aux, ctrl, ground_k)
                if code == status.IMPACT and y[X_S] < ctrl[K_SCUFF_S]:  # the phase rule, off by default
                    code = status.SCUFF
            else:
                code = EVENT_CODE[best]
            f_ev = work.f_ev
            for i in range(n):
                f[i] = f_ev[i]
            break
        # ---- the step ended -------------------------------------------------------------------------
        end_step(table, row, t, y, aux, run.stats)
        if code != status.IMPACT:  # the run ends inside this step
            row += 1
            if code == status.SECTION:
                code = status.COMPLETED
            break
        code = impact(loop, opt, run, row, t, step, jac)
        row += 1
        if code != status.IMPACT:  # the landing impulse is impossible: the run ends at the impact
            break
        if step >= n_steps:
            code = status.COMPLETED
            s_end = table[row - 1, T_S1]
            break
        step += 1
        code = status.CONTINUE
    return Result(code, t, step, s_end, y, run.ankle, table[:row].copy(), rec[:, :n_rec].copy(), counts.copy(),
                  run.lin[:max(row, 1)], run.gcol[:max(row, 1)], tan_err)
