"""Dormand-Prince 5(4) on the closed loop: scipy.integrate.RK45's tableau, error norm and first step.

``loop`` and ``work`` are :class:`copwalk.core.hybrid.Loop` (the closed loop's packed inputs) and
:class:`copwalk.core.hybrid.Work` (scratch). One attempted step (:func:`attempt`) fills the stage
derivatives ``K`` (7 x n, the last being the FSAL derivative at the new point) and returns SciPy's
scaled RMS error estimate; the step-size control lives in :mod:`copwalk.core.advance`, the events in
:mod:`copwalk.core.events`. :func:`dense_into` is the quartic
continuous extension used to locate events inside an accepted step.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import inline_kernel, kernel, nrt_free_jit

from copwalk.core import status
from copwalk.core.closed_loop import N_X, RHS_FULL, RHS_LEAN, rhs
from copwalk.core.variational import field

C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
)
B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
EPS = 2.220446049250313e-16


@kernel
def rms_scaled(v, y, rtol, atol, n):
    """SciPy's scaled RMS norm of v[:n] against the scale of y[:n]."""
    acc = 0.0
    for i in range(n):
        sc = atol + abs(y[i]) * rtol
        r = v[i] / sc
        acc += r * r
    return np.sqrt(acc / n)


@kernel
def dense_into(y_old, K, h, theta, out):
    """DOPRI5's quartic continuous extension (scipy's RK45 P) at t_old + theta h."""
    t1 = theta
    t2 = t1 * theta
    t3 = t2 * theta
    t4 = t3 * theta
    for n in range(out.shape[0]):
        acc = 0.0
        for i in range(7):
            acc += K[i, n] * (P[i, 0] * t1 + P[i, 1] * t2 + P[i, 2] * t3 + P[i, 3] * t4)
        out[n] = y_old[n] + h * acc


@nrt_free_jit
def initial_step(loop, work, y, f, rtol, atol, t_span, mode):
    """SciPy's ``select_initial_step`` for order 4 on the closed loop's own state (one extra
    right-hand side evaluation, in ``work``'s y_st, f_new, aux_tmp; tangent columns do not take part)."""
    y_st = work.y_st
    f_new = work.f_new
    pc, pp, coeffs, cop, lp, ctrl, law = loop
    n = N_X
    d0n = rms_scaled(y, y, rtol, atol, n)
    d1n = rms_scaled(f, y, rtol, atol, n)
    h0 = 1e-6 if (d0n < 1e-5 or d1n < 1e-5) else 0.01 * d0n / d1n
    h0 = min(h0, t_span)
    for i in range(n):
        y_st[i] = y[i] + h0 * f[i]
    rhs(y_st, f_new, work.aux_tmp, pc, pp, coeffs, cop, lp, ctrl, work.w, RHS_LEAN, mode, law)
    for i in range(n):
        y_st[i] = f_new[i] - f[i]
    d2n = rms_scaled(y_st, y, rtol, atol, n) / h0
    if d1n <= 1e-15 and d2n <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1n, d2n)) ** 0.2
    h_abs = min(100.0 * h0, h1, t_span)
    if not np.isfinite(h_abs):
        h_abs = 1e-6
    return h_abs


@inline_kernel  # into copwalk.core.hybrid.advance_to_event, the kernel compiled apart
def attempt(loop, work, y, f, h, rtol, atol, mode, ncol, forced, jac, grads):
    """One DOPRI5 step of size h from (y, f = dy/dt) of the augmented state (copwalk.core.variational),
    in ``work``: y_new, K (f_new = K[6] at y_new, with its full aux in ``aux_new``; stages in y_st,
    aux_tmp) and the scaled error norm of the closed loop's own state (inf if a stage failed or is not
    finite). Tangent columns ride along on the same steps, and the step is accepted only if both the
    state's and the tangents' error norms are below 1 (:func:`tangent_error` keeps the accumulated local
    error of the tangents)."""
    K = work.K
    y_st = work.y_st
    y_new = work.y_new
    f_new = work.f_new
    aux_tmp = work.aux_tmp
    w = work.w
    pc, pp, coeffs, cop, lp, ctrl, law = loop
    n = y.shape[0]
    bad = False
    for i in range(n):
        K[0, i] = f[i]
        y_st[i] = y[i] + h * (A[1, 0] * f[i])
    for st in range(1, 6):
        cs = field(y_st, f_new, aux_tmp, pc, pp, coeffs, cop, lp, ctrl, w, RHS_LEAN, mode, ncol, forced, jac, grads,
                   law)
        if cs != status.COMPLETED:
            bad = True
        for i in range(n):
            K[st, i] = f_new[i]
        if st < 5:
            for i in range(n):  # the next stage's argument
                acc = 0.0
                for j in range(st + 1):
                    acc += A[st + 1, j] * K[j, i]
                y_st[i] = y[i] + h * acc
    for i in range(n):
        y_new[i] = y[i] + h * (B[0] * K[0, i] + B[2] * K[2, i] + B[3] * K[3, i] + B[4] * K[4, i]
                               + B[5] * K[5, i])
    cs = field(y_new, f_new, work.aux_new, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, ncol, forced, jac,
               grads, law)
    if cs != status.COMPLETED:
        bad = True
    for i in range(n):
        K[6, i] = f_new[i]
    # scipy's RK45 error norm, on the closed loop's own state and, apart, on the tangent columns: the
    # state-transition matrix needs steps of its own where the finite-time term's Jacobian is steep
    # (|e| ~ delta), which the state's error alone does not see (4e-4 in the monodromy without this)
    en = _scaled_error(K, h, y, y_new, rtol, atol, 0, N_X)
    if n > N_X:
        en = max(en, _scaled_error(K, h, y, y_new, rtol, atol, N_X, n))
    if bad or not np.isfinite(en):
        en = np.inf
    return en


@kernel
def _scaled_error(K, h, y, y_new, rtol, atol, i0, i1):
    """scipy's scaled RMS norm of the embedded error estimate over y[i0:i1]."""
    en = 0.0
    for i in range(i0, i1):
        acc = (E[0] * K[0, i] + E[2] * K[2, i] + E[3] * K[3, i] + E[4] * K[4, i] + E[5] * K[5, i]
               + E[6] * K[6, i])
        sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        r = acc * h / sc
        en += r * r
    return np.sqrt(en / (i1 - i0))


@kernel
def tangent_error(K, h, n0, n):
    """Max-norm of DOPRI5's embedded local error estimate over the tangent entries y[n0:n] of an
    accepted step (accumulated into the accuracy estimate of the state-transition matrix)."""
    worst = 0.0
    for i in range(n0, n):
        acc = (E[0] * K[0, i] + E[2] * K[2, i] + E[3] * K[3, i] + E[4] * K[4, i] + E[5] * K[5, i]
               + E[6] * K[6, i])
        worst = max(worst, abs(acc * h))
    return worst


@kernel
def step_factor(en, rejected):
    """SciPy's step-size factor after an error norm ``en`` (accepted if en < 1)."""
    if en < 1.0:
        factor = MAX_FACTOR if en == 0.0 else min(MAX_FACTOR, SAFETY * en ** -0.2)
        return min(1.0, factor) if rejected else factor
    if np.isfinite(en):
        return max(MIN_FACTOR, SAFETY * en ** -0.2)
    return 0.5
