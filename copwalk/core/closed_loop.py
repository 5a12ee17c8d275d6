"""Right-hand side of the full-order closed loop (paper Sects. 3.2, 4), and its guards.

State ``x`` (``N_X`` = 13, offsets ``X_*``): q (5), dq (5), s, sdot and W, the work of the torques
since the step began (an extra state so that the energy balance can be checked).

At every evaluation, with the controller's model ``pc`` and the plant ``pp``:

* reference q^d(s), q'(s), q''(s); tracking error e = q - q^d, de = dq - q' sdot;
* finite-time term (Bhat and Bernstein) psi = -sig(eps de, nu) - sig(phi, nu / (2 - nu)),
  phi = e + sig(eps de, 2 - nu) / (2 - nu), so that d2e/dt2 = psi / eps^2 (eq. 18 applied to
  e = q - q^d: the printed e_q = q^d - q makes (18) destabilising). sig(x, a) = sign(x) |x|^a is
  regularised as x (x^2 + delta^2)^((a - 1) / 2), smooth and exact for |x| >> delta;
* v = q'' sdot^2 + psi / eps^2 (eq. 20); sddot from the law (:func:`copwalk.core.laws.law_sddot`,
  shared with the zero dynamics), with N0, Nl, h0, hl of eq. (11) of the controller's model at the
  actual state;
* Gamma = M_c (q' sddot + v) + h_c (eq. 23); the plant's ddq = M_p^-1 (Gamma - h_p) (eq. 2), its
  reaction R (eqs. 7-8) and its CoP l = -(Gamma_5 + h_p R_x) / R_z from the foot balance (9).

Guards (``E_*``; each crosses from positive to non-positive, SciPy's ``direction = -1``):
R_z (took off), R_z (l + l_min + tol) and R_z (l_max + tol - l) (CoP outside; multiplied by R_z so
they stay smooth as R_z -> 0), sdot (fell back), |D| / (|N0 + l Nl| |q'|) - sing_tol (law 1 singular
denominator of (22)), swing-foot height minus the impact height (armed once the foot has been above
it; before s = scuff_s it is a scuff, else the impact), s_missed - s (guard missed) and law 2's switch
value (:func:`copwalk.core.laws.law2_switch`: the branch of (31) in use stops being the natural one;
not the end of a step but a switch of branch, located like the others so that no integrator step
straddles the kink).

Everything here works on flat arrays; offsets are the module constants; nothing allocates in the
right-hand side (a workspace ``w`` of ``W_SIZE`` floats is passed down).

:func:`rhs_jacobian`, called right after :func:`rhs` at the same state, differentiates it exactly
(d ddq and d sddot with respect to q, dq, s, sdot) from what rhs left in ``w`` (``W_PHI``, ``W_SIG``,
``W_LAW``, the model blocks, the path point, v, the plant's Cholesky factor) and in ``aux``; the model
terms' derivatives are in :mod:`copwalk.core.model_jacobian`; its scratch is ``w[W_JS:]``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from copwalk.core import status
from copwalk.core.biped import (P_G, P_HP, P_LMAX, P_LMIN, P_MASS, TB_H, TB_J, TB_M, TB_QUAD, TB_SIZE, TB_SWING,
                                cop_coefficients_into, link_rates_into, model_terms)
from copwalk.core.cop import cop_at
from copwalk.core.laws import (LAW_MONITOR, LAW_TRACK, LP_CODE, LP_KVS, MODE_FREE, MODE_HEEL, MODE_NATURAL, MODE_TOE,
                               law_sddot, target_speed)
from copwalk.core.linalg import spd_solve_into
from copwalk.core.model_jacobian import (CG_D0, CG_DL, CG_E0D, CG_E0Q, CG_ELD, CG_ELQ, CG_SIZE, cop_gradients_into,
                                         gamma_difference_b_into, t_congruence_into)
from copwalk.core.path import PT_D1, PT_D2, PT_D3, PT_Q, PT_SIZE, path_into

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
K_SIZE = K_ANKLE_BIAS + 1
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
N_AUX = 23

# ---- guards ----------------------------------------------------------------------------------------
E_TOOK_OFF = 0
E_HEEL = 1
E_TOE = 2
E_FELL = 3
E_SING = 4
E_IMPACT = 5
E_MISSED = 6
E_MODE = 7  # law 2 leaves the branch of (31) in use: not an end of the step, a switch
N_EV = 8

# outcome of each guard
EVENT_CODE = np.array(
    [status.TOOK_OFF, status.COP_OUTSIDE, status.COP_OUTSIDE, status.FELL_BACK, status.SINGULAR,
     status.COMPLETED, status.GUARD_MISSED, status.COMPLETED],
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
JS_SIZE = JS_R + 60
W_SIZE = W_JS + JS_SIZE


def control_vector(epsilon, nu, delta, impact_height, scuff_s, missed_s, cop_tol, sing_tol, nominal,
                   max_steps, ankle_bias=0.0):
    """The control vector ``ctrl`` (offsets ``K_*``). Plain numpy, built once per problem. An ankle
    offset makes the plant differ from the controller's model (K_NOMINAL 0: the plant's own solve)."""
    c = np.zeros(K_SIZE)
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


@njit(cache=True)
def series(u, ctrl, off):
    """(1 + u)^c for 0 <= u < SERIES_U from its binomial series (coefficients ctrl[off:off + 7]),
    evaluated by Estrin's scheme (short dependency chains)."""
    u2 = u * u
    lo = (ctrl[off] + ctrl[off + 1] * u) + u2 * (ctrl[off + 2] + ctrl[off + 3] * u)
    hi = (ctrl[off + 4] + ctrl[off + 5] * u) + u2 * ctrl[off + 6]
    return 1.0 + u * (lo + (u2 * u2) * hi)


