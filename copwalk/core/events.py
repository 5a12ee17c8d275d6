"""The guards of the hybrid loop (:mod:`copwalk.core.hybrid`) and the first event on an accepted step.

SciPy's event semantics (``scipy/integrate/_ivp/ivp.py``: ``find_active_events``,
``solve_event_equation``, ``handle_events``): every guard has the direction -1 (a crossing from > 0 to
<= 0); a sign change is bracketed on the accepted step and its root located on that step's quartic
dense output by the Illinois method; the earliest root wins, roots closer than ``TIE`` going to the
lower guard index. The guards are the closed loop's (``copwalk.core.closed_loop.E_*``), the swing
sole's contact with the ground ahead as the impact guard (:func:`copwalk.core.footing.contact_guard`),
and ``E_PHASE``, the push's s_push - s.

``loop`` and ``work`` are :class:`copwalk.core.hybrid.Loop` and :class:`copwalk.core.hybrid.Work`.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import inline_kernel, kernel

from copwalk.core import status
from copwalk.core.closed_loop import E_IMPACT, E_MODE, EVENT_CODE, N_EV, RHS_FULL, X_S, guards_into, rhs
from copwalk.core.dopri import dense_into
from copwalk.core.footing import contact_guard

E_PHASE = N_EV  # the push's guard s_push - s, beside the closed loop's own
N_G = N_EV + 1

ROOT_XTOL = 1e-12  # event root tolerance, in fractions of the accepted step
ROOT_MAXITER = 200
TIE = 1e-10  # roots closer than this (fraction of the step) are simultaneous: lower guard index wins


@kernel
def guards_at(y, aux, ctrl, g, ground, s_push):
    """Every guard value: the closed loop's, the swing sole's contact with the ground of the step, and
    the push's."""
    guards_into(y, aux, ctrl, g)
    g[E_IMPACT] = contact_guard(g[E_IMPACT], aux, ctrl, ground)
    g[E_PHASE] = s_push - y[X_S]


@inline_kernel
def violated(g):
    """The outcome of the first guard that ends the run and is already <= 0 (status.CONTINUE: none);
    the impact and law 2's switch are not outcomes."""
    for i in range(N_EV):
        if i != E_IMPACT and i != E_MODE and g[i] <= 0.0:
            return EVENT_CODE[i]
    return status.CONTINUE


@inline_kernel
def _locate(ev, loop, work, x, h, g_old, mode, ground, s_push):
    """Root of guard ``ev`` on the accepted step's dense output, by the Illinois method; returns
    (theta in [0, 1], right-hand side evaluations)."""
    y_ev = work.y_ev
    f_ev = work.f_ev
    aux_ev = work.aux_ev
    g_tmp = work.g_tmp
    K = work.K
    w = work.w
    pc, pp, coeffs, cop, lp, ctrl, law = loop
    a = 0.0
    fa = g_old[ev]
    b = 1.0
    fb = work.g_new[ev]
    side = 0
    n_rhs = 0
    for _ in range(ROOT_MAXITER):
        if b - a <= ROOT_XTOL or fb == 0.0:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        dense_into(x, K, h, c, y_ev)
        rhs(y_ev, f_ev, aux_ev, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, law)
        n_rhs += 1
        guards_at(y_ev, aux_ev, ctrl, g_tmp, ground, s_push)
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


@inline_kernel
def first_event(loop, work, x, h, g_old, mode, ground, s_push, armed, mode_events):
    """The earliest guard crossed on the accepted step from x (guards ``g_old``) to ``work``'s trial
    point, whose guards it writes to ``work.g_new``. The impact guard counts only once ``armed``, law
    2's switch only with ``mode_events``. Returns (guard index, -1: none; theta of its root in the
    step; right-hand side evaluations)."""
    g_new = work.g_new
    guards_at(work.y_new, work.aux_new, loop.ctrl, g_new, ground, s_push)
    best = -1
    best_theta = 2.0
    n_rhs = 0
    for ev in range(N_G):
        if (ev == E_IMPACT and not armed) or (ev == E_MODE and not mode_events):
            continue
        if not (g_old[ev] > 0.0 and g_new[ev] <= 0.0):
            continue
        theta, n_loc = _locate(ev, loop, work, x, h, g_old, mode, ground, s_push)
        n_rhs += n_loc
        if theta < best_theta - TIE:
            best = ev
            best_theta = theta
    return best, best_theta, n_rhs
