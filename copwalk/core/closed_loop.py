"""Right-hand side of the full-order closed loop (paper Sects. 3.2, 4), and its guards.

State ``x`` (``N_X`` = 13, offsets ``X_*``): q (5), dq (5), s, sdot and W, the work of the torques
since the step began (an extra state so that the energy balance can be checked).

At every evaluation, with the controller's model ``pc`` and the plant ``pp``:

* reference q^d(s), q'(s), q''(s); tracking error e = q - q^d, de = dq - q' sdot;
* finite-time term (Bhat and Bernstein) psi = -sig(eps de, nu) - sig(phi, nu / (2 - nu)),
  phi = e + sig(eps de, 2 - nu) / (2 - nu), so that d2e/dt2 = psi / eps^2 (eq. 18 applied to
  e = q - q^d: the printed e_q = q^d - q makes (18) destabilising). sig(x, a) = sign(x) |x|^a is
  regularised as x (x^2 + delta^2)^((a - 1) / 2), smooth and exact for |x| >> delta;
* v = q'' sdot^2 + psi / eps^2 (eq. 20); sddot from the law (its ``cl_sddot``, :mod:`copwalk.core.cl_laws`,
  shared with the zero dynamics), with N0, Nl, h0, hl of eq. (11) of the controller's model at the
  actual state;
* Gamma = M_c (q' sddot + v) + h_c (eq. 23), saturated at +-K_TQ_LIMIT on each joint (actuator limits;
  the applied torque, A_TQ, is the saturated one, A_SAT the mask); the plant's ddq = M_p^-1 (Gamma - h_p)
  (eq. 2; the plant's solve is taken whenever a torque saturates, even with a nominal plant), its
  reaction R (eqs. 7-8) and its CoP l = -(Gamma_5 + h_p R_x) / R_z from the foot balance (9).

Guards (``E_*``; each crosses from positive to non-positive, SciPy's ``direction = -1``):
R_z (took off), R_z (l + l_min + tol) and R_z (l_max + tol - l) (CoP outside; multiplied by R_z so
they stay smooth as R_z -> 0), sdot (fell back), |D| / (|N0 + l Nl| |q'|) - sing_tol (law 1 singular
denominator of (22)), swing-foot height minus the impact height (armed once the foot has been above
it; before s = scuff_s it is a scuff, else the impact), s_missed - s (guard missed) and law 2's switch
value (:func:`copwalk.core.laws.law2_switch`: the branch of (31) in use stops being the natural one;
not the end of a step but a switch of branch, located like the others so that no integrator step
straddles the kink), and K_MU R_z - |R_x| (slipped; a constant with no friction limit). The impact
guard's swing height becomes the sole's contact with the ground ahead in copwalk.core.footing.

Everything here works on flat arrays; offsets are the module constants; nothing allocates in the
right-hand side (a workspace ``w`` of ``W_SIZE`` floats is passed down).

:func:`copwalk.core.closed_loop_jacobian.rhs_jacobian`, called right after :func:`rhs` at the same
state, differentiates it exactly; its scratch is ``w[W_JS:]`` (layout ``JS_*`` below).
"""

from __future__ import annotations

import numpy as np

from copwalk.core import status
from copwalk.core.biped import (P_G, P_HP, P_LMAX, P_LMIN, P_MASS, TB_H, TB_J, TB_M, TB_QUAD, TB_SB, TB_SIZE, TB_SWING,
                                cop_coefficients_into, model_terms, sole_x_of_sines)
from copwalk.core.cop import cop_at
from copwalk.core.correction import C_BLEND, C_ON, N_CORR, correction_into
from copwalk.core.jit import inline_kernel, kernel, nrt_free_jit
from copwalk.core.cl_laws import law_sddot, tag_of
from copwalk.core.laws import LF_TRACKS_COP, LP_FLAGS, target_speed
from copwalk.core.linalg import spd_solve_into
from copwalk.core.model_jacobian import CG_SIZE
from copwalk.core.path import PT_D1, PT_D2, PT_Q, PT_SIZE, path_into
from copwalk.core.push_force import add_generalised_force

