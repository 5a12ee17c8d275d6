"""The full-order closed loop while the stance foot pivots on its toe (the toe-rotation sub-phase).

State ``x`` (``N_XT`` = 15): the closed loop's 13 (copwalk.core.closed_loop.X_*: q, dq, s, sdot, W),
q_5 the stance shank's angle from the vertical as in the path (docs/toe-rotation.md), then the foot's
angle q_f about the toe and its rate (``X_QF``, ``X_DQF``). With the foot flat (q_f = dq_f = 0) the
first 13 entries mean what they mean in the flat-foot loop, so the flat -> pivot switch appends two
zeros. The 6-DoF model (copwalk.core.toe_model) reads Q = (q_f, q_1..q_4, q_5 - q_f), the ankle angle
from the foot's normal.

The controller (its model ``pc``) treats the six coordinates (q_f, q) as it treats q in the flat
phase (Sect. 3.2): their desired accelerations are affine in sddot,

    dd(q_f, q)^d = r'(s) sddot + V,   V = r''(s) sdot^2 + psi / eps^2   (eqs. 18-20),

r = (q_f^d, q^d) (q_f^d of copwalk.core.toe, from ``pc``'s P_TOE_*), with the finite-time term psi of
eq. (19) on every coordinate, the foot's angle included: the foot's angle is the sixth output, in the
place the CoP holds in the flat phase. Mapped to Q (the ankle row minus the foot's), the foot row of
the 6-DoF dynamics is unactuated, M_6[f] ddQ + h_6[f] = 0, and gives sddot (the counterpart of 22):

    sddot = -(M_6[f] V_Q + h_6[f]) / (M_6[f] Q^d'),

the five joint rows give the torques, Gamma = M_6[q] ddQ^d + h_6[q] (eq. 23). In the sub-phase both
laws are the same law: the CoP is at the toe, nothing is left to choose. The plant (``pp``) turns
about its toe: M_6 ddQ = (0, Gamma) - h_6, the toe's reaction R from copwalk.core.toe_model.

Guards (the closed loop's ``E_*`` indices, so the events machinery reads them unchanged): R_z at the
toe (took off), q_f (the heel came down: HEEL_DOWN), sdot (fell back), the relative denominator of
sddot minus sing_tol (singular), the swing sole's height above the ground (the ground is the toe's
level, not h_p below the rotated ankle) minus that of the path's landing (the impact), s_missed - s; the CoP guard at the toe and
law 2's switch have no meaning here and are held at 1.
"""

from __future__ import annotations

import numpy as np

from copwalk.core import status
from copwalk.core.biped import P_G, P_HP, P_LMAX, P_MASS, P_TOE_ANGLE, P_TOE_START, TB_H, TB_M, TB_SWING, model_terms
from copwalk.core.closed_loop import (A_COP, A_DDQ, A_ERR, A_GMODE, A_HEEL, A_LPLAN, A_MODE, A_POWER, A_RX, A_RZ,
                                      A_SAT, A_SDD, A_SING, A_SWING, A_TOE, A_TQ, E_FELL, E_HEEL, E_IMPACT,
                                      E_MISSED, E_MODE, E_SING, E_SLIP, E_TOE, E_TOOK_OFF, K_ANKLE_BIAS, K_C_B, K_C_NU,
                                      K_C_PHI, K_DELTA, K_EPS, K_IMPACT_H, K_MISSED_S, K_NOMINAL, K_NU, K_P_B,
                                      K_MU, K_P_NU, K_P_PHI, K_SER_B, K_SER_NU, K_SER_PHI, K_SING_TOL, K_TQ_LIMIT, N_AUX,
                                      N_EV, N_X, X_DQ, X_Q, X_S, X_SD, X_W, sig)
