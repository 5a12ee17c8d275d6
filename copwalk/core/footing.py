"""The plant's contact limits: the ground's geometry under the swing foot and the landing impulse.

**The ground ahead.** Relative to the stance ankle and sole, the stance foothold's level (0) extends
to the step's edge at x_e = ``K_EDGE_X`` ahead of the stance ankle; from x_e on, the next foothold's
level, ``ground`` (the height of the step's landing above the stance sole). Both are solid blocks
below their level: A = {x < x_e, z < 0}, B = {x >= x_e, z < ground}. The swing foot's sole is the
segment from its heel (``A_SOLE_HEEL``, l_min behind the swing ankle) to its toe (``A_SOLE_TOE``,
l_max ahead), at z = ``A_SWING`` - ``K_IMPACT_H`` (the swing ankle's height above the one it has on
the path's double support, where the sole is on the ground): the sole stays flat, as the paper's
swing foot. The sole meets block A when max(x_heel - x_e, z) <= 0 and block B when
max(x_e - x_toe, z - ground) <= 0: the contact guard is the smaller of the two, continuous in the
state, and where the max is its face term the sole entered the block through its vertical face (a
stub) rather than from above (a touch-down). On level ground (``ground`` exactly 0) the two blocks are
one and the guard is z - ground, bit for bit today's swing-height guard.

What it does not model: the ground behind the stance foot (the swing foot starts on the previous
foothold; the contact guard is armed only once the sole has been clear of the ground ahead, as
before), a foot landing across the edge (its support would shrink to the part on the foothold),
and the heights after a short landing (the next height is relative to where the foot lands, as
every height of copwalk.analysis.terrain is relative to the previous landing).

**The landing impulse.** The impact (12) is possible only if the ground pushes, I_z > 0, and, without
slip, within the friction cone |I_x| <= mu I_z (``K_MU``; inf: no cone, the sign is checked anyway).
"""

from __future__ import annotations

import numpy as np

from copwalk.core import status
from copwalk.core.closed_loop import A_SOLE_HEEL, A_SOLE_TOE, K_EDGE_X, K_MU
from copwalk.core.biped import P_LMAX, P_LMIN, link_angles_into, sole_x_of_sines, swing_of_cosines
from copwalk.core.jit import inline_kernel, kernel
from copwalk.core.closed_loop import A_SWING, K_IMPACT_H, N_AUX, N_X, RHS_FULL, W_SIZE, X_DQ, X_Q, X_S, X_SD, rhs
from copwalk.core.laws import NATURAL
from copwalk.core.path import PT_D1, PT_Q, PT_SIZE, path_into
from copwalk.core.resets import impact_restart, impact_tangents
from copwalk.core.step_table import T_E1, T_IX, T_IZ, T_LENGTH, T_LOSS, T_S1, T_SD1, T_TIMPACT, T_VOLD, step_energy


@inline_kernel
def contact_guard(z, aux, ctrl, ground):
    """The swing sole's contact guard (> 0: clear of the ground ahead) from z, the sole's height above
    the stance level."""
    if ground == 0.0:  # one level: no edge, no face
        return z - ground
    x_e = ctrl[K_EDGE_X]
    g_a = max(aux[A_SOLE_HEEL] - x_e, z)
    g_b = max(x_e - aux[A_SOLE_TOE], z - ground)
    return min(g_a, g_b)


@inline_kernel
def touchdown_code(z, aux, ctrl, ground):
    """What the contact guard's event is: status.IMPACT (the sole lands on the next foothold, or on
    level ground anywhere), status.STUBBED (it entered a block through the step's face) or status.SCUFF
    (it landed on the stance foothold's level short of the edge, the next foothold being higher or
    lower)."""
    if ground == 0.0:
        return status.IMPACT
    x_e = ctrl[K_EDGE_X]
    face_a = aux[A_SOLE_HEEL] - x_e
    face_b = x_e - aux[A_SOLE_TOE]
    g_a = max(face_a, z)
    g_b = max(face_b, z - ground)
    if g_b <= g_a:
        return status.STUBBED if face_b > z - ground else status.IMPACT
    return status.STUBBED if face_a > z else status.SCUFF


@inline_kernel
def landing_code(impulse_x, impulse_z, ctrl):
    """status.IMPACT if the landing impulse (I_x, I_z) is possible, else status.IMPOSSIBLE_IMPACT."""
    if not impulse_z > 0.0:
        return status.IMPOSSIBLE_IMPACT
    mu = ctrl[K_MU]
    if mu < np.inf and abs(impulse_x) > mu * impulse_z:
        return status.IMPOSSIBLE_IMPACT
    return status.IMPACT