# ---- state -------------------------------------------------------------------------------------
X_Q = 0
X_DQ = 5
X_S = 10
X_SD = 11
X_W = 12
N_X = 13

# ---- control vector (built by control_vector) ----------------------------------------------------
K_EPS = 0  # epsilon of (18), s
K_NU = 1  # nu of (19)
K_DELTA = 2  # regularisation of sign(x)|x|^a, rad
K_IMPACT_H = 3  # swing-foot height of the impact surface, m
K_SCUFF_S = 4  # a touch-down before this s is a scuff
K_MISSED_S = 5  # s beyond which the impact is declared missed
K_COP_TOL = 6  # CoP may exceed the foot by this much before COP_OUTSIDE, m
K_SING_TOL = 7  # relative denominator of (22) below which the run is SINGULAR
K_NOMINAL = 8  # 1 if the plant vector equals the controller's (skips the plant's solve)
K_MAX_STEPS = 9  # integrator steps (accepted + rejected) before NOT_FINITE
K_C_NU = 10  # (nu - 1) / 2
K_P_NU = 11  # delta^(nu - 1)
K_C_PHI = 12  # (a - 1) / 2, a = nu / (2 - nu)
K_P_PHI = 13  # delta^(a - 1)
K_C_B = 14  # (1 - nu) / 2  (exponent 2 - nu)
K_P_B = 15  # delta^(1 - nu)
N_SERIES = 7
K_SER_NU = 16  # binomial coefficients C(c, k), k = 1..N_SERIES, of (1 + u)^c for c = K_C_NU ...
K_SER_PHI = K_SER_NU + N_SERIES  # ... for c = K_C_PHI
K_SER_B = K_SER_PHI + N_SERIES  # ... for c = K_C_B
K_ANKLE_BIAS = K_SER_B + N_SERIES  # a constant offset added to the plant's stance-ankle torque, N m
K_TQ_LIMIT = K_ANKLE_BIAS + 1  # actuator limit |Gamma_i| <= K_TQ_LIMIT on the plant, N m (inf: none)
K_MU = K_TQ_LIMIT + 1  # Coulomb friction |R_x| <= K_MU R_z at the stance foot and the landing (inf: none)
K_EDGE_X = K_MU + 1  # where the ground's height changes, ahead of the stance ankle, m (copwalk.core.footing)
K_PUSH_FX = K_EDGE_X + 1  # a finite push's force on the plant, N (0: none; copwalk.core.push_force) ...
K_PUSH_FZ = K_PUSH_FX + 1
K_PUSH_POINT = K_PUSH_FZ + 1  # ... and its point (copwalk.core.resets.PUSH_*); set by the hybrid loop
K_CORR = K_PUSH_POINT + 1  # the post-impact correction's block (copwalk.core.correction.C_*, N_CORR)
K_SIZE = K_CORR + N_CORR
SERIES_U = 1e-2  # (1 + u)^c by its series for u = x^2 / delta^2 below this (remainder < 1e-16)

# ---- auxiliary outputs of the right-hand side ------------------------------------------------------
A_DDQ = 0  # plant ddq (5)
A_TQ = 5  # torques Gamma applied to the plant (5): (23) plus the ankle offset K_ANKLE_BIAS, N m
A_COP = 10  # plant CoP l, m
A_RX = 11  # plant reaction, N
A_RZ = 12
A_SDD = 13  # sddot
A_SING = 14  # |D| / (|N0 + l Nl| |q'|) of (22) (law 1), 1 for law 2
A_HEEL = 15  # R_z (l + l_min + tol)
A_TOE = 16  # R_z (l_max + tol - l)
A_SWING = 17  # swing-foot height, m
A_POWER = 18  # Gamma . dq, W
A_LPLAN = 19  # the controller's CoP (its model), m
A_ERR = 20  # max_i |q_i - q^d_i(s)|, rad
A_MODE = 21  # law 2: the branch of (31) the target falls in at this state (copwalk.core.laws.MODE_*)
A_GMODE = 22  # law 2: switch value of the branch in use (> 0 while it is the natural one)
A_SAT = 23  # bit mask of the joints whose torque is saturated at K_TQ_LIMIT (0: none)
A_SOLE_HEEL = 24  # swing heel x ahead of the stance ankle (the sole is h_p below the swing ankle), m
A_SOLE_TOE = 25  # swing toe x
N_AUX = 26