from copwalk.core.closed_loop import K_PUSH_FX, K_PUSH_FZ, K_PUSH_POINT
from copwalk.core.cop import RIGHT
from copwalk.core.jit import kernel
from copwalk.core.laws import MODE_FREE
from copwalk.core.linalg import spd_solve_into
from copwalk.core.push_force import add_generalised_force, add_pivot_force
from copwalk.core.path import PT_D1, PT_D2, PT_Q, PT_SIZE, path_into
from copwalk.core.toe import FA_D1, FA_D2, FA_Q, FA_SIZE, foot_angle_into
from copwalk.core.toe_model import (N_Y, TT_ANK, TT_B5, TT_G, TT_H, TT_M, TT_SIZE, Y_DQ, Y_DQF, Y_Q, Y_QF, heel_height,
                                    toe_reaction_into, toe_terms)

# ---- state: the flat-foot loop's, then the foot ----------------------------------------------------
X_QF = N_X  # q_f, rad
X_DQF = N_X + 1
N_XT = N_X + 2

# ---- auxiliary outputs: the closed loop's (copwalk.core.closed_loop.A_*), then -------------------
A_DDQF = N_AUX  # plant ddq_f
A_HEEL_Z = N_AUX + 1  # height of the stance heel, m
A_QF_ERR = N_AUX + 2  # q_f - q_f^d(s), rad
A_LAND = N_AUX + 3  # the swing sole's height above the ground at which the path lands, m
N_AUXT = N_AUX + 4

# ---- workspace -----------------------------------------------------------------------------------------
WT_C = 0  # controller's toe-model block (copwalk.core.toe_model.TT_*)
WT_P = TT_SIZE  # plant's block
WT_Y = 2 * TT_SIZE  # the state as toe_terms reads it, Q then dQ (12)
WT_QD = WT_Y + N_Y  # path point (copwalk.core.path.PT_*)
WT_RD = WT_QD + PT_SIZE  # Q^d, Q^d', Q^d'' in the order (q_f, q) (3 x 6)
WT_V = WT_RD + 18  # V (6)
WT_DDQ = WT_V + 6  # ddQ^d (6)
WT_B = WT_DDQ + 6  # right-hand side of the plant's solve (6)
WT_L = WT_B + 6  # Cholesky factor (36)
WT_R = WT_L + 36  # toe reaction (2)
WT_FA = WT_R + 2  # q_f^d and its s-derivatives (copwalk.core.toe.FA_*)
WT_PSI = WT_FA + FA_SIZE  # psi of eq. (19) on (q_f, q) (6), pivot_field_into's input
WT_RDQ = WT_PSI + 6  # Q^d' in Q's order (6)
WT_TQ = WT_RDQ + 6  # Gamma (5)
WT_SIZE = WT_TQ + 5


@kernel
def toe_coordinates_into(x, w, o):
    """The state x (N_XT: q, dq, ..., q_f, dq_f) as the toe model reads it, into w[o:o + N_Y]: Q = (q_f,
    q) and dQ, the ankle (q5) measured from the foot's normal."""
    w[o + Y_QF] = x[X_QF]
    w[o + Y_DQF] = x[X_DQF]
    for i in range(5):
        w[o + Y_Q + i] = x[X_Q + i]
        w[o + Y_DQ + i] = x[X_DQ + i]
    w[o + Y_Q + 4] -= x[X_QF]
    w[o + Y_DQ + 4] -= x[X_DQF]


@kernel
def _finite_time(e, de, ctrl):
    """psi of eq. (19) for error e = q - q^d and de = dq - q^d' sdot, regularised as in the flat loop
    (copwalk.core.closed_loop.rhs)."""
    eps = ctrl[K_EPS]
    nu = ctrl[K_NU]
    d2 = ctrl[K_DELTA] * ctrl[K_DELTA]
    z = eps * de
    sig_b = sig(z, ctrl[K_C_B], d2, ctrl[K_P_B], ctrl, K_SER_B)
    phi = e + sig_b / (2.0 - nu)
    sig_nu = sig(z, ctrl[K_C_NU], d2, ctrl[K_P_NU], ctrl, K_SER_NU)
    sig_phi = sig(phi, ctrl[K_C_PHI], d2, ctrl[K_P_PHI], ctrl, K_SER_PHI)
    return -sig_nu - sig_phi