@njit(cache=True)
def sig(x, c, d2, dpow, ctrl, off):
    """sign(x) |x|^a regularised: x (x^2 + delta^2)^c with c = (a - 1) / 2, dpow = delta^(2c);
    for x^2 << delta^2 by the series of (1 + x^2 / delta^2)^c, exact to round-off and without pow()."""
    u = x * x / d2
    if u < SERIES_U:
        return x * dpow * series(u, ctrl, off)
    return x * (x * x + d2) ** c


# ---------------------------------------------------------------------------------------------------
# the closed loop

# The right-hand side allocates nothing, so it is compiled without numba's reference counting: with it,
# the array arguments cost an atomic increment and decrement each per call, a quarter of the time of
# a simulation (benchmarks/bench_simulate.py). ``_nrt`` is a numba compiler flag without public
# documentation; numba only validates options when it compiles, so the flag is used only where numba's
# CPU target declares it, and the ordinary (slower, same results) kernel is compiled otherwise.
# Fused multiply-adds (fastmath "contract" only: no reassociation, NaN and inf semantics kept) save
# another 7 %; they change results at the round-off level only.
def _has_nrt_option() -> bool:
    try:
        from numba.core.cpu import CPUTargetOptions
    except ImportError:  # pragma: no cover
        return False
    return hasattr(CPUTargetOptions, "_nrt")


if _has_nrt_option():
    _rhs_jit = njit(cache=True, _nrt=False, fastmath={"contract"})
    nrt_free_jit = njit(cache=True, _nrt=False)
else:  # pragma: no cover
    _rhs_jit = njit(cache=True, fastmath={"contract"})
    nrt_free_jit = njit(cache=True)