# ---- guards ----------------------------------------------------------------------------------------
E_TOOK_OFF = 0
E_HEEL = 1
E_TOE = 2
E_FELL = 3
E_SING = 4
E_IMPACT = 5
E_MISSED = 6
E_MODE = 7  # law 2 leaves the branch of (31) in use: not an end of the step, a switch
E_SLIP = 8  # K_MU R_z - |R_x|: the stance foot leaves the friction cone
N_EV = 9

# outcome of each guard
EVENT_CODE = np.array(
    [status.TOOK_OFF, status.COP_OUTSIDE, status.COP_OUTSIDE, status.FELL_BACK, status.SINGULAR,
     status.COMPLETED, status.GUARD_MISSED, status.COMPLETED, status.SLIPPED],
    dtype=np.int64,
)

# ---- workspace -------------------------------------------------------------------------------------
W_C = 0  # controller's model block (copwalk.core.biped.TB_*)
W_P = TB_SIZE  # plant's model block
W_QD = 2 * TB_SIZE  # path point (copwalk.core.path.PT_*)
W_V = W_QD + PT_SIZE  # v of (20) (5)
W_DDQ = W_V + 5  # commanded ddq (5)
W_L = W_DDQ + 5  # Cholesky factor (25)
W_B = W_L + 25  # right-hand side of the plant's solve (5)
W_E = W_B + 5  # tracking errors e (5)
W_Z = W_E + 5  # eps de (5)
W_N = W_Z + 5  # N0, Nl, h0, hl of (11) (12)
# what rhs leaves for rhs_jacobian
W_PHI = W_N + 12  # phi of the finite-time term (5)
W_SIG = W_PHI + 5  # sig(eps de, 2 - nu), sig(eps de, nu), sig(phi, a) (3 x 5)
W_LAW = W_SIG + 15  # d0, dl, e0, el, l^d, dl^d/ds, sdot_c, sdot_c', sdot_c'' (LW_*)
LW_D0 = 0
LW_DL = 1
LW_E0 = 2
LW_EL = 3
LW_LD = 4
LW_DLD = 5
LW_SC = 6
LW_DSC = 7
LW_D2SC = 8
W_JS = W_LAW + 9  # scratch of rhs_jacobian (JS_*)
JS_DVQ = 0  # dv_i/dq_i, dv_i/d dq_i, dv_i/ds, dv_i/d sdot (4 x 5)
JS_DVD = 5
JS_DVS = 10
JS_DVSD = 15
JS_CG = 20  # CoP gradients (copwalk.core.model_jacobian.CG_*, 30)
JS_TMP = JS_CG + CG_SIZE  # scratch (35)
JS_G = JS_TMP + 35  # gradients over (q, dq, s, sdot) of d0, dl, e0, el (4 x 12)
JS_SDD = JS_G + 48  # gradient of sddot (12)
JS_GR = JS_SDD + 12  # law 2: gradients of the target, u1, u2 (3 x 12)
JS_UB = JS_GR + 36  # T ddq commanded, T ddq plant (2 x 5)
JS_XQ = JS_UB + 10  # b-space d(Gamma - M_p ddq - h_p)/db, d(h_c - h_p)/d db (2 x 25)
JS_XD = JS_XQ + 25
JS_R = JS_XD + 25  # right-hand side of the plant's solve (5 x 12)
JS_SQ = JS_R + 60  # saturated torques: b-space d(M_c ddq_cmd + h_c)/db, d h_c/d db (2 x 25) ...
JS_SD = JS_SQ + 25
JS_SR = JS_SD + 25  # ... and in joint space, rows of 12 (5 x 12)
JS_SIZE = JS_SR + 60
W_CB = W_JS + JS_SIZE  # the correction's Bezier basis at s (copwalk.core.correction.basis_into, 20)
W_SIZE = W_CB + 20


