"""The zero dynamics' batch of steps (copwalk.core.zd_laws.step_batch): every zeta(0) interval by interval, the
step's own functions in its order (copwalk.core.zero_dynamics._step's interval: :func:`_rk4_stages`,
:func:`_rk4_close`, :func:`_advance`), so each transition's answers are its step's bit for bit."""

from __future__ import annotations

import numpy as np

from copwalk.core import status
from copwalk.core.jit import kernel, nrt_free_jit
from copwalk.core.laws import MODE_FREE, MODE_NATURAL
from copwalk.core.zd_rk4 import _rk4_close, _rk4_stages
from copwalk.core.zd_table import has_branches
from copwalk.core.zero_dynamics import _advance, _law_start_mode

_kernel = nrt_free_jit


# the batch's work arrays (:func:`lockstep_work`): rows of its float array, per transition
W_ZETA, W_T, W_ZT, W_K0N, W_RZN = 0, 1, 2, 3, 4  # the state: zeta, time, d zeta / d zeta(0), carried first stage
W_SDA, W_SEV, W_K0, W_RZA, W_Z1, W_K1, W_Z2, W_K2, W_Z3, W_K3, W_ZB = 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15  # stages
N_W = 16
I_MODE, I_LIVE, I_CODE = 0, 1, 2  # rows of its int array: the branch, the live transitions, the stages' code
N_I = 3


@kernel
def lockstep_work(n, wide):
    """The work arrays of :func:`_lockstep` for ``n`` transitions (``wide``: a zero of the step's dtype)."""
    return np.full((N_W, n), wide), np.zeros((N_I, n), dtype=np.int64)


@_kernel
def _lockstep(table, lp, law, zeta0s, l_min, l_max, p, coeffs, cop, R, row, pt, w, wf, wi, codes, s_ev, z1, dur,
              ends):
    """:func:`copwalk.core.zero_dynamics._step` of every zeta(0) in ``zeta0s``, neither recorded nor differentiated,
    interval by interval:
    each interval's RK4 stages for every live transition (a short loop body, whose dependent chains of
    square roots the processor overlaps across transitions), then the interval's end for each
    (:func:`_rk4_close`, :func:`_advance`), the functions and the order of operations of :func:`_step`'s own
    interval, so each transition's (code, s_event, zeta(1), duration) is its :func:`_step`'s bit for bit
    (tests/core/test_zd_batch.py). ``wf``, ``wi``: :func:`lockstep_work`'s arrays. ``ends``: (len(zeta0s),
    intervals) for sdot at the end of every interval a step went through, as its recorded step has it there
    (RC_SDOT; NaN where it did not: the array as given), or (len(zeta0s), 0): none."""
    n_int = table.shape[0] // 3
    var = zeta0s.shape[0] < 0  # False, typed as _step's: its interval compiled once
    live = wi[I_LIVE]
    n_live = 0
    for j in range(zeta0s.shape[0]):
        z0 = zeta0s[j]
        if z0.real <= 0.0:
            codes[j], s_ev[j], z1[j], dur[j] = status.FELL_BACK, 0.0, z0, 0.0 * z0
            continue
        live[n_live] = j
        n_live += 1
        wf[W_ZETA, j] = z0
        wf[W_T, j] = 0.0 * z0
        wf[W_ZT, j] = 1.0 + 0.0 * z0
        wf[W_K0N, j] = np.nan + z0
        wf[W_RZN, j] = np.nan + z0
        wi[I_MODE, j] = MODE_NATURAL if has_branches(law) else MODE_FREE
    none = np.nan + wf[W_ZETA, 0]
    for i in range(n_int):
        if n_live == 0:
            break
        ra = 3 * i
        for q in range(n_live):
            j = live[q]
            zeta = wf[W_ZETA, j]
            mode = _law_start_mode(table, ra, zeta, lp, law, l_min, l_max, wi[I_MODE, j])
            wi[I_MODE, j] = mode
            sd_a = np.sqrt(2.0 * zeta)
            (wi[I_CODE, q], wf[W_SEV, q], wf[W_K0, q], wf[W_RZA, q], wf[W_Z1, q], wf[W_K1, q], wf[W_Z2, q], wf[W_K2, q],
             wf[W_Z3, q], wf[W_K3, q], wf[W_ZB, q]) = _rk4_stages(table, ra, zeta, sd_a, lp, law, l_min, l_max, mode,
                                                                  wf[W_K0N, j], wf[W_RZN, j])
            wf[W_SDA, q] = sd_a
        keep = 0
        for q in range(n_live):
            j = live[q]
            zeta = wf[W_ZETA, j]
            zt = wf[W_ZT, j]
            mode = wi[I_MODE, j]
            rk = _rk4_close(table, ra, zeta, zt, lp, law, l_min, l_max, mode, var, wf[W_SDA, q], wi[I_CODE, q],
                            wf[W_SEV, q], wf[W_K0, q], wf[W_RZA, q], wf[W_Z1, q], wf[W_K1, q], wf[W_Z2, q],
                            wf[W_K2, q], wf[W_Z3, q], wf[W_K3, q], wf[W_ZB, q])
            (code, sev, zeta_b, _, dt, rz_here, s_rz, mode, zt_b, _, _, k0_next,
             rz_next) = _advance(table, ra, zeta, zt, lp, law, l_min, l_max, p, coeffs, cop, R, row, pt, w, mode, var,
                                 none, rk)
            if code != -1:
                codes[j], s_ev[j], z1[j], dur[j] = code, sev, zeta, wf[W_T, j]
                continue
            if ends.shape[1] > 0:  # where _step records the interval: before its take-off check
                ends[j, i] = np.sqrt(2.0 * zeta_b)
            if rz_here <= 0.0:
                codes[j], s_ev[j], z1[j], dur[j] = status.TOOK_OFF, s_rz, zeta, wf[W_T, j]
                continue
            wf[W_T, j] += dt
            wf[W_ZETA, j] = zeta_b
            wf[W_ZT, j] = zt_b
            wf[W_K0N, j] = k0_next
            wf[W_RZN, j] = rz_next
            wi[I_MODE, j] = mode
            live[keep] = j
            keep += 1
        n_live = keep
    for q in range(n_live):
        j = live[q]
        codes[j], s_ev[j], z1[j], dur[j] = status.COMPLETED, 1.0, wf[W_ZETA, j], wf[W_T, j]