@_rhs_jit
def rhs(x, dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, full, mode):
    """dx/dt and the auxiliary outputs at state x with law 2 in branch ``mode`` of (31)
    (MODE_NATURAL: the branch the target falls in); returns a status code (SINGULAR on an exactly
    zero denominator, else COMPLETED). Non-finite values are left for the integrator to reject.

    With ``full`` false (the inner Runge-Kutta stages) only dx, A_DDQ, A_TQ, A_SDD and A_POWER are
    filled: the reaction, CoP, guards and error are skipped. Either way ``w`` is left as
    :func:`rhs_jacobian` reads it (with A_MODE, A_SDD and A_DDQ of ``aux``)."""
    s = x[X_S]
    sd = x[X_SD]
    path_into(coeffs, s, w, W_QD)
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
            psi = -sig_nu - sig_phi
            w[W_PHI + i] = phi
            w[W_SIG + i] = sig_b
            w[W_SIG + 5 + i] = sig_nu
            w[W_SIG + 10 + i] = sig_phi
            w[W_V + i] = w[W_QD + PT_D2 + i] * sd * sd + psi * inv_eps2  # (20)
    if not small:
        for i in range(5):
            z = w[W_Z + i]
            sig_b = sig(z, ctrl[K_C_B], d2, ctrl[K_P_B], ctrl, K_SER_B)
            phi = w[W_E + i] + sig_b * inv_2mnu
            sig_nu = sig(z, ctrl[K_C_NU], d2, ctrl[K_P_NU], ctrl, K_SER_NU)
            sig_phi = sig(phi, ctrl[K_C_PHI], d2, ctrl[K_P_PHI], ctrl, K_SER_PHI)
            psi = -sig_nu - sig_phi
            w[W_PHI + i] = phi
            w[W_SIG + i] = sig_b
            w[W_SIG + 5 + i] = sig_nu
            w[W_SIG + 10 + i] = sig_phi
            w[W_V + i] = w[W_QD + PT_D2 + i] * sd * sd + psi * inv_eps2  # (20)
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
    law = int(lp[LP_CODE])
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
    sdd, ok, natural, g_mode = law_sddot(law, lp[LP_KVS], sc, dsc, sd, d0, dl, e0, el, l_d, pc[P_LMIN],
                                         pc[P_LMAX], mode)
    if not ok:
        code = status.SINGULAR
    aux[A_MODE] = natural
    aux[A_GMODE] = g_mode
    if full:
        if law == LAW_TRACK:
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
    # the plant
    if ctrl[K_NOMINAL] == 1.0:
        op = W_C
        for i in range(5):
            aux[A_DDQ + i] = w[W_DDQ + i]
    else:
        op = W_P
        model_terms(pp, x, X_Q, w, W_P)
        for i in range(5):
            w[W_B + i] = aux[A_TQ + i] - w[W_P + TB_H + i]
        spd_solve_into(5, w, W_P + TB_M, w, W_B, aux, A_DDQ, w, W_L)
    aux[A_SDD] = sdd
    if full:
        mp = pp[P_MASS]
        jx = 0.0
        jz = 0.0
        for k in range(5):
            jx += w[op + TB_J + k] * aux[A_DDQ + k]
            jz += w[op + TB_J + 5 + k] * aux[A_DDQ + k]
        rx = mp * (jx + w[op + TB_QUAD])  # (8)
        rz = mp * (jz + w[op + TB_QUAD + 1]) + mp * pp[P_G]
        moment = aux[A_TQ + 4] + pp[P_HP] * rx  # -l R_z by the foot balance (9)
        tol = ctrl[K_COP_TOL]
        aux[A_RX] = rx
        aux[A_RZ] = rz
        aux[A_COP] = -moment / rz if rz != 0.0 else 0.0
        aux[A_HEEL] = (pp[P_LMIN] + tol) * rz - moment
        aux[A_TOE] = (pp[P_LMAX] + tol) * rz + moment
        aux[A_SWING] = w[W_C + TB_SWING]
        aux[A_ERR] = err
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


# ---------------------------------------------------------------------------------------------------
# the Jacobian of the closed loop


@njit(cache=True, inline='always')
def dsig(x, sval, a, inv_d2, dpow):
    """d sig(x)/dx from sval = sig(x) = x (x^2 + delta^2)^c, c = (a - 1) / 2, without pow() or the
    series: sig' = (x^2 + delta^2)^c (1 + a u) / (1 + u) = sval (1 + a u) / (x (1 + u)), u = x^2 / delta^2
    (the derivative of whichever evaluation sig used, to round-off); delta^(a - 1) = dpow at u < 1e-17,
    where (1 + u)^c and (1 + a u) / (1 + u) are 1 to round-off (and x may be 0)."""
    u = x * x * inv_d2
    if u < 1e-17:
        return dpow
    return sval * (1.0 + a * u) / (x * (1.0 + u))