@inline_kernel
def impact(loop, opt, run, row, t, step, jac):
    """The impact at the run's point ends step ``step``: the row's impact fields, the tangents through
    the guard's saltation and the reset's Jacobian (lin, gcol of the step), the plant's impact map
    (12) with s = 0 and sdot by the restart rule; the stance ankle moves to the landing foot. Returns
    status.IMPACT, or status.IMPOSSIBLE_IMPACT (copwalk.core.footing.landing_code: the run ends at the
    event, the state left before the impact)."""
    y = run.y
    table = run.table
    ankle = run.ankle
    pp = loop.pp
    table[row, T_S1] = y[X_S]
    table[row, T_SD1] = y[X_SD]
    table[row, T_TIMPACT] = t
    table[row, T_E1] = step_energy(pp, y, ankle[1])
    if jac is not None:
        if opt.ncol > 0:
            impact_tangents(pp, loop.coeffs, y, run.f, y, opt.ncol, opt.restart, run.lin[step - 1],
                            run.gcol[step - 1])
    x_plus, impulse, v_old, loss, pos = impact_restart(pp, loop.coeffs, y, opt.restart)
    table[row, T_IX] = impulse[0]
    table[row, T_IZ] = impulse[1]
    table[row, T_VOLD] = v_old[1]
    table[row, T_LOSS] = loss
    table[row, T_LENGTH] = pos[0]
    code = landing_code(impulse[0], impulse[1], loop.ctrl)
    if code != status.IMPACT:  # not a landing: the row keeps the impulse asked for, not an impact
        table[row, T_S1] = np.nan
        table[row, T_SD1] = np.nan
        table[row, T_TIMPACT] = np.nan
        table[row, T_E1] = np.nan
        return code
    ankle[0] += pos[0]
    ankle[1] += pos[1]
    for i in range(N_X):
        y[i] = x_plus[i]
    return code


@kernel
def sole_on_path(pc, coeffs, cop, lp, ctrl, s_values, aux_rows, law):
    """The closed loop's auxiliary outputs (:func:`copwalk.core.closed_loop.rhs`, the controller's model
    as the plant) on the path ``coeffs`` at each s of ``s_values``, at (q^d(s), q^d'(s)) with sdot = 1,
    one row of ``aux_rows`` (n, N_AUX) each: the swing sole's A_SWING, A_SOLE_HEEL, A_SOLE_TOE (which
    depend on q alone) as the full-order guard sees them on its path (copwalk.problem.rough). ``ctrl``
    without the correction (``coeffs`` is the path, corrected or not); ``law`` the law's tag
    (copwalk.core.cl_laws.tag_of)."""
    x = np.zeros(N_X)
    dx = np.empty(N_X)
    aux = np.empty(N_AUX)
    w = np.zeros(W_SIZE)
    pt = np.empty(PT_SIZE)
    for i in range(s_values.shape[0]):
        path_into(coeffs, s_values[i], pt, 0)
        for k in range(5):
            x[X_Q + k] = pt[PT_Q + k]
            x[X_DQ + k] = pt[PT_D1 + k]
        x[X_S] = s_values[i]
        x[X_SD] = 1.0
        rhs(x, dx, aux, pc, pc, coeffs, cop, lp, ctrl, w, RHS_FULL, NATURAL, law)
        for k in range(N_AUX):
            aux_rows[i, k] = aux[k]


@kernel
def soles_on_path(pc, coeffs, s_values, aux_rows):
    """:func:`sole_on_path`'s A_SWING, A_SOLE_HEEL and A_SOLE_TOE alone (all the guard and the touch-down read;
    the other columns are left as they are), from the links' directions at q^d(s) as the closed loop's model
    terms compute them (:func:`copwalk.core.biped.model_terms`, its formulas for the two:
    :func:`copwalk.core.biped.swing_of_cosines`, :func:`copwalk.core.biped.sole_x_of_sines`), without the rest
    of the closed loop: bit for bit (tests/core/test_swing_heights.py)."""
    pt = np.empty(PT_SIZE, dtype=coeffs.dtype)
    sn = np.empty(5, dtype=pc.dtype)
    cs = np.empty(5, dtype=pc.dtype)
    for i in range(s_values.shape[0]):
        path_into(coeffs, s_values[i], pt, 0)
        link_angles_into(pt, PT_Q, sn, 0)
        for j in range(5):
            b = sn[j]
            sn[j] = np.sin(b)
            cs[j] = np.cos(b)
        aux_rows[i, A_SWING] = swing_of_cosines(pc, cs, 0)
        xa = sole_x_of_sines(pc, sn, 0)
        aux_rows[i, A_SOLE_HEEL] = xa - pc[P_LMIN]
        aux_rows[i, A_SOLE_TOE] = xa + pc[P_LMAX]


@kernel
def contact_guards(aux_rows, ctrl, ground, g):
    """:func:`contact_guard` at each row of ``aux_rows`` (:func:`sole_on_path`) into ``g``."""
    for i in range(aux_rows.shape[0]):
        g[i] = contact_guard(aux_rows[i, A_SWING] - ctrl[K_IMPACT_H], aux_rows[i], ctrl, ground)


@kernel
def touchdown_at(aux_row, ctrl, ground):
    """:func:`touchdown_code` at one row of :func:`sole_on_path`."""
    return touchdown_code(aux_row[A_SWING] - ctrl[K_IMPACT_H], aux_row, ctrl, ground)


@kernel
def landing_at(impulse, ctrl):
    """:func:`landing_code` of an impulse (I_x, I_z)."""
    return landing_code(impulse[0], impulse[1], ctrl)
