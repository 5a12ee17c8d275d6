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
``PU_STOP``, the end of the run there (a mid-step Poincare section, copwalk.analysis.mfpt).

At an impact the plant's impact map (12) is applied on the ground of that step (``ground``: the next
foothold's height above the stance sole), s restarts at 0 and sdot by the restart rule of
:func:`copwalk.core.resets.impact_restart`.

Per-step table (``T_*``) and recorded time series (``TS_*``): :mod:`copwalk.core.step_table`.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel

from copwalk.core import status
from copwalk.core.closed_loop import (A_ERR, A_MODE, A_SAT, E_IMPACT, E_MODE, EVENT_CODE, K_MAX_STEPS, K_SCUFF_S, N_AUX,
                                      N_EV, N_X, RHS_FULL, RHS_LEAN, W_SIZE, X_S, X_SD, guards_into, rhs)
from copwalk.core.dopri import EPS, attempt, dense_into, initial_step, step_factor, tangent_error
from copwalk.core.laws import LF_BRANCHES, MODE_FREE, MODE_HEEL, MODE_NATURAL, MODE_TOE, NATURAL, has_flag
from copwalk.core.resets import apply_push, impact_restart, impact_tangents, switch_saltation
from copwalk.core.step_table import (N_T, N_TS, T_ANKLE_X, T_ANKLE_Z, T_DURATION, T_E0, T_E1, T_ERR0, T_IX, T_IZ,
                                     T_LENGTH, T_LIMIT_TIME, T_LOSS, T_S1, T_SAT_TIME, T_SD0, T_SD1, T_STEP,
                                     T_SWITCHES, T_T0, T_TIMPACT, T_VOLD, T_WORK, all_finite, end_step, record_point,
                                     step_energy, update_stats)
from copwalk.core.variational import GRAD_SHAPE, JAC_SHAPE, N_V, field

# ---- a push (E_PHASE): one impulse at a given s of a given step -------------------------------------
PU_STEP = 0  # 1-based step of the push (0: none)
PU_S = 1  # the phase s at which it is applied
PU_IX = 2  # impulse, N s (forward positive)
PU_IZ = 3  # impulse, N s (upward positive)
PU_POINT = 4  # copwalk.core.resets.PUSH_HIP or PUSH_TORSO
PU_COL = 5  # first tangent column that receives the unit-impulse responses (x, z); ncol: none
PU_FORCED = 6  # tangent column forced by a unit offset of the stance-ankle torque (variational.field); ncol: none
PU_STOP = 7  # 1: no impulse, the run ends (COMPLETED) at phase PU_S of step PU_STEP (a Poincare section)
N_PU = 8

E_PHASE = N_EV  # the push's guard s_push - s, beside the closed loop's own
N_G = N_EV + 1

# ---- linearisation at each impact (lin[step, L_*, column]; the last column: a unit ground rise) ---
L_TIME = 0  # impact time
L_SDOT = 1  # sdot_k(1)
L_LENGTH = 2  # step length
N_L = 3

RESTART_PROJECT = 0.0  # sdot+ = least-squares projection of dq+ on q'(0) (any other value: sdot-/alpha)
PROBE_T = 1e-7  # s: the branch of law 2 after a switch (or at a step's start) is read this far ahead
MAX_SWITCHES = 10000  # branch switches per run before law 2 is left to the (continuous) projection

ROOT_XTOL = 1e-12  # event root tolerance, in fractions of the accepted step
ROOT_MAXITER = 200
TIE = 1e-10  # roots closer than this (fraction of the step) are simultaneous: lower guard index wins


@kernel
def _guards(y, aux, ctrl, g, ground, s_push):
    """Every guard value: the closed loop's, the impact surface raised by the ground of the step, and
    the push's."""
    guards_into(y, aux, ctrl, g)
    g[E_IMPACT] -= ground
    g[E_PHASE] = s_push - y[X_S]


