"""The hybrid system: steps of the closed loop (:mod:`copwalk.core.closed_loop`) separated by impacts.

The integrator is SciPy's RK45 (:mod:`copwalk.core.dopri`: Dormand-Prince 5(4), same tableau, error
norm and step-size control). Events follow SciPy's semantics: every guard has the direction -1
(a crossing from > 0 to <= 0); a sign change is bracketed on an accepted step and its root located on
that step's quartic dense output by the Illinois method; the earliest root wins (ties to the lower
guard index). A guard already violated when a step starts ends the run there; the impact guard is
armed only once the swing foot has been above the impact surface.

At an impact the plant's impact map (12) is applied, s restarts at 0 and sdot at the least-squares
projection of the relabelled dq+ onto q'(0): with perfect tracking dq+ = q'(0) sdot_k(1) / alpha
exactly (eq. 15), so the projection is sdot_k(1) / alpha.

Per-step table (``T_*``) and recorded time series (``TS_*``) are flat float arrays.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from copwalk.core import status
from copwalk.core.biped import P_G, P_MASS, mechanical_energy
from copwalk.core.closed_loop import (A_COP, A_DDQ, A_ERR, A_RX, A_RZ, A_SDD, A_TQ, E_IMPACT, EVENT_CODE,
                                      E_MODE, K_MAX_STEPS, K_SCUFF_S, N_AUX, N_EV, N_X, W_SIZE, X_DQ, X_Q, X_S, X_SD,
                                      X_W, guards_into, rhs)
from copwalk.core.dopri import EPS, attempt, dense_into, initial_step, step_factor
from copwalk.core.impact import impact_report
from copwalk.core.laws import MODE_NATURAL

# ---- per-step table (one row per step begun) -------------------------------------------------------
T_STEP = 0  # step number, 1-based
T_T0 = 1  # start time, s
T_SD0 = 2  # sdot at the start
T_TIMPACT = 3  # impact time (nan if the step did not complete)
T_DURATION = 4  # until the impact or the end of the run, s
T_SD1 = 5  # sdot_k(1): sdot just before the impact
T_S1 = 6  # s at the impact
T_IX = 7  # impulse I_R2, N s
T_IZ = 8
T_VOLD = 9  # vertical velocity of the leaving foot just after the impact, m/s
T_MINRZ = 10  # min R_z, N
T_MAXFRIC = 11  # max |R_x / R_z|
T_COPMIN = 12  # plant CoP range, m
T_COPMAX = 13
T_MAXTQ = 14  # max |Gamma_i|, N m
T_WORK = 15  # work of the torques over the step, J
T_LOSS = 16  # kinetic energy lost at the impact, J
T_E0 = 17  # mechanical energy at the start (potential from the ground), J
T_E1 = 18  # just before the impact, J
T_ERR0 = 19  # max |q - q^d(s)| at the start, rad
T_ERR1 = 20  # just before the impact, rad
T_ANKLE_X = 21  # stance ankle position in the world during the step, m
T_ANKLE_Z = 22
T_LENGTH = 23  # swing-ankle x at the impact (step length), m
N_T = 24

# ---- recorded time series (one row per quantity, one column per point) ----------------------------
TS_T = 0
TS_Q = 1
TS_DQ = 6
TS_DDQ = 11
TS_TQ = 16
TS_COP = 21
TS_RX = 22
TS_RZ = 23
TS_S = 24
TS_SD = 25
TS_SDD = 26
TS_STEP = 27
TS_W = 28
N_TS = 29

ROOT_XTOL = 1e-12  # event root tolerance, in fractions of the accepted step
ROOT_MAXITER = 200
TIE = 1e-10  # roots closer than this (fraction of the step) are simultaneous: lower guard index wins


@njit(cache=True)
def _update_stats(stats, aux):
    """stats = (min R_z, max |R_x/R_z|, CoP min, CoP max, max |Gamma|) at one point."""
    rz = aux[A_RZ]
    if rz < stats[0]:
        stats[0] = rz
    if rz > 0.0:
        fr = abs(aux[A_RX] / rz)
        if fr > stats[1]:
            stats[1] = fr
        l = aux[A_COP]
        if l < stats[2]:
            stats[2] = l
        if l > stats[3]:
            stats[3] = l
    for i in range(5):
        tq = abs(aux[A_TQ + i])
        if tq > stats[4]:
            stats[4] = tq


@njit(cache=True)
def _record(rec, n, t, x, aux, step):
    """Append point n (column n of the (N_TS, capacity) buffer); returns the possibly regrown buffer."""
    if n >= rec.shape[1]:
        bigger = np.empty((N_TS, 2 * rec.shape[1] + 16))
        for r in range(N_TS):
            for j in range(n):
                bigger[r, j] = rec[r, j]
        rec = bigger
    rec[TS_T, n] = t
    for i in range(5):
        rec[TS_Q + i, n] = x[X_Q + i]
        rec[TS_DQ + i, n] = x[X_DQ + i]
        rec[TS_DDQ + i, n] = aux[A_DDQ + i]
        rec[TS_TQ + i, n] = aux[A_TQ + i]
    rec[TS_COP, n] = aux[A_COP]
    rec[TS_RX, n] = aux[A_RX]
    rec[TS_RZ, n] = aux[A_RZ]
    rec[TS_S, n] = x[X_S]
    rec[TS_SD, n] = x[X_SD]
    rec[TS_SDD, n] = aux[A_SDD]
    rec[TS_STEP, n] = step
    rec[TS_W, n] = x[X_W]
    return rec


@njit(cache=True)
def _energy(pp, x, ankle_z):
    """Mechanical energy with the potential measured from the ground (stance ankle at ankle_z)."""
    k, u = mechanical_energy(pp, x[X_Q : X_Q + 5].copy(), x[X_DQ : X_DQ + 5].copy())
    return k + u + pp[P_MASS] * pp[P_G] * ankle_z


@njit(cache=True)
def _finite(v):
    for i in range(v.shape[0]):
        if not np.isfinite(v[i]):
            return False
    return True


@njit(cache=True)
def impact_restart(pp, coeffs, x):
    """The plant's impact (12) at state x, relabelled, with s = 0 and sdot projected on q'(0).

    Returns (x+ (N_X,), impulse I_R2 (2,), velocity of the leaving ankle (2,), kinetic energy lost,
    swing-ankle position before the impact (2,) = the new stance ankle relative to the old).
    """
    q_plus, dq_plus, impulse, v_old, loss, ankle = impact_report(pp, x[X_Q : X_Q + 5].copy(),
                                                                 x[X_DQ : X_DQ + 5].copy())
    num = 0.0
    den = 0.0
    for i in range(5):
        d = coeffs[i, 1]  # q'(0)
        num += d * dq_plus[i]
        den += d * d
    out = np.zeros(N_X)
    out[X_Q : X_Q + 5] = q_plus
    out[X_DQ : X_DQ + 5] = dq_plus
    out[X_S] = 0.0
    out[X_SD] = num / den  # least-squares sdot
    out[X_W] = 0.0
    return out, impulse, v_old, loss, ankle


@njit(cache=True)
def _locate(ev, x, K, h, g_old, g_new, y_ev, f_ev, aux_ev, g_tmp, pc, pp, coeffs, cop, lp, ctrl, w, mode):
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
        rhs(y_ev, f_ev, aux_ev, pc, pp, coeffs, cop, lp, ctrl, w, True, mode)
        n_rhs += 1
        guards_into(y_ev, aux_ev, ctrl, g_tmp)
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


@njit(cache=True)
def _end_step(table, row, t, x, aux, stats):
    table[row, T_DURATION] = t - table[row, T_T0]
    table[row, T_MINRZ] = stats[0]
    table[row, T_MAXFRIC] = stats[1]
    table[row, T_COPMIN] = stats[2]
    table[row, T_COPMAX] = stats[3]
    table[row, T_MAXTQ] = stats[4]
    table[row, T_WORK] = x[X_W]
    table[row, T_ERR1] = aux[A_ERR]


@njit(cache=True)
def simulate_steps(x0, t0, ankle0, pc, pp, coeffs, cop, lp, ctrl, n_steps, rtol, atol, t_max, record):
    """Integrate the hybrid closed loop from (t0, x0) for up to ``n_steps`` impacts.

    ``ankle0``: world position of the stance ankle. Returns
    (code, t_end, step (1-based, the step in which the run ended), s_end, x_end, ankle_end,
    table (rows, N_T), rec (N_TS, points): one row per recorded quantity, counts = [rhs evaluations,
    accepted, rejected steps]).
    ``x_end`` is the post-impact state for COMPLETED, else the state at the event. ``rec`` is empty
    unless ``record``; it holds each step's start, every accepted point and the event points.
    """
    n_x = N_X
    x = x0.copy()
    t = t0
    ankle = ankle0.copy()
    table = np.full((n_steps + 1, N_T), np.nan)
    rec = np.empty((N_TS, min(1024 * n_steps, 65536) if record else 0))  # grows by doubling
    n_rec = 0
    K = np.empty((7, n_x))
    f = np.empty(n_x)
    f_new = np.empty(n_x)
    y_new = np.empty(n_x)
    y_st = np.empty(n_x)
    y_ev = np.empty(n_x)
    f_ev = np.empty(n_x)
    aux = np.empty(N_AUX)
    aux_new = np.empty(N_AUX)
    aux_ev = np.empty(N_AUX)
    aux_tmp = np.empty(N_AUX)
    g_old = np.empty(N_EV)
    g_new = np.empty(N_EV)
    g_tmp = np.empty(N_EV)
    stats = np.empty(5)
    w = np.zeros(W_SIZE)
    n_rhs = 0
    n_acc = 0
    n_rej = 0
    max_steps = int(ctrl[K_MAX_STEPS])
    mode = MODE_NATURAL  # law 2's branch of (31) (the projection, until mode events are located)
    step = 1
    row = 0
    code = -1
    s_end = 0.0
    while True:
        # ---- a new step starts at (t, x) ------------------------------------------------------
        c0 = rhs(x, f, aux, pc, pp, coeffs, cop, lp, ctrl, w, True, mode)
        n_rhs += 1
        table[row, T_STEP] = step
        table[row, T_T0] = t
        table[row, T_SD0] = x[X_SD]
        table[row, T_ERR0] = aux[A_ERR]
        table[row, T_ANKLE_X] = ankle[0]
        table[row, T_ANKLE_Z] = ankle[1]
        table[row, T_E0] = _energy(pp, x, ankle[1])
        stats[0] = np.inf
        stats[1] = 0.0
        stats[2] = np.inf
        stats[3] = -np.inf
        stats[4] = 0.0
        _update_stats(stats, aux)
        if record:
            rec = _record(rec, n_rec, t, x, aux, step)
            n_rec += 1
        guards_into(x, aux, ctrl, g_old)
        if not (_finite(x) and _finite(f)):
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
            s_end = x[X_S]
            _end_step(table, row, t, x, aux, stats)
            table[row, T_DURATION] = 0.0
            table[row, T_WORK] = 0.0
            row += 1
            break
        armed = g_old[E_IMPACT] > 0.0
        h_abs = initial_step(x, f, y_st, f_new, aux_tmp, pc, pp, coeffs, cop, lp, ctrl, w, rtol, atol,
                             t_max - t, mode)
        n_rhs += 1
        # ---- steps of the integrator until an event ----------------------------------------------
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
                en = attempt(x, f, h, K, y_st, y_new, f_new, aux_tmp, aux_new, pc, pp, coeffs, cop, lp, ctrl, w,
                             rtol, atol, mode)
                n_rhs += 6
                h_abs *= step_factor(en, rejected)
                if en < 1.0:
                    accepted = True
                else:
                    rejected = True
                    n_rej += 1
            if not accepted:
                code = status.NOT_FINITE
                s_end = x[X_S]
                break
            n_acc += 1
            guards_into(y_new, aux_new, ctrl, g_new)
            # ---- events on the accepted step [t, t_new] ---------------------------------------
            best = -1
            best_theta = 2.0
            for ev in range(N_EV):
                if (ev == E_IMPACT and not armed) or ev == E_MODE:
                    continue
                if not (g_old[ev] > 0.0 and g_new[ev] <= 0.0):
                    continue
                theta, n_loc = _locate(ev, x, K, h, g_old, g_new, y_ev, f_ev, aux_ev, g_tmp, pc, pp, coeffs,
                                       cop, lp, ctrl, w, mode)
                n_rhs += n_loc
                if theta < best_theta - TIE:
                    best = ev
                    best_theta = theta
            if best >= 0:
                # the event state on the dense output
                if best_theta >= 1.0:
                    for i in range(n_x):
                        y_ev[i] = y_new[i]
                else:
                    dense_into(x, K, h, best_theta, y_ev)
                rhs(y_ev, f_ev, aux_ev, pc, pp, coeffs, cop, lp, ctrl, w, True, mode)
                n_rhs += 1
                t_ev = t + best_theta * h
                if best_theta >= 1.0:
                    t_ev = t_new
                _update_stats(stats, aux_ev)
                if record:
                    rec = _record(rec, n_rec, t_ev, y_ev, aux_ev, step)
                    n_rec += 1
                t = t_ev
                for i in range(n_x):
                    x[i] = y_ev[i]
                for i in range(N_AUX):
                    aux[i] = aux_ev[i]
                if best == E_IMPACT:
                    code = status.SCUFF if y_ev[X_S] < ctrl[K_SCUFF_S] else -2  # -2: the impact
                else:
                    code = EVENT_CODE[best]
                s_end = y_ev[X_S]
                break
            # ---- no event: advance ---------------------------------------------------------------
            t = t_new
            for i in range(n_x):
                x[i] = y_new[i]
                f[i] = K[6, i]
            for i in range(N_AUX):
                aux[i] = aux_new[i]
            for i in range(N_EV):
                g_old[i] = g_new[i]
            if not armed and g_new[E_IMPACT] > 0.0:
                armed = True
            _update_stats(stats, aux)
            if record:
                rec = _record(rec, n_rec, t, x, aux, step)
                n_rec += 1
            if t >= t_max:
                code = status.MAX_TIME
                s_end = x[X_S]
                break
        # ---- the step ended -------------------------------------------------------------------------
        _end_step(table, row, t, x, aux, stats)
        if code != -2:
            # the run ends inside this step
            row += 1
            break
        table[row, T_S1] = x[X_S]
        table[row, T_SD1] = x[X_SD]
        table[row, T_TIMPACT] = t
        table[row, T_E1] = _energy(pp, x, ankle[1])
        x_plus, impulse, v_old, loss, pos = impact_restart(pp, coeffs, x)
        table[row, T_IX] = impulse[0]
        table[row, T_IZ] = impulse[1]
        table[row, T_VOLD] = v_old[1]
        table[row, T_LOSS] = loss
        table[row, T_LENGTH] = pos[0]
        ankle[0] += pos[0]
        ankle[1] += pos[1]
        for i in range(n_x):
            x[i] = x_plus[i]
        row += 1
        if step >= n_steps:
            code = status.COMPLETED
            s_end = table[row - 1, T_S1]
            break
        step += 1
        code = -1
    counts = np.array([n_rhs, n_acc, n_rej], dtype=np.int64)
    return code, t, step, s_end, x, ankle, table[:row].copy(), rec[:, :n_rec].copy(), counts
