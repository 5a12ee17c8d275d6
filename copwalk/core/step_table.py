"""The records of the hybrid run (:mod:`copwalk.core.hybrid`): the per-step table (``T_*``, one row per
step begun) and the recorded time series (``TS_*``, one row per quantity, one column per point), with
the small kernels that fill them. Flat float arrays, so that the kernel, the writer
(:mod:`copwalk.analysis.simulate`'s ``STEP_FIELDS``) and the reader share one layout.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel, nrt_free_jit

from copwalk.core.biped import P_G, P_MASS, mechanical_energy
from copwalk.core.closed_loop import (A_COP, A_DDQ, A_ERR, A_RX, A_RZ, A_SDD, A_TQ, X_DQ, X_Q, X_S, X_SD, X_W)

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
T_SWITCHES = 24  # switches of law 2's branch of (31) during the step
T_LIMIT_TIME = 25  # time with law 2's CoP on a limit of the foot (branch HEEL or TOE), s
T_SAT_TIME = 26  # time with a torque at the actuator limit, s (trapezoid over the integrator's points)
N_T = 27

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

@kernel
def update_stats(stats, aux):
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


@kernel
def record_point(rec, n, t, x, aux, step):
    """Append point n (column n of the (N_TS, capacity) buffer); returns the possibly regrown buffer."""
    if n >= rec.shape[1]:
        bigger = np.empty((N_TS, 2 * rec.shape[1] + 16))
        for r in range(N_TS):
            for j in range(n):
                bigger[r, j] = rec[r, j]
        rec = bigger
    write_point(rec, n, t, x, aux, step)
    return rec


@nrt_free_jit
def write_point(rec, n, t, x, aux, step):
    """Point n into column n < capacity of the (N_TS, capacity) buffer (allocates nothing)."""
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


@kernel
def step_energy(pp, x, ankle_z):
    """Mechanical energy with the potential measured from the ground (stance ankle at ankle_z)."""
    k, u = mechanical_energy(pp, x[X_Q : X_Q + 5].copy(), x[X_DQ : X_DQ + 5].copy())
    return k + u + pp[P_MASS] * pp[P_G] * ankle_z


@kernel
def all_finite(v):
    for i in range(v.shape[0]):
        if not np.isfinite(v[i]):
            return False
    return True


@kernel
def end_step(table, row, t, x, aux, stats):
    table[row, T_DURATION] = t - table[row, T_T0]
    table[row, T_MINRZ] = stats[0]
    table[row, T_MAXFRIC] = stats[1]
    table[row, T_COPMIN] = stats[2]
    table[row, T_COPMAX] = stats[3]
    table[row, T_MAXTQ] = stats[4]
    table[row, T_WORK] = x[X_W]
    table[row, T_ERR1] = aux[A_ERR]