@njit(cache=True, inline='always')
def _ratio_gradient(w, g, lam, val, inv_den, out, oo):
    """Gradient of val = -(e0 + lam el) / (d0 + lam dl) for a constant lam, from the gradients of d0,
    dl, e0, el at w[g:g + 48] (rows of 12), into out[oo:oo + 12]."""
    for k in range(12):
        out[oo + k] = -(w[g + 24 + k] + lam * w[g + 36 + k] + val * (w[g + k] + lam * w[g + 12 + k])) * inv_den


@_rhs_jit
def rhs_jacobian(x, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads):
    """Exact Jacobian of the closed loop at x, to be called right after ``rhs(x, ..., w, full, mode)`` at
    the same x, ``mode`` and arrays (it reads what rhs left in ``w`` and ``aux``); returns a status code
    (SINGULAR on a zero denominator of the law, else COMPLETED).

    jac (6 x 12): rows 0-4 d ddq / d(q, dq, s, sdot), row 5 d sddot / d(q, dq, s, sdot) (the other
    rows of the state's Jacobian are [0 I 0 0] and [0 0 0 1]; W is left out). grads (3 x 12): law 2's
    gradients of its target sddot^d (28), u1 and u2 (30), whatever the mode (zeros for law 1). The
    row of sddot is the formula of the branch in use: law 1's (22), law 2's target, u1 or u2 for
    MODE_FREE, MODE_HEEL, MODE_TOE, and for MODE_NATURAL the branch aux[A_MODE] reports.

    d ddq_cmd = q' d sddot + dv (+ q'' sddot ds); nominal plant: d ddq = d ddq_cmd; else
    d ddq = M_p^-1 (M_c d ddq_cmd + d(M_c) ddq_cmd + d h_c - d(M_p) ddq - d h_p), with the Cholesky
    factor of M_p that rhs left in w.
    """
    sd = x[X_SD]
    eps = ctrl[K_EPS]
    d2 = ctrl[K_DELTA] * ctrl[K_DELTA]
    inv_eps = 1.0 / eps
    inv_eps2 = inv_eps * inv_eps
    nu = ctrl[K_NU]
    inv_2mnu = 1.0 / (2.0 - nu)
    inv_d2 = 1.0 / d2
    a_b = 2.0 - nu  # the exponents of the three powers
    a_phi = nu * inv_2mnu
    js = W_JS
    # v of (20), joint by joint: psi_i depends on e_i and z_i = eps (dq_i - q'_i sdot) only
    for i in range(5):
        z = w[W_Z + i]
        dsb = dsig(z, w[W_SIG + i], a_b, inv_d2, ctrl[K_P_B])
        dsn = dsig(z, w[W_SIG + 5 + i], nu, inv_d2, ctrl[K_P_NU])
        dsp = dsig(w[W_PHI + i], w[W_SIG + 10 + i], a_phi, inv_d2, ctrl[K_P_PHI])
        pe = -dsp  # d psi / d e
        pz = -dsn - dsp * dsb * inv_2mnu  # d psi / d z
        q1 = w[W_QD + PT_D1 + i]
        q2 = w[W_QD + PT_D2 + i]
        w[js + JS_DVQ + i] = pe * inv_eps2
        w[js + JS_DVD + i] = pz * inv_eps
        w[js + JS_DVS + i] = w[W_QD + PT_D3 + i] * sd * sd - (pe * q1 + pz * eps * q2 * sd) * inv_eps2
        w[js + JS_DVSD + i] = 2.0 * q2 * sd - pz * q1 * inv_eps
    # gradients of d0 = N0 q', dl = Nl q', e0 = N0 v + h0, el = Nl v + hl (rows of 12)
    cop_gradients_into(pc, w, W_C, w, W_QD + PT_D1, w, W_V, w, js + JS_CG, w, js + JS_TMP)
    g = js + JS_G
    cg = js + JS_CG
    n0q2 = 0.0
    nlq2 = 0.0
    e0s = 0.0
    e0sd = 0.0
    els = 0.0
    elsd = 0.0
    for k in range(5):
        n0 = w[W_N + k]
        nl = w[W_N + 5 + k]
        q2 = w[W_QD + PT_D2 + k]
        dvq = w[js + JS_DVQ + k]
        dvd = w[js + JS_DVD + k]
        w[g + k] = w[cg + CG_D0 + k]
        w[g + 5 + k] = 0.0
        w[g + 12 + k] = w[cg + CG_DL + k]
        w[g + 17 + k] = 0.0
        w[g + 24 + k] = w[cg + CG_E0Q + k] + n0 * dvq
        w[g + 29 + k] = w[cg + CG_E0D + k] + n0 * dvd
        w[g + 36 + k] = w[cg + CG_ELQ + k] + nl * dvq
        w[g + 41 + k] = w[cg + CG_ELD + k] + nl * dvd
        n0q2 += n0 * q2
        nlq2 += nl * q2
        e0s += n0 * w[js + JS_DVS + k]
        e0sd += n0 * w[js + JS_DVSD + k]
        els += nl * w[js + JS_DVS + k]
        elsd += nl * w[js + JS_DVSD + k]
    w[g + 10] = n0q2
    w[g + 11] = 0.0
    w[g + 22] = nlq2
    w[g + 23] = 0.0
    w[g + 34] = e0s
    w[g + 35] = e0sd
    w[g + 46] = els
    w[g + 47] = elsd
    # the law
    code = status.COMPLETED
    law = int(lp[LP_CODE])
    d0 = w[W_LAW + LW_D0]
    dl = w[W_LAW + LW_DL]
    e0 = w[W_LAW + LW_E0]
    el = w[W_LAW + LW_EL]
    gs = js + JS_SDD
    gr = js + JS_GR
    for k in range(36):
        w[gr + k] = 0.0
    for k in range(12):
        w[gs + k] = 0.0
    if law == LAW_TRACK:  # (22) with l = l^d(s)
        lam = w[W_LAW + LW_LD]
        den = d0 + lam * dl
        if den == 0.0:
            code = status.SINGULAR
        else:
            val = -(e0 + lam * el) / den
            _ratio_gradient(w, g, lam, val, 1.0 / den, w, gs)
            w[gs + 10] -= (el + val * dl) * w[W_LAW + LW_DLD] / den
    elif law == LAW_MONITOR:
        kvs = lp[LP_KVS]
        dsc = w[W_LAW + LW_DSC]
        w[gr + 10] = w[W_LAW + LW_D2SC] * sd + kvs * dsc  # (28)
        w[gr + 11] = dsc - kvs
        lmin = pc[P_LMIN]
        lmax = pc[P_LMAX]
        den1 = d0 - lmin * dl
        den2 = d0 + lmax * dl
        if den1 == 0.0 or den2 == 0.0:
            code = status.SINGULAR
        else:  # (30)
            _ratio_gradient(w, g, -lmin, -(e0 - lmin * el) / den1, 1.0 / den1, w, gr + 12)
            _ratio_gradient(w, g, lmax, -(e0 + lmax * el) / den2, 1.0 / den2, w, gr + 24)
        m = int(aux[A_MODE]) if mode == MODE_NATURAL else mode
        if m == MODE_HEEL or m == MODE_TOE or m == MODE_FREE:
            for k in range(12):
                w[gs + k] = w[gr + 12 * m + k]
    else:
        code = status.SINGULAR
    for row in range(3):
        for k in range(12):
            grads[row, k] = w[gr + 12 * row + k]
    sdd = aux[A_SDD]
    for k in range(12):
        jac[5, k] = w[gs + k]
    if ctrl[K_NOMINAL] == 1.0:  # ddq = the commanded q' sddot + v
        for i in range(5):
            q1 = w[W_QD + PT_D1 + i]
            for k in range(12):
                jac[i, k] = q1 * w[gs + k]
            jac[i, i] += w[js + JS_DVQ + i]
            jac[i, 5 + i] += w[js + JS_DVD + i]
            jac[i, 10] += w[js + JS_DVS + i] + w[W_QD + PT_D2 + i] * sdd
            jac[i, 11] += w[js + JS_DVSD + i]
        return code
    # the plant: M_p d ddq = M_c d ddq_cmd + d(M_c ddq_cmd + h_c - M_p ddq - h_p)
    ub = js + JS_UB
    link_rates_into(w, W_DDQ, w, ub)
    link_rates_into(aux, A_DDQ, w, ub + 5)
    gamma_difference_b_into(pc, w, W_C, ub, pp, W_P, ub + 5, w, js + JS_XQ, w, js + JS_XD)
    r = js + JS_R
    t_congruence_into(w, js + JS_XQ, w, js + JS_TMP, w, r, 12)
    t_congruence_into(w, js + JS_XD, w, js + JS_TMP, w, r + 5, 12)
    # M_c d ddq_cmd = (M_c q') (d sddot)^T + M_c (the sparse part of dv, and q'' sddot ds)
    mc = W_C + TB_M
    for i in range(5):
        mq = 0.0
        ms = 0.0
        msd = 0.0
        for k in range(5):
            mik = w[mc + 5 * i + k]
            mq += mik * w[W_QD + PT_D1 + k]
            ms += mik * (w[js + JS_DVS + k] + w[W_QD + PT_D2 + k] * sdd)
            msd += mik * w[js + JS_DVSD + k]
            w[r + 12 * i + k] += mik * w[js + JS_DVQ + k]
            w[r + 12 * i + 5 + k] += mik * w[js + JS_DVD + k]
        w[r + 12 * i + 10] = ms
        w[r + 12 * i + 11] = msd
        for j in range(12):
            w[r + 12 * i + j] += mq * w[gs + j]
    # M_p = L L^T (the factor rhs left at W_L), column by column in registers
    lo = W_L
    i0 = 1.0 / w[lo]
    i1 = 1.0 / w[lo + 6]
    i2 = 1.0 / w[lo + 12]
    i3 = 1.0 / w[lo + 18]
    i4 = 1.0 / w[lo + 24]
    l10 = w[lo + 5]
    l20 = w[lo + 10]
    l21 = w[lo + 11]
    l30 = w[lo + 15]
    l31 = w[lo + 16]
    l32 = w[lo + 17]
    l40 = w[lo + 20]
    l41 = w[lo + 21]
    l42 = w[lo + 22]
    l43 = w[lo + 23]
    for j in range(12):
        y0 = w[r + j] * i0
        y1 = (w[r + 12 + j] - l10 * y0) * i1
        y2 = (w[r + 24 + j] - l20 * y0 - l21 * y1) * i2
        y3 = (w[r + 36 + j] - l30 * y0 - l31 * y1 - l32 * y2) * i3
        y4 = (w[r + 48 + j] - l40 * y0 - l41 * y1 - l42 * y2 - l43 * y3) * i4
        y4 = y4 * i4
        y3 = (y3 - l43 * y4) * i3
        y2 = (y2 - l32 * y3 - l42 * y4) * i2
        y1 = (y1 - l21 * y2 - l31 * y3 - l41 * y4) * i1
        jac[0, j] = (y0 - l10 * y1 - l20 * y2 - l30 * y3 - l40 * y4) * i0
        jac[1, j] = y1
        jac[2, j] = y2
        jac[3, j] = y3
        jac[4, j] = y4
    return code