@kernel
def _locate(ev, x, K, h, g_old, g_new, y_ev, f_ev, aux_ev, g_tmp, pc, pp, coeffs, cop, lp, ctrl, w, mode,
            ground, s_push):
    """Root of guard ``ev`` on the accepted step's dense output, by the Illinois method; returns
    (theta in [0, 1], right-hand side evaluations)."""
    a = 0.0
    fa = g_old[ev]
    b = 1.0
    fb = g_new[ev]
    side = 0
    n_rhs = 0
    for _ in range(ROOT_MAXITER):
        if b - a <= ROOT_XTOL or fb == 0.0:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        dense_into(x, K, h, c, y_ev)
        rhs(y_ev, f_ev, aux_ev, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode)
        n_rhs += 1
        _guards(y_ev, aux_ev, ctrl, g_tmp, ground, s_push)
        fc = g_tmp[ev]
        if not np.isfinite(fc):
            fc = -1.0  # treat a failed evaluation as past the guard
        if fc > 0.0:
            a = c
            fa = fc
            if side == 1:
                fb *= 0.5
            side = 1
        else:
            b = c
            fb = fc
            if side == -1:
                fa *= 0.5
            side = -1
    return b, n_rhs


@kernel
def _branch(y, f, y_st, f_tmp, aux_tmp, pc, pp, coeffs, cop, lp, ctrl, w, law2):
    """Law 2's branch of (31) for the motion from (t, y) on, read PROBE_T ahead on dy/dt = f (a state
    on a switch is ambiguous); MODE_FREE for law 1."""
    if not law2:
        return MODE_FREE
    for i in range(N_X):
        y_st[i] = y[i] + PROBE_T * f[i]
    rhs(y_st, f_tmp, aux_tmp, pc, pp, coeffs, cop, lp, ctrl, w, RHS_LEAN, NATURAL)
    return int(aux_tmp[A_MODE])


def tangent_work(ncol: int):
    """(jac, grads) for :func:`simulate_steps`: scratch arrays when ``ncol`` tangent columns ride along,
    (None, None) for a plain run."""
    if ncol == 0:
        return None, None
    return np.zeros(JAC_SHAPE), np.zeros(GRAD_SHAPE)