@kernel
def clip_torques(w, o, lim):
    """Clip the five torques w[o:o + 5] to |Gamma_i| <= lim (on the real part: a complex step's
    clipped torque is the constant lim) and return the bit mask of the saturated joints, as
    copwalk.core.closed_loop.saturate_torques."""
    sat = 0
    if lim < np.inf:
        for i in range(5):
            if w[o + i].real > lim:
                w[o + i] = lim
                sat |= 1 << i
            elif w[o + i].real < -lim:
                w[o + i] = -lim
                sat |= 1 << i
    return sat


@kernel
def pivot_field_into(x, pc, pp, ctrl, late, w, dx):
    """dx/dt of the pivoting loop at x (N_XT; ``late`` = 1: of the flat plant under the pivot law at
    the flat state x, N_X, the foot held at q_f = dq_f = 0), in the dtype of x, w and dx: the pivot
    law's equations, written once for pivot_rhs and for the complex-step Jacobian
    (copwalk.core.toe_jacobian), which holds psi fixed where the loop evaluates it.

    Inputs in w, the caller's: r, r', r'' at s (order q_f, q) in w[WT_RD:WT_RD + 18], the finite-time
    terms psi of eq. (19) in w[WT_PSI:WT_PSI + 6]. Out in w: the controller's and the plant's
    toe-model blocks, Gamma (WT_TQ, clipped to K_TQ_LIMIT), ddQ (WT_B). Returns (den, sat, op):
    sddot's denominator (sddot = 0 where it is exactly zero), the bit mask of the saturated joints
    and the block of w holding the plant's toe model (WT_C when the plant runs as the model)."""
    sd = x[X_SD]
    toe_coordinates_into(x, w, WT_Y)
    toe_terms(pc, w, WT_Y, w, WT_C)
    inv_eps2 = 1.0 / (ctrl[K_EPS] * ctrl[K_EPS])
    for k in range(6):
        w[WT_V + k] = w[WT_RD + 12 + k] * sd * sd + w[WT_PSI + k] * inv_eps2  # (20)
        w[WT_RDQ + k] = w[WT_RD + 6 + k]
    # to Q: the ankle's acceleration from the foot's normal is the shank's minus the foot's
    w[WT_V + 5] -= w[WT_V]
    w[WT_RDQ + 5] -= w[WT_RDQ]
    # the unactuated foot row gives sddot
    num = w[WT_C + TT_H]
    den = 0.0
    for k in range(6):
        num += w[WT_C + TT_M + k] * w[WT_V + k]
        den += w[WT_C + TT_M + k] * w[WT_RDQ + k]
    sdd = 0.0
    if den != 0.0:
        sdd = -num / den
    for k in range(6):
        w[WT_DDQ + k] = w[WT_RDQ + k] * sdd + w[WT_V + k]
    # (23) on the five joints, the controller's 6-DoF model
    for i in range(5):
        acc = w[WT_C + TT_H + 1 + i]
        for k in range(6):
            acc += w[WT_C + TT_M + 6 * (1 + i) + k] * w[WT_DDQ + k]
        w[WT_TQ + i] = acc
    w[WT_TQ + 4] += ctrl[K_ANKLE_BIAS]
    sat = clip_torques(w, WT_TQ, ctrl[K_TQ_LIMIT])  # the plant's actuator limits, as the flat loop's
    dx[X_S] = sd
    dx[X_SD] = sdd
    # the plant (+ J_p^T F of a finite push the controller does not know)
    fx = ctrl[K_PUSH_FX]
    fz = ctrl[K_PUSH_FZ]
    pushed = fx != 0.0 or fz != 0.0
    power = 0.0
    if late == 1:  # the flat plant at q_f = 0: M ddq = Gamma (+ J_p^T F) - h
        model_terms(pp, x, X_Q, w, WT_P)
        for i in range(5):
            w[WT_DDQ + i] = w[WT_TQ + i]
        if pushed:
            add_generalised_force(pp, w, WT_P, int(ctrl[K_PUSH_POINT]), fx, fz, w, WT_DDQ)
        for i in range(5):
            w[WT_DDQ + i] -= w[WT_P + TB_H + i]
        spd_solve_into(5, w, WT_P + TB_M, w, WT_DDQ, w, WT_B, w, WT_L)
        for i in range(5):
            dx[X_Q + i] = x[X_DQ + i]
            dx[X_DQ + i] = w[WT_B + i]
            power += w[WT_TQ + i] * x[X_DQ + i]
        dx[X_W] = power
        return den, sat, WT_P
    # the pivoting plant: M_6 ddQ = (0, Gamma) - h_6 (+ J_p^T F)
    if ctrl[K_NOMINAL] == 1.0 and sat == 0 and not pushed:
        op = WT_C
        for k in range(6):
            w[WT_B + k] = w[WT_DDQ + k]
    else:
        op = WT_P
        toe_terms(pp, w, WT_Y, w, WT_P)
        w[WT_DDQ] = -w[WT_P + TT_H]  # the plant's right-hand side, in WT_DDQ (ddQ^d is no longer needed)
        for i in range(5):
            w[WT_DDQ + 1 + i] = w[WT_TQ + i] - w[WT_P + TT_H + 1 + i]
        if pushed:
            add_pivot_force(pp, w, WT_P, int(ctrl[K_PUSH_POINT]), fx, fz, w, WT_DDQ)
        spd_solve_into(6, w, WT_P + TT_M, w, WT_DDQ, w, WT_B, w, WT_L)
    for i in range(5):
        dx[X_Q + i] = x[X_DQ + i]
        dx[X_DQ + i] = w[WT_B + 1 + i]
        power += w[WT_TQ + i] * w[WT_Y + Y_DQ + i]  # Gamma_5 on the ankle's rate from the foot
    dx[X_DQ + 4] += w[WT_B]  # back to the shank's absolute angle
    dx[X_W] = power
    dx[X_QF] = x[X_DQF]
    dx[X_DQF] = w[WT_B]
    return den, sat, op