@njit(cache=True)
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


@njit(cache=True)
def closed_loop(x, pc, pp, coeffs, cop, lp, ctrl, mode):
    """(dx/dt, aux, code) at one state in law 2's branch ``mode``, allocating: for Python callers and
    the SciPy cross-check."""
    dx = np.empty(N_X)
    aux = np.empty(N_AUX)
    w = np.zeros(W_SIZE)
    code = rhs(x, dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, True, mode)
    return dx, aux, code


@njit(cache=True)
def closed_loop_jacobian(x, pc, pp, coeffs, cop, lp, ctrl, mode):
    """(jac (6, 12), grads (3, 12), code) of :func:`rhs_jacobian` at one state, allocating: for tests
    and Python callers."""
    dx = np.empty(N_X)
    aux = np.empty(N_AUX)
    w = np.zeros(W_SIZE)
    jac = np.empty((6, 12))
    grads = np.empty((3, 12))
    code = rhs(x, dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, True, mode)
    c2 = rhs_jacobian(x, aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads)
    return jac, grads, code if code != status.COMPLETED else c2


@njit(cache=True)
def guards(x, aux, ctrl):
    """Guard values at a state and its aux (see :func:`closed_loop`)."""
    g = np.empty(N_EV)
    guards_into(x, aux, ctrl, g)
    return g