def control_vector(epsilon, nu, delta, impact_height, scuff_s, missed_s, cop_tol, sing_tol, nominal,
                   max_steps, ankle_bias=0.0, torque_limit=None, friction=None, edge_x=np.inf, correction=0.0,
                   blend=0.5):
    """The control vector ``ctrl`` (offsets ``K_*``). Plain numpy, built once per problem. An ankle
    offset makes the plant differ from the controller's model (K_NOMINAL 0: the plant's own solve).
    ``torque_limit`` (N m, None: no limit) saturates the torques the plant receives. ``friction`` (mu,
    None: no limit) bounds |R_x / R_z|; ``edge_x`` (m) is where the ground ahead changes height.
    ``correction`` 1: the post-impact Bezier correction with s_c = ``blend`` (copwalk.core.correction)."""
    c = np.zeros(K_SIZE)
    c[K_TQ_LIMIT] = np.inf if torque_limit is None else float(torque_limit)
    c[K_MU] = np.inf if friction is None else float(friction)
    c[K_EDGE_X] = edge_x
    c[K_CORR + C_ON] = correction
    c[K_CORR + C_BLEND] = blend
    a = nu / (2.0 - nu)
    c[K_EPS] = epsilon
    c[K_NU] = nu
    c[K_DELTA] = delta
    c[K_IMPACT_H] = impact_height
    c[K_SCUFF_S] = scuff_s
    c[K_MISSED_S] = missed_s
    c[K_COP_TOL] = cop_tol
    c[K_SING_TOL] = sing_tol
    c[K_NOMINAL] = 1.0 if nominal and ankle_bias == 0.0 else 0.0
    c[K_ANKLE_BIAS] = ankle_bias
    c[K_MAX_STEPS] = max_steps
    c[K_C_NU] = 0.5 * (nu - 1.0)
    c[K_P_NU] = delta ** (nu - 1.0)
    c[K_C_PHI] = 0.5 * (a - 1.0)
    c[K_P_PHI] = delta ** (a - 1.0)
    c[K_C_B] = 0.5 * (1.0 - nu)
    c[K_P_B] = delta ** (1.0 - nu)
    for off, ce in ((K_SER_NU, c[K_C_NU]), (K_SER_PHI, c[K_C_PHI]), (K_SER_B, c[K_C_B])):
        binom = 1.0
        for k in range(1, N_SERIES + 1):
            binom *= (ce - (k - 1)) / k
            c[off + k - 1] = binom
    return c


# ---------------------------------------------------------------------------------------------------
# the regularised powers of the finite-time controller


@kernel
def series(u, ctrl, off):
    """(1 + u)^c for 0 <= u < SERIES_U from its binomial series (coefficients ctrl[off:off + 7]),
    evaluated by Estrin's scheme (short dependency chains)."""
    u2 = u * u
    lo = (ctrl[off] + ctrl[off + 1] * u) + u2 * (ctrl[off + 2] + ctrl[off + 3] * u)
    hi = (ctrl[off + 4] + ctrl[off + 5] * u) + u2 * ctrl[off + 6]
    return 1.0 + u * (lo + (u2 * u2) * hi)


@kernel
def sig(x, c, d2, dpow, ctrl, off):
    """sign(x) |x|^a regularised: x (x^2 + delta^2)^c with c = (a - 1) / 2, dpow = delta^(2c);
    for x^2 << delta^2 by the series of (1 + x^2 / delta^2)^c, exact to round-off and without pow()."""
    u = x * x / d2
    if u < SERIES_U:
        return x * dpow * series(u, ctrl, off)
    return x * (x * x + d2) ** c


@inline_kernel
def saturate_torques(aux, lim):
    """Clip the five torques aux[A_TQ:] to |Gamma_i| <= lim in place; aux[A_SAT] and the return value are
    the bit mask of the saturated joints (0 with lim = inf)."""
    sat = 0
    if lim < np.inf:
        for i in range(5):
            if aux[A_TQ + i] > lim:
                aux[A_TQ + i] = lim
                sat |= 1 << i
            elif aux[A_TQ + i] < -lim:
                aux[A_TQ + i] = -lim
                sat |= 1 << i
    aux[A_SAT] = sat
    return sat