@kernel
def pivot_rhs(x, dx, aux, pc, pp, coeffs, ctrl, w):
    """dx/dt and the auxiliary outputs (``A_*``, N_AUXT) of the pivoting closed loop at state x
    (N_XT); returns a status code (SINGULAR on an exactly zero denominator, else COMPLETED)."""
    s = x[X_S]
    sd = x[X_SD]
    path_into(coeffs, s, w, WT_QD)
    foot_angle_into(pc[P_TOE_START], pc[P_TOE_ANGLE], s, RIGHT, w, WT_FA)  # at s_r: the rotation's side
    qf = w[WT_FA + FA_Q]
    rq = WT_RD
    rd = WT_RD + 6
    rdd = WT_RD + 12
    w[rq] = qf
    w[rd] = w[WT_FA + FA_D1]
    w[rdd] = w[WT_FA + FA_D2]
    for i in range(5):
        w[rq + 1 + i] = w[WT_QD + PT_Q + i]
        w[rd + 1 + i] = w[WT_QD + PT_D1 + i]
        w[rdd + 1 + i] = w[WT_QD + PT_D2 + i]
    err = 0.0
    for k in range(6):  # the errors of (q_f, q), the state's own coordinates
        xk = x[X_QF] if k == 0 else x[X_Q + k - 1]
        dxk = x[X_DQF] if k == 0 else x[X_DQ + k - 1]
        e = xk - w[rq + k]
        de = dxk - w[rd + k] * sd
        if k > 0 and abs(e) > err:
            err = abs(e)
        w[WT_PSI + k] = _finite_time(e, de, ctrl)
    den, sat, op = pivot_field_into(x, pc, pp, ctrl, 0, w, dx)
    code = status.SINGULAR if den == 0.0 else status.COMPLETED
    n2 = 0.0
    p2 = 0.0
    for k in range(6):
        n2 += w[WT_C + TT_M + k] * w[WT_C + TT_M + k]
        p2 += w[WT_RDQ + k] * w[WT_RDQ + k]
    nrm = np.sqrt(n2 * p2)
    aux[A_SING] = abs(den) / nrm if nrm > 0.0 else 0.0
    for i in range(5):
        aux[A_TQ + i] = w[WT_TQ + i]
        aux[A_DDQ + i] = dx[X_DQ + i]
    aux[A_SAT] = sat
    toe_reaction_into(pp, w, op, w, WT_B, w, WT_R)
    if ctrl[K_PUSH_FX] != 0.0 or ctrl[K_PUSH_FZ] != 0.0:  # the toe supplies m a_G + m g e_z less the push's force
        w[WT_R] -= ctrl[K_PUSH_FX]
        w[WT_R + 1] -= ctrl[K_PUSH_FZ]
    aux[A_DDQF] = dx[X_DQF]
    aux[A_SDD] = dx[X_SD]
    aux[A_RX] = w[WT_R]
    aux[A_RZ] = w[WT_R + 1]
    aux[A_COP] = pp[P_LMAX]  # the CoP is at the toe, l = l_max (P_LMAX) from the ankle along the sole
    aux[A_LPLAN] = pc[P_LMAX]
    aux[A_MODE] = MODE_FREE
    aux[A_GMODE] = 1.0
    aux[A_HEEL] = 1.0
    aux[A_TOE] = 1.0
    # the swing sole above the ground: the stance ankle's height above the toe, the swing ankle above
    # the stance ankle, h_p down to the sole
    aux[A_SWING] = w[WT_C + TT_ANK + 1] + w[WT_C + TT_B5 + TB_SWING] - pc[P_HP]
    # the path lands at q^d(1) with the foot at q_f^d(1) = P_TOE_ANGLE: its swing sole is then
    # K_IMPACT_H (the height of the impact surface from the sole's flat-foot level) plus the stance
    # ankle's rise above h_p above the ground
    qe = pc[P_TOE_ANGLE]
    aux[A_LAND] = ctrl[K_IMPACT_H] + pc[P_LMAX] * np.sin(qe) + pc[P_HP] * (np.cos(qe) - 1.0)
    aux[A_ERR] = err
    aux[A_HEEL_Z] = heel_height(pp, x[X_QF])
    aux[A_QF_ERR] = x[X_QF] - qf
    aux[A_POWER] = dx[X_W]
    return code