@kernel
def simulate_steps(y0, t0, ankle0, pc, pp, coeffs, cop, lp, ctrl, n_steps, rtol, atol, t_max, record,
                   ncol, ground, restart, push, jac, grads):
    """Integrate the hybrid closed loop from (t0, y0) for up to ``n_steps`` impacts.

    ``y0``: the state x (N_X) followed by ``ncol`` tangent columns (copwalk.core.variational; ncol = 0
    for a plain run). ``ankle0``: world position of the stance ankle. ``ground`` (n_steps,): height of
    each step's landing above its stance sole. ``restart``: RESTART_PROJECT or alpha (resets).
    ``push`` (N_PU,): the push, if any. ``jac``, ``grads``: the tangents' scratch (:func:`tangent_work`),
    None for a plain run: numba then prunes every tangent branch before typing, so that a plain run
    never compiles the Jacobians, the saltations and the impact's complex-step derivatives. Returns
    (code, t_end, step (1-based, the step in which the run ended), s_end, y_end, ankle_end,
    table (rows, N_T), rec (N_TS, points): one row per recorded quantity, counts = [rhs evaluations,
    accepted, rejected steps, branch switches], lin (n_steps, N_L, ncol + 1), gcol (n_steps, N_V),
    tangent error: the sum of the tangent columns' local error estimates, max-norm).
    ``y_end`` is the post-impact state for COMPLETED, else the state at the event. ``rec`` is empty
    unless ``record``; it holds each step's start, every accepted point and the event points.
    """
    n = N_X + N_V * ncol
    y = y0.copy()
    t = t0
    ankle = ankle0.copy()
    table = np.full((n_steps + 1, N_T), np.nan)
    lin = np.full((n_steps, N_L, ncol + 1), np.nan)
    gcol = np.full((n_steps, N_V), np.nan)
    rec = np.empty((N_TS, min(1024 * n_steps, 65536) if record else 0))  # grows by doubling
    n_rec = 0
    K = np.empty((7, n))
    f = np.empty(n)
    f_new = np.empty(n)
    f_tmp = np.empty(n)
    y_new = np.empty(n)
    y_st = np.empty(n)
    y_ev = np.empty(n)
    f_ev = np.empty(n)
    aux = np.empty(N_AUX)
    aux_new = np.empty(N_AUX)
    aux_ev = np.empty(N_AUX)
    aux_tmp = np.empty(N_AUX)
    g_old = np.empty(N_G)
    g_new = np.empty(N_G)
    g_tmp = np.empty(N_G)
    stats = np.empty(5)
    w = np.zeros(W_SIZE)
    n_rhs = 0
    n_acc = 0
    n_rej = 0
    n_switch = 0
    tan_err = 0.0
    max_steps = int(ctrl[K_MAX_STEPS])
    forced = int(min(push[PU_FORCED], ncol))  # ncol: no column is forced
    law2 = has_flag(lp, LF_BRANCHES)
    step = 1
    row = 0
    code = -1
    s_end = 0.0
    while True:
        # ---- a new step starts at (t, y) ------------------------------------------------------
        ground_k = ground[step - 1] if step - 1 < ground.shape[0] else 0.0
        s_push = push[PU_S] if int(push[PU_STEP]) == step else 2.0  # 2: beyond any step
        c0 = rhs(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, NATURAL)
        n_rhs += 1
        mode = _branch(y, f, y_st, f_tmp, aux_tmp, pc, pp, coeffs, cop, lp, ctrl, w, law2)
        if law2 or ncol > 0:  # the field in the branch in use, with the tangents
            c1 = field(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, ncol, forced, jac, grads)
            c0 = c1 if c0 == status.COMPLETED else c0
            n_rhs += 2 if law2 else 1
        table[row, T_STEP] = step
        table[row, T_T0] = t
        table[row, T_SD0] = y[X_SD]
        table[row, T_ERR0] = aux[A_ERR]
        table[row, T_ANKLE_X] = ankle[0]
        table[row, T_ANKLE_Z] = ankle[1]
        table[row, T_E0] = step_energy(pp, y, ankle[1])
        table[row, T_SWITCHES] = 0.0
        table[row, T_LIMIT_TIME] = 0.0
        table[row, T_SAT_TIME] = 0.0
        stats[0] = np.inf
        stats[1] = 0.0
        stats[2] = np.inf
        stats[3] = -np.inf
        stats[4] = 0.0
        update_stats(stats, aux)
        if record:
            rec = record_point(rec, n_rec, t, y, aux, step)
            n_rec += 1
        _guards(y, aux, ctrl, g_old, ground_k, s_push)
        if not (all_finite(y) and all_finite(f)):
            code = status.NOT_FINITE
        elif c0 != status.COMPLETED:
            code = c0
        else:
            for i in range(N_EV):
                if i != E_IMPACT and i != E_MODE and g_old[i] <= 0.0:
                    code = EVENT_CODE[i]
                    break
        if code == -1 and t >= t_max:
            code = status.MAX_TIME
        if code != -1:
            # a guard is already violated when the step starts: the run ends here
            s_end = y[X_S]
            end_step(table, row, t, y, aux, stats)
            table[row, T_DURATION] = 0.0
            table[row, T_WORK] = 0.0
            row += 1
            break
        armed = g_old[E_IMPACT] > 0.0
        mode_events = law2 and n_switch < MAX_SWITCHES
        if law2 and not mode_events:
            mode = MODE_NATURAL
        h_abs = initial_step(y, f, y_st, f_new, aux_tmp, pc, pp, coeffs, cop, lp, ctrl, w, rtol, atol,
                             t_max - t, mode)
        n_rhs += 1
        # ---- steps of the integrator until an event that ends the step ------------------------------
        while True:
            min_step = 10.0 * EPS * max(abs(t), 1e-300)
            rejected = False
            accepted = False
            h = 0.0
            t_new = t
            while not accepted:
                if h_abs < min_step or n_acc + n_rej >= max_steps:
                    break
                t_new = t + h_abs
                if t_new > t_max:
                    t_new = t_max
                h = t_new - t
                h_abs = h
                en = attempt(y, f, h, K, y_st, y_new, f_new, aux_tmp, aux_new, pc, pp, coeffs, cop, lp, ctrl, w,
                             rtol, atol, mode, ncol, forced, jac, grads)
                n_rhs += 6
                h_abs *= step_factor(en, rejected)
                if en < 1.0:
                    accepted = True
                else:
                    rejected = True
                    n_rej += 1
            if not accepted:
                code = status.NOT_FINITE
                s_end = y[X_S]
                break
            n_acc += 1
            _guards(y_new, aux_new, ctrl, g_new, ground_k, s_push)
            # ---- events on the accepted step [t, t_new] ---------------------------------------
            best = -1
            best_theta = 2.0
            for ev in range(N_G):
                if (ev == E_IMPACT and not armed) or (ev == E_MODE and not mode_events):
                    continue
                if not (g_old[ev] > 0.0 and g_new[ev] <= 0.0):
                    continue
                theta, n_loc = _locate(ev, y, K, h, g_old, g_new, y_ev, f_ev, aux_ev, g_tmp, pc, pp, coeffs,
                                       cop, lp, ctrl, w, mode, ground_k, s_push)
                n_rhs += n_loc
                if theta < best_theta - TIE:
                    best = ev
                    best_theta = theta
            if best >= 0:
                # the event state on the dense output
                if best_theta >= 1.0:
                    for i in range(n):
                        y_ev[i] = y_new[i]
                else:
                    dense_into(y, K, h, best_theta, y_ev)
                field(y_ev, f_ev, aux_ev, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, ncol, forced, jac, grads)
                n_rhs += 1
                t_ev = t_new if best_theta >= 1.0 else t + best_theta * h
                if ncol > 0:
                    tan_err += tangent_error(K, h * best_theta, N_X, n)
                if mode == MODE_HEEL or mode == MODE_TOE:
                    table[row, T_LIMIT_TIME] += t_ev - t
                table[row, T_SAT_TIME] += 0.5 * (t_ev - t) * ((aux[A_SAT] != 0.0) + (aux_ev[A_SAT] != 0.0))
                update_stats(stats, aux_ev)
                if record:
                    rec = record_point(rec, n_rec, t_ev, y_ev, aux_ev, step)
                    n_rec += 1
                t = t_ev
                for i in range(n):
                    y[i] = y_ev[i]
                for i in range(N_AUX):
                    aux[i] = aux_ev[i]
                if best == E_PHASE and push[PU_STOP] != 0.0:
                    code = -3  # the section: the run ends here, completed
                    s_end = y[X_S]
                    break
                if best == E_MODE or best == E_PHASE:
                    # not the end of the step: restart the integration at the event
                    if best == E_PHASE:
                        ok, irz, _ = apply_push(pp, y, push[PU_IX], push[PU_IZ], int(push[PU_POINT]), ncol,
                                                int(push[PU_COL]))
                        s_push = 2.0
                        if not ok:  # the foot cannot take the impulse flat: lifted (I_Rz <= 0) or tipped
                            code = status.TOOK_OFF if irz <= 0.0 else status.COP_OUTSIDE
                            s_end = y[X_S]
                            break
                        rhs(y, f_ev, aux_ev, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode)
                    new_mode = _branch(y, f_ev, y_st, f_tmp, aux_tmp, pc, pp, coeffs, cop, lp, ctrl, w, law2)
                    if best == E_MODE:
                        n_switch += 1
                        table[row, T_SWITCHES] += 1.0
                        if n_switch >= MAX_SWITCHES:
                            mode_events = False
                            new_mode = MODE_NATURAL
                    mode = new_mode
                    field(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, ncol, forced, jac, grads)
                    n_rhs += 2
                    if grads is not None:
                        if best == E_MODE and ncol > 0:
                            # f_ev: the old branch's field at the switch, f the new one's (grads: either's)
                            switch_saltation(y, f_ev, f, grads, ncol)
                            field(y, f, aux, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, ncol, forced, jac,
                                  grads)
                    if not (all_finite(y) and all_finite(f)):
                        code = status.NOT_FINITE
                        s_end = y[X_S]
                        break
                    _guards(y, aux, ctrl, g_old, ground_k, s_push)
                    if best == E_PHASE:
                        for i in range(N_EV):  # the push may end the step at once (fell back, CoP out, ...)
                            if i != E_IMPACT and i != E_MODE and g_old[i] <= 0.0:
                                code = EVENT_CODE[i]
                                break
                        if code != -1:
                            s_end = y[X_S]
                            break
                    h_abs = max(h_abs, 1e3 * min_step)
                    continue
                if best == E_IMPACT:
                    code = status.SCUFF if y_ev[X_S] < ctrl[K_SCUFF_S] else -2  # -2: the impact
                else:
                    code = EVENT_CODE[best]
                for i in range(n):
                    f[i] = f_ev[i]
                s_end = y_ev[X_S]
                break
            # ---- no event: advance ---------------------------------------------------------------
            if ncol > 0:
                tan_err += tangent_error(K, h, N_X, n)
            if mode == MODE_HEEL or mode == MODE_TOE:
                table[row, T_LIMIT_TIME] += t_new - t
            table[row, T_SAT_TIME] += 0.5 * (t_new - t) * ((aux[A_SAT] != 0.0) + (aux_new[A_SAT] != 0.0))
            t = t_new
            for i in range(n):
                y[i] = y_new[i]
                f[i] = K[6, i]
            for i in range(N_AUX):
                aux[i] = aux_new[i]
            for i in range(N_G):
                g_old[i] = g_new[i]
            if not armed and g_new[E_IMPACT] > 0.0:
                armed = True
            update_stats(stats, aux)
            if record:
                rec = record_point(rec, n_rec, t, y, aux, step)
                n_rec += 1
            if t >= t_max:
                code = status.MAX_TIME
                s_end = y[X_S]
                break
        # ---- the step ended -------------------------------------------------------------------------
        end_step(table, row, t, y, aux, stats)
        if code != -2:
            # the run ends inside this step
            row += 1
            if code == -3:
                code = status.COMPLETED
            break
        table[row, T_S1] = y[X_S]
        table[row, T_SD1] = y[X_SD]
        table[row, T_TIMPACT] = t
        table[row, T_E1] = step_energy(pp, y, ankle[1])
        if jac is not None:
            if ncol > 0:
                impact_tangents(pp, coeffs, y, f, y, ncol, restart, lin[step - 1], gcol[step - 1])
        x_plus, impulse, v_old, loss, pos = impact_restart(pp, coeffs, y, restart)
        table[row, T_IX] = impulse[0]
        table[row, T_IZ] = impulse[1]
        table[row, T_VOLD] = v_old[1]
        table[row, T_LOSS] = loss
        table[row, T_LENGTH] = pos[0]
        ankle[0] += pos[0]
        ankle[1] += pos[1]
        for i in range(N_X):
            y[i] = x_plus[i]
        row += 1
        if step >= n_steps:
            code = status.COMPLETED
            s_end = table[row - 1, T_S1]
            break
        step += 1
        code = -1
    counts = np.array([n_rhs, n_acc, n_rej, n_switch], dtype=np.int64)
    return (code, t, step, s_end, y, ankle, table[:row].copy(), rec[:, :n_rec].copy(), counts, lin[:max(row, 1)],
            gcol[:max(row, 1)], tan_err)
