"""The closed loop with its variational equations: the state-transition matrix integrated alongside.

The augmented state is ``y = (x, Phi)``: x the closed loop's state (``copwalk.core.closed_loop.X_*``,
N_X = 13) and Phi a (N_V x ncol) block of tangent columns, stored column after column from
``y[N_X]`` (``y[N_X + N_V * j + i] = Phi[i, j]``), N_V = 12 for (q, dq, s, sdot) (the work W is left
out). Each column obeys dPhi/dt = J(x) Phi, with J the Jacobian of the closed loop in the branch of
law 2 in use. One column (``forced``, or none if it is >= ncol) is a parameter column instead: it
obeys dPhi/dt = J Phi + df/dp for p a constant offset of the plant's stance-ankle torque
(``K_ANKLE_BIAS``): df/dp = (0, M_p^-1 e_5, 0, 0), the controller being unaware of it. It is the
torque disturbance of the gait sensitivity norm (an ankle-torque offset moves the CoP by -1/R_z per
N m, eq. 9).

J has six non-trivial rows (ddq and sddot); the others are dq/dt = dq and ds/dt = sdot
(:func:`copwalk.core.closed_loop_jacobian.rhs_jacobian` gives the six rows).
"""

from __future__ import annotations

from copwalk.core.biped import TB_M
from copwalk.core.closed_loop import JS_XQ, K_CORR, K_NOMINAL, N_X, W_C, W_JS, W_P, rhs
from copwalk.core.correction import C_ON
from copwalk.core.correction_tangents import add_field_tangents
from copwalk.core.jit import inline_kernel, nrt_free_jit
from copwalk.core.closed_loop_jacobian import rhs_jacobian
from copwalk.core.linalg import spd_solve_into

N_V = 12  # tangent coordinates: q (5), dq (5), s, sdot
V_Q = 0
V_DQ = 5
V_S = 10
V_SD = 11
JAC_SHAPE = (6, N_V)  # the non-trivial rows: d ddq (5 x 12), d sddot (1 x 12)
GRAD_SHAPE = (3, N_V)  # gradients of law 2's target, u1 and u2 (rows)


@inline_kernel
def field(y, dy, aux, pc, pp, coeffs, cop, lp, ctrl, w, full, mode, ncol, forced, jac, grads, law):
    """dy/dt of the augmented state: the closed loop (copwalk.core.closed_loop.rhs) and, for ncol > 0,
    J Phi column by column (+ df/dp on column ``forced``); ``jac``, ``grads`` None: the closed loop only.
    Returns rhs's status code."""
    code = rhs(y, dy, aux, pc, pp, coeffs, cop, lp, ctrl, w, full, mode, law)
    if jac is None:  # no scratch: numba prunes the rest unseen (copwalk.core.hybrid passes arrays, ncol 0)
        return code
    if ncol == 0:
        return code
    return _tangent_field(y, dy, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, ncol, forced, jac, grads, law, code)


@nrt_free_jit
def _tangent_field(y, dy, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, ncol, forced, jac, grads, law, code):
    """:func:`field`'s tangent columns, after rhs (status ``code``) at y: a kernel of its own, and
    :func:`field` inlined into its callers, so that a plain run (ncol 0) through the loop compiled for
    tangents calls rhs as before, its arguments without the tangents' (docs/compile.md, "The cold test
    suite")."""
    code_j = rhs_jacobian(y, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads, law)
    if code == 0:
        code = code_j
    for j in range(ncol):
        o = N_X + N_V * j
        for i in range(5):
            dy[o + V_Q + i] = y[o + V_DQ + i]
        dy[o + V_S] = y[o + V_SD]
        for r in range(6):
            acc = 0.0
            for c in range(N_V):
                acc += jac[r, c] * y[o + c]
            if r < 5:
                dy[o + V_DQ + r] = acc
            else:
                dy[o + V_SD] = acc
    if ctrl[K_CORR + C_ON] != 0.0:  # + (df/db) db_j: the correction's coefficients are constant states
        add_field_tangents(y, dy, aux, pc, lp, ctrl, w, mode, ncol, law)  # singular where rhs_jacobian is
    if forced < ncol:  # + M_p^-1 e_5, solved in rhs_jacobian's b-space scratch (free once it has returned;
        # JS_DVQ, JS_DVD stay for a switch's saltation, copwalk.core.correction_tangents.switch_guard_tangents)
        o = N_X + N_V * forced
        fs = W_JS + JS_XQ
        for i in range(5):
            w[fs + 25 + i] = 0.0
        w[fs + 29] = 1.0
        m_off = (W_C if ctrl[K_NOMINAL] == 1.0 else W_P) + TB_M
        spd_solve_into(5, w, m_off, w, fs + 25, w, fs + 30, w, fs)
        for i in range(5):
            dy[o + V_DQ + i] += w[fs + 30 + i]
    return code