@kernel
def pivot_guards_into(x, aux, ctrl, g):
    """Guard values of the pivoting loop at the closed loop's indices (module docstring)."""
    g[E_TOOK_OFF] = aux[A_RZ]
    g[E_HEEL] = x[X_QF]
    g[E_TOE] = 1.0
    g[E_FELL] = x[X_SD]
    g[E_SING] = aux[A_SING] - ctrl[K_SING_TOL]
    g[E_IMPACT] = aux[A_SWING] - aux[A_LAND]
    g[E_MISSED] = ctrl[K_MISSED_S] - x[X_S]
    g[E_MODE] = 1.0
    mu = ctrl[K_MU]  # the friction cone at the toe, as the flat loop's at the sole
    g[E_SLIP] = mu * aux[A_RZ] - abs(aux[A_RX]) if mu < np.inf else 1.0


# the outcome of each guard while pivoting
PIVOT_EVENT_CODE = np.array(
    [status.TOOK_OFF, status.HEEL_DOWN, status.COMPLETED, status.FELL_BACK, status.SINGULAR,
     status.COMPLETED, status.GUARD_MISSED, status.COMPLETED, status.SLIPPED],
    dtype=np.int64,
)
assert PIVOT_EVENT_CODE.shape[0] == N_EV


@kernel
def pivot_closed_loop(x, pc, pp, coeffs, ctrl):
    """(dx/dt, aux, code) of the pivoting loop at one state, allocating: Python callers and tests."""
    dx = np.empty(N_XT)
    aux = np.empty(N_AUXT)
    w = np.zeros(WT_SIZE)
    code = pivot_rhs(x, dx, aux, pc, pp, coeffs, ctrl, w)
    return dx, aux, code


@kernel
def pivot_energy(p, x):
    """Kinetic (rotors included) and potential energy of the pivoting robot at state x (N_XT)."""
    y = np.empty(N_Y)
    toe_coordinates_into(x, y, 0)
    w = np.zeros(TT_SIZE)
    toe_terms(p, y, 0, w, 0)
    kinetic = 0.0
    for i in range(6):
        for k in range(6):
            kinetic += 0.5 * y[6 + i] * w[TT_M + 6 * i + k] * y[6 + k]
    return kinetic, p[P_G] * p[P_MASS] * w[TT_G + 1]