@inline_kernel
def _store_v(w, i, phi, sig_b, sig_nu, sig_phi, sd, inv_eps2):
    """Joint i's finite-time terms into w (rhs_jacobian reads them back) and v of (20):
    v = q'' sdot^2 + psi / eps^2, psi = -sig(eps de, nu) - sig(phi, a)."""
    w[W_PHI + i] = phi
    w[W_SIG + i] = sig_b
    w[W_SIG + 5 + i] = sig_nu
    w[W_SIG + 10 + i] = sig_phi
    w[W_V + i] = w[W_QD + PT_D2 + i] * sd * sd + (-sig_nu - sig_phi) * inv_eps2  # (20)


# ---------------------------------------------------------------------------------------------------
# the closed loop

# compiled by copwalk.core.jit.nrt_free_jit: no reference counting, IEEE operation order (see there)


# rhs's flags as runtime values: numba gives a constant argument a literal type and compiles the callee once
# per constant, but a numpy scalar global is not a literal, so one machine code of rhs (and of the
# variational field) serves every caller. Pass these (and copwalk.core.laws.NATURAL), not True / False /
# MODE_NATURAL.
RHS_FULL = np.bool_(True)
RHS_LEAN = np.bool_(False)


@nrt_free_jit
def rhs(x, dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, full, mode, law):
    """dx/dt and the auxiliary outputs at state x with law 2 in branch ``mode`` of (31)
    (MODE_NATURAL: the branch the target falls in) for the law of tag ``law``
    (:func:`copwalk.core.cl_laws.tag_of`: its hooks are chosen at compile time); returns a status code
    (SINGULAR on an exactly zero denominator, else COMPLETED). Non-finite values are left for the integrator to reject.

    With ``full`` false (the inner Runge-Kutta stages) only dx, A_DDQ, A_TQ, A_SDD and A_POWER are
    filled: the reaction, CoP, guards and error are skipped. Either way ``w`` is left as
    :func:`rhs_jacobian` reads it (with A_MODE, A_SDD and A_DDQ of ``aux``)."""
    s = x[X_S]
    sd = x[X_SD]
    path_into(coeffs, s, w, W_QD)
    if ctrl[K_CORR + C_ON] != 0.0:  # the reference of this step is q^d + q_c
        correction_into(ctrl, K_CORR, s, w, W_QD, w, W_CB)
    model_terms(pc, x, X_Q, w, W_C)
    eps = ctrl[K_EPS]
    nu = ctrl[K_NU]
    d2 = ctrl[K_DELTA] * ctrl[K_DELTA]
    inv_eps2 = 1.0 / (eps * eps)
    inv_2mnu = 1.0 / (2.0 - nu)
    err = 0.0
    # the errors; while all of e, eps de and phi are << delta the regularised powers are linear
    # (expansion exact to round-off), and that common case must not pay for 15 pow() calls, which
    # LLVM would otherwise evaluate speculatively on both sides of a per-value branch
    thr = SERIES_U * d2
    small = True
    for i in range(5):
        e = x[X_Q + i] - w[W_QD + PT_Q + i]
        z = eps * (x[X_DQ + i] - w[W_QD + PT_D1 + i] * sd)
        w[W_E + i] = e
        w[W_Z + i] = z
        if full and abs(e) > err:
            err = abs(e)
        if e * e >= thr or z * z >= thr:
            small = False
    if small:
        inv_d2 = 1.0 / d2
        for i in range(5):  # no early exit, so that the five joints overlap in the pipeline
            z = w[W_Z + i]
            uz = z * z * inv_d2
            sig_b = z * ctrl[K_P_B] * series(uz, ctrl, K_SER_B)
            phi = w[W_E + i] + sig_b * inv_2mnu
            uphi = phi * phi * inv_d2
            small = small and uphi < SERIES_U
            sig_nu = z * ctrl[K_P_NU] * series(uz, ctrl, K_SER_NU)
            sig_phi = phi * ctrl[K_P_PHI] * series(uphi, ctrl, K_SER_PHI)
            _store_v(w, i, phi, sig_b, sig_nu, sig_phi, sd, inv_eps2)
    if not small:
        for i in range(5):
            z = w[W_Z + i]
            sig_b = sig(z, ctrl[K_C_B], d2, ctrl[K_P_B], ctrl, K_SER_B)
            phi = w[W_E + i] + sig_b * inv_2mnu
            sig_nu = sig(z, ctrl[K_C_NU], d2, ctrl[K_P_NU], ctrl, K_SER_NU)
            sig_phi = sig(phi, ctrl[K_C_PHI], d2, ctrl[K_P_PHI], ctrl, K_SER_PHI)
            _store_v(w, i, phi, sig_b, sig_nu, sig_phi, sd, inv_eps2)
    # eq. (11) with the controller's model at the actual state
    cop_coefficients_into(pc, w, W_C, w, W_N)
    d0 = 0.0
    dl = 0.0
    e0 = w[W_N + 10]
    el = w[W_N + 11]
    for k in range(5):
        n0 = w[W_N + k]
        nl = w[W_N + 5 + k]
        d0 += n0 * w[W_QD + PT_D1 + k]
        dl += nl * w[W_QD + PT_D1 + k]
        e0 += n0 * w[W_V + k]
        el += nl * w[W_V + k]
    code = status.COMPLETED
    l_d, dl_d = cop_at(cop, s, 0)
    sc, dsc, d2sc = target_speed(lp, s)
    w[W_LAW + LW_D0] = d0
    w[W_LAW + LW_DL] = dl
    w[W_LAW + LW_E0] = e0
    w[W_LAW + LW_EL] = el
    w[W_LAW + LW_LD] = l_d
    w[W_LAW + LW_DLD] = dl_d
    w[W_LAW + LW_SC] = sc
    w[W_LAW + LW_DSC] = dsc
    w[W_LAW + LW_D2SC] = d2sc
    sdd, ok, natural, g_mode = law_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, pc[P_LMIN], pc[P_LMAX], mode)
    if not ok:
        code = status.SINGULAR
    aux[A_MODE] = natural
    aux[A_GMODE] = g_mode
    if full:
        if int(lp[LP_FLAGS]) & LF_TRACKS_COP:  # (22)'s denominator, guarded where the CoP is held at l^d
            n2 = 0.0
            p2 = 0.0
            for k in range(5):
                c = w[W_N + k] + l_d * w[W_N + 5 + k]
                n2 += c * c
                p2 += w[W_QD + PT_D1 + k] * w[W_QD + PT_D1 + k]
            nrm = np.sqrt(n2 * p2)
            aux[A_SING] = abs(d0 + l_d * dl) / nrm if nrm > 0.0 else 0.0
        else:
            aux[A_SING] = 1.0
        rz_plan = el + dl * sdd
        aux[A_LPLAN] = -(e0 + d0 * sdd) / rz_plan if rz_plan != 0.0 else 0.0
    for i in range(5):
        w[W_DDQ + i] = w[W_QD + PT_D1 + i] * sdd + w[W_V + i]
    # (23) with the controller's model
    for i in range(5):
        acc = w[W_C + TB_H + i]
        for k in range(5):
            acc += w[W_C + TB_M + 5 * i + k] * w[W_DDQ + k]
        aux[A_TQ + i] = acc
    aux[A_TQ + 4] += ctrl[K_ANKLE_BIAS]
    # the actuators' limits: the plant receives the saturated torques (none with K_TQ_LIMIT = inf)
    sat = saturate_torques(aux, ctrl[K_TQ_LIMIT])
    # the plant, with a finite push's force (copwalk.core.push_force) that the controller does not know
    fx = ctrl[K_PUSH_FX]
    fz = ctrl[K_PUSH_FZ]
    pushed = fx != 0.0 or fz != 0.0
    if ctrl[K_NOMINAL] == 1.0 and sat == 0 and not pushed:
        op = W_C
        for i in range(5):
            aux[A_DDQ + i] = w[W_DDQ + i]
    else:
        op = W_P
        model_terms(pp, x, X_Q, w, W_P)
        for i in range(5):
            w[W_B + i] = aux[A_TQ + i] - w[W_P + TB_H + i]
        if pushed:
            add_generalised_force(pp, w, W_P, int(ctrl[K_PUSH_POINT]), fx, fz, w, W_B)
        spd_solve_into(5, w, W_P + TB_M, w, W_B, aux, A_DDQ, w, W_L)
    aux[A_SDD] = sdd
    if full:
        mp = pp[P_MASS]
        jx = 0.0
        jz = 0.0
        for k in range(5):
            jx += w[op + TB_J + k] * aux[A_DDQ + k]
            jz += w[op + TB_J + 5 + k] * aux[A_DDQ + k]
        rx = mp * (jx + w[op + TB_QUAD]) - fx  # (8), less a push's force: the ground supplies the rest
        rz = mp * (jz + w[op + TB_QUAD + 1]) + mp * pp[P_G] - fz
        moment = aux[A_TQ + 4] + pp[P_HP] * rx  # -l R_z by the foot balance (9)
        tol = ctrl[K_COP_TOL]
        aux[A_RX] = rx
        aux[A_RZ] = rz
        aux[A_COP] = -moment / rz if rz != 0.0 else 0.0
        aux[A_HEEL] = (pp[P_LMIN] + tol) * rz - moment
        aux[A_TOE] = (pp[P_LMAX] + tol) * rz + moment
        aux[A_SWING] = w[W_C + TB_SWING]
        aux[A_ERR] = err
        sb = W_C + TB_SB  # the swing ankle's x, as TB_SWING its height (copwalk.core.biped.model_terms)
        xa = sole_x_of_sines(pc, w, sb)
        aux[A_SOLE_HEEL] = xa - pc[P_LMIN]
        aux[A_SOLE_TOE] = xa + pc[P_LMAX]
    power = 0.0
    for i in range(5):
        dx[X_Q + i] = x[X_DQ + i]
        dx[X_DQ + i] = aux[A_DDQ + i]
        power += aux[A_TQ + i] * x[X_DQ + i]
    aux[A_POWER] = power
    dx[X_S] = sd
    dx[X_SD] = sdd
    dx[X_W] = power
    return code


@kernel
def guards_into(x, aux, ctrl, g):
    """Guard values (``E_*``); an event is a crossing from > 0 to <= 0."""
    g[E_TOOK_OFF] = aux[A_RZ]
    g[E_HEEL] = aux[A_HEEL]
    g[E_TOE] = aux[A_TOE]
    g[E_FELL] = x[X_SD]
    g[E_SING] = aux[A_SING] - ctrl[K_SING_TOL]
    g[E_IMPACT] = aux[A_SWING] - ctrl[K_IMPACT_H]
    g[E_MISSED] = ctrl[K_MISSED_S] - x[X_S]
    g[E_MODE] = aux[A_GMODE]
    mu = ctrl[K_MU]
    # with no limit a constant, not inf * R_z: a NaN or -inf there would race the took-off guard
    g[E_SLIP] = mu * aux[A_RZ] - abs(aux[A_RX]) if mu < np.inf else 1.0


@kernel
def _closed_loop(x, pc, pp, coeffs, cop, lp, ctrl, mode, law):
    dx = np.empty(N_X)
    aux = np.empty(N_AUX)
    w = np.zeros(W_SIZE)
    code = rhs(x, dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, RHS_FULL, mode, law)
    return dx, aux, code


def closed_loop(x, pc, pp, coeffs, cop, lp, ctrl, mode):
    """(dx/dt, aux, code) at one state in law 2's branch ``mode``, allocating: for Python callers and
    the SciPy cross-check."""
    return _closed_loop(x, pc, pp, coeffs, cop, lp, ctrl, mode, tag_of(lp))


@kernel
def guards(x, aux, ctrl):
    """Guard values at a state and its aux (see :func:`closed_loop`)."""
    g = np.empty(N_EV)
    guards_into(x, aux, ctrl, g)
    return g
