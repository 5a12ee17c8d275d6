"""Full-order closed loop (paper Sects. 3.2, 4) integrated as a hybrid system: DOPRI5 with events.

State ``x`` (``N_X`` = 13, offsets ``X_*``): q (5), dq (5), s, sdot and W, the work of the torques
since the step began (an extra state so that the energy balance can be checked).

Right-hand side (:func:`_closed_loop`), with the controller's model ``pc`` and the plant ``pp``:

* reference q^d(s), q'(s), q''(s); tracking error e = q - q^d, de = dq - q' sdot;
* finite-time term (Bhat and Bernstein) psi = -sig(eps de, nu) - sig(phi, nu / (2 - nu)),
  phi = e + sig(eps de, 2 - nu) / (2 - nu), so that d2e/dt2 = psi / eps^2 (eq. 18 applied to
  e = q - q^d: the printed e_q = q^d - q makes (18) destabilising). sig(x, a) = sign(x) |x|^a is
  regularised as x (x^2 + delta^2)^((a - 1) / 2), smooth and exact for |x| >> delta;
* v = q'' sdot^2 + psi / eps^2 (eq. 20); sddot from (22) (law 1, l = l^d(s)) or (29)-(31) (law 2,
  via :func:`copwalk.core.zero_dynamics.law2_projection`), with N0, Nl, h0, hl of eq. (11) of the
  controller's model at the actual state;
* Gamma = M_c (q' sddot + v) + h_c (eq. 23); the plant's ddq = M_p^-1 (Gamma - h_p) (eq. 2), its
  reaction R (eqs. 7-8) and its CoP l = -(Gamma_5 + h_p R_x) / R_z from the foot balance (9).

Guards (``E_*``; each crosses from positive to non-positive, SciPy's ``direction = -1``):
R_z (took off), R_z (l + l_min + tol) and R_z (l_max + tol - l) (CoP outside; multiplied by R_z so
they stay smooth as R_z -> 0), sdot (fell back), |D| / (|N0 + l Nl| |q'|) - sing_tol (law 1 singular
denominator of (22)), swing-foot height minus the impact height (armed once the foot has been above
it; before s = scuff_s it is a scuff, else the impact) and s_missed - s (guard missed). A guard
already violated when a step starts ends the run there. The integrator is SciPy's RK45
(Dormand-Prince 5(4), same tableau, error norm and step-size control); a sign change is bracketed on
an accepted step and its root located on that step's quartic dense output by the Illinois method;
the earliest root wins (ties to the lower guard index).

At an impact the plant's impact map (12) is applied, s restarts at 0 and sdot at the least-squares
projection of the relabelled dq+ onto q'(0): with perfect tracking dq+ = q'(0) sdot_k(1) / alpha
exactly (eq. 15), so the projection is sdot_k(1) / alpha.

Everything here works on flat float64 arrays; offsets are the module constants; no allocation in the
right-hand side (a workspace ``w`` of ``W_SIZE`` floats is passed down).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from copwalk.core import biped
from copwalk.core import status
from copwalk.core.zero_dynamics import law2_projection

# ---- state -------------------------------------------------------------------------------------
X_Q = 0
X_DQ = 5
X_S = 10
X_SD = 11
X_W = 12
N_X = 13

# ---- control vector (built by control_vector) ----------------------------------------------------
K_LAW = 0  # 1: CoP tracked (22); 2: CoP monitored (29)-(31)
K_EPS = 1  # epsilon of (18), s
K_NU = 2  # nu of (19)
K_DELTA = 3  # regularisation of sign(x)|x|^a, rad
K_KVS = 4  # K_vs of (28)
K_IMPACT_H = 5  # swing-foot height of the impact surface, m
K_SCUFF_S = 6  # a touch-down before this s is a scuff
K_MISSED_S = 7  # s beyond which the impact is declared missed
K_COP_TOL = 8  # CoP may exceed the foot by this much before COP_OUTSIDE, m
K_SING_TOL = 9  # relative denominator of (22) below which the run is SINGULAR
K_COP_KIND = 10  # l^d(s): 0 linear interpolation of (cop_s, cop_l); 1 piecewise constant
K_NOMINAL = 11  # 1 if the plant vector equals the controller's (skips the plant's solve)
K_MAX_STEPS = 12  # integrator steps (accepted + rejected) before NOT_FINITE
K_C_NU = 13  # (nu - 1) / 2
K_P_NU = 14  # delta^(nu - 1)
K_C_PHI = 15  # (a - 1) / 2, a = nu / (2 - nu)
K_P_PHI = 16  # delta^(a - 1)
K_C_B = 17  # (1 - nu) / 2  (exponent 2 - nu)
K_P_B = 18  # delta^(1 - nu)
K_SER_NU = 19  # binomial coefficients C(c, k), k = 1..N_SERIES, of (1 + u)^c for c = K_C_NU ...
K_SER_PHI = 19 + 7  # ... for c = K_C_PHI
K_SER_B = 19 + 14  # ... for c = K_C_B
N_SERIES = 7
SERIES_U = 1e-2  # (1 + u)^c by its series for u = x^2 / delta^2 below this (remainder < 1e-16)
K_SIZE = 19 + 21

# ---- auxiliary outputs of the right-hand side ------------------------------------------------------
A_DDQ = 0  # plant ddq (5)
A_TQ = 5  # torques Gamma (5), N m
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
N_AUX = 21

# ---- guards ----------------------------------------------------------------------------------------
E_TOOK_OFF = 0
E_HEEL = 1
E_TOE = 2
E_FELL = 3
E_SING = 4
E_IMPACT = 5
E_MISSED = 6
N_EV = 7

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

# ---- recorded time series --------------------------------------------------------------------------
R_T = 0
R_Q = 1
R_DQ = 6
R_DDQ = 11
R_TQ = 16
R_COP = 21
R_RX = 22
R_RZ = 23
R_S = 24
R_SD = 25
R_SDD = 26
R_STEP = 27
R_W = 28
N_R = 29

# ---- workspace -------------------------------------------------------------------------------------
TB_M = 0  # one block of model terms: M (25), h (5), f (2), df/dq (10), quad (2), swing height
TB_H = 25
TB_F = 30
TB_J = 32
TB_QUAD = 42
TB_SWING = 44
TB_SB = 45  # scratch: sin b, cos b, db, Mb, Mb T, hb, jb
TB_CB = 50
TB_DB = 55
TB_MB = 60
TB_A = 85
TB_HB = 110
TB_JB = 115
TB_SIZE = 125
W_C = 0  # controller's terms
W_P = TB_SIZE  # plant's terms
W_QD = 2 * TB_SIZE  # q^d, q', q'' (5 each)
W_QD1 = W_QD + 5
W_QD2 = W_QD + 10
W_V = W_QD + 15  # v of (20)
W_DDQ = W_QD + 20  # commanded ddq
W_L = W_QD + 25  # Cholesky factor (25)
W_Y = W_QD + 50  # (5)
W_B = W_QD + 55  # (5)
W_E = W_QD + 60  # tracking errors e (5) and eps de (5)
W_Z = W_QD + 65
W_SIZE = W_QD + 70

# ---- Dormand-Prince 5(4): scipy.integrate.RK45's tableau -------------------------------------------
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
)
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array(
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
ROOT_XTOL = 1e-12  # event root tolerance, in fractions of the accepted step
ROOT_MAXITER = 200
TIE = 1e-10  # roots closer than this (fraction of the step) are simultaneous: lower guard index wins
_EPS = 2.220446049250313e-16

# outcome of each guard
_EVENT_CODE = np.array(
    [status.TOOK_OFF, status.COP_OUTSIDE, status.COP_OUTSIDE, status.FELL_BACK, status.SINGULAR,
     status.COMPLETED, status.GUARD_MISSED],
    dtype=np.int64,
)


def control_vector(law, epsilon, nu, kvs, impact_height, delta=1e-6, scuff_s=0.9, missed_s=1.2,
                   cop_tol=1e-6, sing_tol=1e-6, cop_kind=0, nominal=False, max_steps=5_000_000):
    """The control vector ``ctrl`` (offsets ``K_*``). Plain numpy, called once per run."""
    c = np.zeros(K_SIZE)
    a = nu / (2.0 - nu)
    c[K_LAW] = law
    c[K_EPS] = epsilon
    c[K_NU] = nu
    c[K_DELTA] = delta
    c[K_KVS] = kvs
    c[K_IMPACT_H] = impact_height
    c[K_SCUFF_S] = scuff_s
    c[K_MISSED_S] = missed_s
    c[K_COP_TOL] = cop_tol
    c[K_SING_TOL] = sing_tol
    c[K_COP_KIND] = cop_kind
    c[K_NOMINAL] = 1.0 if nominal else 0.0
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
# model terms without allocation


@njit(cache=True)
def _model_terms(p, x, w, o):
    """M, h, f, df/dq, dq^T d2f dq and the swing-foot height at q = x[X_Q:], dq = x[X_DQ:] into
    ``w[o:o + TB_SIZE]``.

    The allocation-free twin of :func:`copwalk.core.biped.dynamics_terms` (same formulas, T applied
    through its column sums instead of two BLAS products); tests pin the two to round-off.
    """
    sb = o + TB_SB
    cb = o + TB_CB
    db = o + TB_DB
    mb = o + TB_MB
    am = o + TB_A
    hb = o + TB_HB
    jb = o + TB_JB
    b0 = x[X_Q + 4]
    b1 = b0 - x[X_Q]
    b2 = b1 - x[X_Q + 1] + np.pi
    b3 = b2 + x[X_Q + 3]
    b4 = b3 + x[X_Q + 2]
    w[sb + 0] = np.sin(b0)
    w[sb + 1] = np.sin(b1)
    w[sb + 2] = np.sin(b2)
    w[sb + 3] = np.sin(b3)
    w[sb + 4] = np.sin(b4)
    w[cb + 0] = np.cos(b0)
    w[cb + 1] = np.cos(b1)
    w[cb + 2] = np.cos(b2)
    w[cb + 3] = np.cos(b3)
    w[cb + 4] = np.cos(b4)
    w[db + 0] = x[X_DQ + 4]
    w[db + 1] = x[X_DQ + 4] - x[X_DQ]
    w[db + 2] = w[db + 1] - x[X_DQ + 1]
    w[db + 3] = w[db + 2] + x[X_DQ + 3]
    w[db + 4] = w[db + 3] + x[X_DQ + 2]
    g = p[biped.P_G]
    m = p[biped.P_MASS]
    px = 0.0
    pz = 0.0
    qx = 0.0
    qz = 0.0
    for j in range(5):
        w[hb + j] = 0.0
    for j in range(5):
        mu = p[biped.P_MU + j]
        sj = w[sb + j]
        cj = w[cb + j]
        dbj2 = w[db + j] * w[db + j]
        w[mb + 6 * j] = p[biped.P_C + 6 * j]  # cos(0) = 1, sin(0) = 0
        # C is symmetric: each pair j < k once (cos(bj - bk) symmetric, sin(bj - bk) antisymmetric)
        for k in range(j + 1, 5):
            cjk = p[biped.P_C + 5 * j + k]
            sk = w[sb + k]
            ck = w[cb + k]
            m_jk = cjk * (cj * ck + sj * sk)
            w[mb + 5 * j + k] = m_jk
            w[mb + 5 * k + j] = m_jk
            t_jk = cjk * (sj * ck - cj * sk)
            w[hb + j] += t_jk * w[db + k] * w[db + k]
            w[hb + k] -= t_jk * dbj2
        w[hb + j] -= g * mu * sj
        px += mu * sj
        pz += mu * cj
        w[jb + j] = mu * cj
        w[jb + 5 + j] = -mu * sj
        qx -= mu * sj * dbj2
        qz -= mu * cj * dbj2
    # A = Mb T: row i of A is T^T (row i of Mb)
    for i in range(5):
        r = mb + 5 * i
        a = am + 5 * i
        w[a + 4] = w[r] + w[r + 1] + w[r + 2] + w[r + 3] + w[r + 4]
        w[a + 3] = w[r + 3] + w[r + 4]
        w[a + 2] = w[r + 4]
        w[a + 1] = -(w[r + 2] + w[r + 3] + w[r + 4])
        w[a + 0] = w[a + 1] - w[r + 1]
    # M = T^T A: column k of M is T^T (column k of A)
    om = o + TB_M
    for k in range(5):
        c0 = w[am + k]
        c1 = w[am + 5 + k]
        c2 = w[am + 10 + k]
        c3 = w[am + 15 + k]
        c4 = w[am + 20 + k]
        w[om + 20 + k] = c0 + c1 + c2 + c3 + c4
        w[om + 15 + k] = c3 + c4
        w[om + 10 + k] = c4
        w[om + 5 + k] = -(c2 + c3 + c4)
        w[om + k] = w[om + 5 + k] - c1
    rotor = p[biped.P_ROTOR]
    for i in range(4):
        w[om + 6 * i] += rotor
    oh = o + TB_H
    w[oh + 0] = -(w[hb + 1] + w[hb + 2] + w[hb + 3] + w[hb + 4])
    w[oh + 1] = -(w[hb + 2] + w[hb + 3] + w[hb + 4])
    w[oh + 2] = w[hb + 4]
    w[oh + 3] = w[hb + 3] + w[hb + 4]
    w[oh + 4] = w[hb + 0] + w[hb + 1] + w[hb + 2] + w[hb + 3] + w[hb + 4]
    inv_m = 1.0 / m
    w[o + TB_F] = px * inv_m
    w[o + TB_F + 1] = pz * inv_m
    for r in range(2):
        s = jb + 5 * r
        d = o + TB_J + 5 * r
        w[d + 4] = (w[s] + w[s + 1] + w[s + 2] + w[s + 3] + w[s + 4]) * inv_m
        w[d + 3] = (w[s + 3] + w[s + 4]) * inv_m
        w[d + 2] = w[s + 4] * inv_m
        w[d + 1] = -(w[s + 2] + w[s + 3] + w[s + 4]) * inv_m
        w[d + 0] = w[d + 1] - w[s + 1] * inv_m
    w[o + TB_QUAD] = qx * inv_m
    w[o + TB_QUAD + 1] = qz * inv_m
    L = biped.P_LEN
    w[o + TB_SWING] = (p[L] * w[cb] + p[L + 1] * w[cb + 1] + p[L + 3] * w[cb + 3] + p[L + 4] * w[cb + 4])


@njit(cache=True)
def _cholesky_solve(w, om, rhs, out, out_off):
    """Solve M x = w[rhs:rhs+5] for the SPD M at w[om:om+25]; x into out[out_off:out_off+5]."""
    lo = W_L
    yo = W_Y
    for i in range(5):
        for j in range(i + 1):
            acc = w[om + 5 * i + j]
            for k in range(j):
                acc -= w[lo + 5 * i + k] * w[lo + 5 * j + k]
            if i == j:
                w[lo + 6 * i] = np.sqrt(acc) if acc > 0.0 else np.nan
            else:
                w[lo + 5 * i + j] = acc / w[lo + 6 * j]
    for i in range(5):
        acc = w[rhs + i]
        for k in range(i):
            acc -= w[lo + 5 * i + k] * w[yo + k]
        w[yo + i] = acc / w[lo + 6 * i]
    for i in range(4, -1, -1):
        acc = w[yo + i]
        for k in range(i + 1, 5):
            acc -= w[lo + 5 * k + i] * out[out_off + k]
        out[out_off + i] = acc / w[lo + 6 * i]


@njit(cache=True)
def _path(coeffs, s, w):
    """q^d(s), q'(s), q''(s) into the workspace (Horner, as copwalk.core.path.path_point)."""
    n = coeffs.shape[1]
    for i in range(5):
        a = 0.0
        da = 0.0
        dda = 0.0
        for k in range(n - 1, -1, -1):
            dda = dda * s + 2.0 * da
            da = da * s + a
            a = a * s + coeffs[i, k]
        w[W_QD + i] = a
        w[W_QD1 + i] = da
        w[W_QD2 + i] = dda


@njit(cache=True)
def _series(u, ctrl, off):
    """(1 + u)^c for 0 <= u < SERIES_U from its binomial series (coefficients ctrl[off:off + 7]),
    evaluated by Estrin's scheme (short dependency chains)."""
    u2 = u * u
    lo = (ctrl[off] + ctrl[off + 1] * u) + u2 * (ctrl[off + 2] + ctrl[off + 3] * u)
    hi = (ctrl[off + 4] + ctrl[off + 5] * u) + u2 * ctrl[off + 6]
    return 1.0 + u * (lo + (u2 * u2) * hi)


@njit(cache=True)
def _sig(x, c, d2, dpow, ctrl, off):
    """sign(x) |x|^a regularised: x (x^2 + delta^2)^c with c = (a - 1) / 2, dpow = delta^(2c);
    for x^2 << delta^2 by the series of (1 + x^2 / delta^2)^c, exact to round-off and without pow()."""
    u = x * x / d2
    if u < SERIES_U:
        return x * dpow * _series(u, ctrl, off)
    return x * (x * x + d2) ** c


@njit(cache=True)
def cop_desired(s, kind, cop_s, cop_l):
    """l^d(s): linear interpolation of (cop_s, cop_l), clamped, or piecewise constant (kind 1) with
    interior breakpoints cop_s and len(cop_s) + 1 values (the value right of a breakpoint at it)."""
    n = cop_s.shape[0]
    if kind == 1:
        idx = 0
        while idx < n and cop_s[idx] <= s:
            idx += 1
        return cop_l[idx]
    if s <= cop_s[0]:
        return cop_l[0]
    if s >= cop_s[n - 1]:
        return cop_l[n - 1]
    i = 0
    while cop_s[i + 1] < s:
        i += 1
    u = (s - cop_s[i]) / (cop_s[i + 1] - cop_s[i])
    return cop_l[i] + u * (cop_l[i + 1] - cop_l[i])


@njit(cache=True)
def target_speed(s, tgt_s, tgt_v, tgt_d):
    """Law 2's sdot_c(s) and d sdot_c / ds: cubic Hermite through the tabulated values and slopes,
    linear extrapolation outside the table."""
    n = tgt_s.shape[0]
    if n == 0:
        return 0.0, 0.0
    if s <= tgt_s[0]:
        return tgt_v[0] + tgt_d[0] * (s - tgt_s[0]), tgt_d[0]
    if s >= tgt_s[n - 1]:
        return tgt_v[n - 1] + tgt_d[n - 1] * (s - tgt_s[n - 1]), tgt_d[n - 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tgt_s[mid] <= s:
            lo = mid
        else:
            hi = mid
    h = tgt_s[hi] - tgt_s[lo]
    t = (s - tgt_s[lo]) / h
    t2 = t * t
    t3 = t2 * t
    v0 = tgt_v[lo]
    v1 = tgt_v[hi]
    m0 = h * tgt_d[lo]
    m1 = h * tgt_d[hi]
    val = (2 * t3 - 3 * t2 + 1) * v0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * v1 + (t3 - t2) * m1
    der = ((6 * t2 - 6 * t) * v0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * v1 + (3 * t2 - 2 * t) * m1) / h
    return val, der


# ---------------------------------------------------------------------------------------------------
# the closed loop

# The right-hand side allocates nothing, so it is compiled without numba's reference counting: with it,
# the 13 array arguments cost an atomic increment and decrement each per call, a quarter of the time of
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
else:  # pragma: no cover
    _rhs_jit = njit(cache=True, fastmath={"contract"})


@_rhs_jit
def _closed_loop(x, dx, aux, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v, tgt_d, w, full):
    """dx/dt and the auxiliary outputs at state x; returns a status code (SINGULAR on an exactly
    zero denominator, else COMPLETED). Non-finite values are left for the integrator to reject.

    With ``full`` false (the inner Runge-Kutta stages) only dx, A_DDQ, A_TQ, A_SDD and A_POWER are
    filled: the reaction, CoP, guards and error are skipped."""
    s = x[X_S]
    sd = x[X_SD]
    _path(coeffs, s, w)
    _model_terms(pc, x, w, W_C)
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
        e = x[X_Q + i] - w[W_QD + i]
        z = eps * (x[X_DQ + i] - w[W_QD1 + i] * sd)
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
            phi = w[W_E + i] + z * ctrl[K_P_B] * _series(uz, ctrl, K_SER_B) * inv_2mnu
            uphi = phi * phi * inv_d2
            small = small and uphi < SERIES_U
            psi = -z * ctrl[K_P_NU] * _series(uz, ctrl, K_SER_NU) - phi * ctrl[K_P_PHI] * _series(
                uphi, ctrl, K_SER_PHI)
            w[W_V + i] = w[W_QD2 + i] * sd * sd + psi * inv_eps2  # (20)
    if not small:
        for i in range(5):
            z = w[W_Z + i]
            phi = w[W_E + i] + _sig(z, ctrl[K_C_B], d2, ctrl[K_P_B], ctrl, K_SER_B) * inv_2mnu
            psi = (-_sig(z, ctrl[K_C_NU], d2, ctrl[K_P_NU], ctrl, K_SER_NU)
                   - _sig(phi, ctrl[K_C_PHI], d2, ctrl[K_P_PHI], ctrl, K_SER_PHI))
            w[W_V + i] = w[W_QD2 + i] * sd * sd + psi * inv_eps2  # (20)
    # eq. (11) with the controller's model at the actual state
    mc = pc[biped.P_MASS]
    hpc = pc[biped.P_HP]
    om = W_C + TB_M
    oj = W_C + TB_J
    d0 = 0.0
    dl = 0.0
    e0 = w[W_C + TB_H + 4] + mc * hpc * w[W_C + TB_QUAD]
    el = mc * w[W_C + TB_QUAD + 1] + mc * pc[biped.P_G]
    for k in range(5):
        n0 = w[om + 20 + k] + mc * hpc * w[oj + k]
        nl = mc * w[oj + 5 + k]
        d0 += n0 * w[W_QD1 + k]
        dl += nl * w[W_QD1 + k]
        e0 += n0 * w[W_V + k]
        el += nl * w[W_V + k]
    code = status.COMPLETED
    if ctrl[K_LAW] == 1.0:
        l_d = cop_desired(s, int(ctrl[K_COP_KIND]), cop_s, cop_l)
        den = d0 + l_d * dl  # denominator of (22)
        if den == 0.0:
            sdd = 0.0
            code = status.SINGULAR
        else:
            sdd = -(e0 + l_d * el) / den
        if full:
            n2 = 0.0
            p2 = 0.0
            for k in range(5):
                c = w[om + 20 + k] + mc * hpc * w[oj + k] + l_d * mc * w[oj + 5 + k]
                n2 += c * c
                p2 += w[W_QD1 + k] * w[W_QD1 + k]
            nrm = np.sqrt(n2 * p2)
            aux[A_SING] = abs(den) / nrm if nrm > 0.0 else 0.0
    else:
        l_min = pc[biped.P_LMIN]
        l_max = pc[biped.P_LMAX]
        den1 = d0 - l_min * dl
        den2 = d0 + l_max * dl
        if den1 == 0.0 or den2 == 0.0:
            sdd = 0.0
            code = status.SINGULAR
        else:
            u1 = -(e0 - l_min * el) / den1  # (30)
            u2 = -(e0 + l_max * el) / den2
            sc, dsc = target_speed(s, tgt_s, tgt_v, tgt_d)
            target = dsc * sd + ctrl[K_KVS] * (sc - sd)  # (28)
            sdd = law2_projection(target, u1, u2, den1 * den2 < 0.0)  # (31)
        aux[A_SING] = 1.0
    if full:
        rz_plan = el + dl * sdd
        aux[A_LPLAN] = -(e0 + d0 * sdd) / rz_plan if rz_plan != 0.0 else 0.0
    for i in range(5):
        w[W_DDQ + i] = w[W_QD1 + i] * sdd + w[W_V + i]
    # (23) with the controller's model
    for i in range(5):
        acc = w[W_C + TB_H + i]
        for k in range(5):
            acc += w[om + 5 * i + k] * w[W_DDQ + k]
        aux[A_TQ + i] = acc
    # the plant
    if ctrl[K_NOMINAL] == 1.0:
        op = W_C
        for i in range(5):
            aux[A_DDQ + i] = w[W_DDQ + i]
    else:
        op = W_P
        _model_terms(pp, x, w, W_P)
        for i in range(5):
            w[W_B + i] = aux[A_TQ + i] - w[W_P + TB_H + i]
        _cholesky_solve(w, W_P + TB_M, W_B, aux, A_DDQ)
    aux[A_SDD] = sdd
    if full:
        mp = pp[biped.P_MASS]
        jx = 0.0
        jz = 0.0
        for k in range(5):
            jx += w[op + TB_J + k] * aux[A_DDQ + k]
            jz += w[op + TB_J + 5 + k] * aux[A_DDQ + k]
        rx = mp * (jx + w[op + TB_QUAD])  # (8)
        rz = mp * (jz + w[op + TB_QUAD + 1]) + mp * pp[biped.P_G]
        moment = aux[A_TQ + 4] + pp[biped.P_HP] * rx  # -l R_z by the foot balance (9)
        tol = ctrl[K_COP_TOL]
        aux[A_RX] = rx
        aux[A_RZ] = rz
        aux[A_COP] = -moment / rz if rz != 0.0 else 0.0
        aux[A_HEEL] = (pp[biped.P_LMIN] + tol) * rz - moment
        aux[A_TOE] = (pp[biped.P_LMAX] + tol) * rz + moment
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


@njit(cache=True)
def _guards(x, aux, ctrl, g):
    """Guard values (``E_*``); an event is a crossing from > 0 to <= 0."""
    g[E_TOOK_OFF] = aux[A_RZ]
    g[E_HEEL] = aux[A_HEEL]
    g[E_TOE] = aux[A_TOE]
    g[E_FELL] = x[X_SD]
    g[E_SING] = aux[A_SING] - ctrl[K_SING_TOL]
    g[E_IMPACT] = aux[A_SWING] - ctrl[K_IMPACT_H]
    g[E_MISSED] = ctrl[K_MISSED_S] - x[X_S]


@njit(cache=True)
def closed_loop(x, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v, tgt_d):
    """(dx/dt, aux, code) at one state, allocating: for Python callers and the SciPy cross-check."""
    dx = np.empty(N_X)
    aux = np.empty(N_AUX)
    w = np.zeros(W_SIZE)
    code = _closed_loop(x, dx, aux, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v, tgt_d, w, True)
    return dx, aux, code


@njit(cache=True)
def guards(x, aux, ctrl):
    """Guard values at a state and its aux (see :func:`closed_loop`)."""
    g = np.empty(N_EV)
    _guards(x, aux, ctrl, g)
    return g


@njit(cache=True)
def impact_restart(pp, coeffs, x):
    """The plant's impact (12) at state x, relabelled, with s = 0 and sdot projected on q'(0).

    Returns (x+ (N_X,), impulse I_R2 (2,), velocity of the leaving ankle (2,), kinetic energy lost,
    swing-ankle position before the impact (2,) = the new stance ankle relative to the old).
    """
    q = x[X_Q : X_Q + 5].copy()
    dq = x[X_DQ : X_DQ + 5].copy()
    k_minus, _ = biped.mechanical_energy(pp, q, dq)
    q_plus, dq_plus, impulse, v_old = biped.impact_map(pp, q, dq)
    k_plus, _ = biped.mechanical_energy(pp, q_plus, dq_plus)
    ankle = biped.joint_positions(pp, q)[5].copy()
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
    return out, impulse, v_old, k_minus - k_plus, ankle


# ---------------------------------------------------------------------------------------------------
# integrator


@njit(cache=True)
def _rms_scaled(v, y, rtol, atol):
    acc = 0.0
    for i in range(v.shape[0]):
        sc = atol + abs(y[i]) * rtol
        r = v[i] / sc
        acc += r * r
    return np.sqrt(acc / v.shape[0])


@njit(cache=True)
def _dense(y_old, K, h, theta, out):
    """DOPRI5's quartic continuous extension (scipy's RK45 P) at t_old + theta h."""
    t1 = theta
    t2 = t1 * theta
    t3 = t2 * theta
    t4 = t3 * theta
    for n in range(out.shape[0]):
        acc = 0.0
        for i in range(7):
            acc += K[i, n] * (_P[i, 0] * t1 + _P[i, 1] * t2 + _P[i, 2] * t3 + _P[i, 3] * t4)
        out[n] = y_old[n] + h * acc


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
    """Append point n (column n of the (N_R, capacity) buffer); returns the possibly regrown buffer."""
    if n >= rec.shape[1]:
        bigger = np.empty((N_R, 2 * rec.shape[1] + 16))
        bigger[:, :n] = rec[:, :n]
        rec = bigger
    rec[R_T, n] = t
    for i in range(5):
        rec[R_Q + i, n] = x[X_Q + i]
        rec[R_DQ + i, n] = x[X_DQ + i]
        rec[R_DDQ + i, n] = aux[A_DDQ + i]
        rec[R_TQ + i, n] = aux[A_TQ + i]
    rec[R_COP, n] = aux[A_COP]
    rec[R_RX, n] = aux[A_RX]
    rec[R_RZ, n] = aux[A_RZ]
    rec[R_S, n] = x[X_S]
    rec[R_SD, n] = x[X_SD]
    rec[R_SDD, n] = aux[A_SDD]
    rec[R_STEP, n] = step
    rec[R_W, n] = x[X_W]
    return rec


@njit(cache=True)
def _energy(pp, x, ankle_z):
    """Mechanical energy with the potential measured from the ground (stance ankle at ankle_z)."""
    q = x[X_Q : X_Q + 5].copy()
    dq = x[X_DQ : X_DQ + 5].copy()
    k, u = biped.mechanical_energy(pp, q, dq)
    return k + u + pp[biped.P_MASS] * pp[biped.P_G] * ankle_z


@njit(cache=True)
def _finite(v):
    for i in range(v.shape[0]):
        if not np.isfinite(v[i]):
            return False
    return True


@njit(cache=True)
def simulate_steps(x0, t0, ankle0, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v, tgt_d,
                   n_steps, rtol, atol, t_max, record):
    """Integrate the hybrid closed loop from (t0, x0) for up to ``n_steps`` impacts.

    ``ankle0``: world position of the stance ankle. Returns
    (code, t_end, step (1-based, the step in which the run ended), s_end, x_end, ankle_end,
    table (rows, N_T), rec (N_R, points): one row per recorded quantity, counts = [rhs evaluations,
    accepted, rejected steps]).
    ``x_end`` is the post-impact state for COMPLETED, else the state at the event. ``rec`` is empty
    unless ``record``; it holds each step's start, every accepted point and the event points.
    """
    n_x = N_X
    x = x0.copy()
    t = t0
    ankle = ankle0.copy()
    table = np.full((n_steps + 1, N_T), np.nan)
    rec = np.empty((N_R, min(1024 * n_steps, 65536) if record else 0))  # grows by doubling
    n_rec = 0
    K = np.empty((7, n_x))
    f = np.empty(n_x)
    f_new = np.empty(n_x)
    y_new = np.empty(n_x)
    y_st = np.empty(n_x)
    y_ev = np.empty(n_x)
    f_ev = np.empty(n_x)
    err_v = np.empty(n_x)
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
    step = 1
    row = 0
    code = -1
    s_end = 0.0
    while True:
        # ---- a new step starts at (t, x) ------------------------------------------------------
        c0 = _closed_loop(x, f, aux, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v, tgt_d, w, True)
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
        _guards(x, aux, ctrl, g_old)
        if not (_finite(x) and _finite(f)):
            code = status.NOT_FINITE
        elif c0 != status.COMPLETED:
            code = c0
        else:
            for i in range(N_EV):
                if i != E_IMPACT and g_old[i] <= 0.0:
                    code = _EVENT_CODE[i]
                    break
        if code == -1 and t >= t_max:
            code = status.MAX_TIME
        if code != -1:
            # a guard is already violated when the step starts: the run ends here
            s_end = x[X_S]
            table[row, T_DURATION] = 0.0
            table[row, T_MINRZ] = stats[0]
            table[row, T_MAXFRIC] = stats[1]
            table[row, T_COPMIN] = stats[2]
            table[row, T_COPMAX] = stats[3]
            table[row, T_MAXTQ] = stats[4]
            table[row, T_WORK] = 0.0
            table[row, T_ERR1] = aux[A_ERR]
            row += 1
            break
        armed = g_old[E_IMPACT] > 0.0
        # initial step size (scipy.integrate._ivp.common.select_initial_step, order 4)
        d0n = _rms_scaled(x, x, rtol, atol)
        d1n = _rms_scaled(f, x, rtol, atol)
        h0 = 1e-6 if (d0n < 1e-5 or d1n < 1e-5) else 0.01 * d0n / d1n
        h0 = min(h0, t_max - t)
        for i in range(n_x):
            y_st[i] = x[i] + h0 * f[i]
        _closed_loop(y_st, f_new, aux_tmp, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v, tgt_d, w, False)
        n_rhs += 1
        for i in range(n_x):
            err_v[i] = (f_new[i] - f[i])
        d2n = _rms_scaled(err_v, x, rtol, atol) / h0
        if d1n <= 1e-15 and d2n <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1n, d2n)) ** 0.2
        h_abs = min(100.0 * h0, h1, t_max - t)
        if not np.isfinite(h_abs):
            h_abs = 1e-6
        # ---- steps of the integrator until an event ----------------------------------------------
        while True:
            min_step = 10.0 * _EPS * max(abs(t), 1e-300)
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
                bad = False
                for i in range(n_x):
                    K[0, i] = f[i]
                    y_st[i] = x[i] + h * (_A[1, 0] * f[i])
                for st in range(1, 6):
                    cs = _closed_loop(y_st, f_new, aux_tmp, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s,
                                      tgt_v, tgt_d, w, False)
                    n_rhs += 1
                    if cs != status.COMPLETED:
                        bad = True
                    for i in range(n_x):
                        K[st, i] = f_new[i]
                    if st < 5:
                        # the next stage's argument
                        for i in range(n_x):
                            acc = 0.0
                            for j in range(st + 1):
                                acc += _A[st + 1, j] * K[j, i]
                            y_st[i] = x[i] + h * acc
                for i in range(n_x):
                    y_new[i] = x[i] + h * (_B[0] * K[0, i] + _B[2] * K[2, i] + _B[3] * K[3, i]
                                           + _B[4] * K[4, i] + _B[5] * K[5, i])
                cs = _closed_loop(y_new, f_new, aux_new, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s,
                                  tgt_v, tgt_d, w, True)
                n_rhs += 1
                if cs != status.COMPLETED:
                    bad = True
                for i in range(n_x):
                    K[6, i] = f_new[i]
                # error norm as in scipy's RK45
                en = 0.0
                for i in range(n_x):
                    acc = (_E[0] * K[0, i] + _E[2] * K[2, i] + _E[3] * K[3, i] + _E[4] * K[4, i]
                           + _E[5] * K[5, i] + _E[6] * K[6, i])
                    sc = atol + max(abs(x[i]), abs(y_new[i])) * rtol
                    r = acc * h / sc
                    en += r * r
                en = np.sqrt(en / n_x)
                if bad or not np.isfinite(en):
                    en = np.inf
                if en < 1.0:
                    if en == 0.0:
                        factor = MAX_FACTOR
                    else:
                        factor = min(MAX_FACTOR, SAFETY * en ** -0.2)
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    accepted = True
                else:
                    if np.isfinite(en):
                        h_abs *= max(MIN_FACTOR, SAFETY * en ** -0.2)
                    else:
                        h_abs *= 0.5
                    rejected = True
                    n_rej += 1
            if not accepted:
                code = status.NOT_FINITE
                s_end = x[X_S]
                break
            n_acc += 1
            _guards(y_new, aux_new, ctrl, g_new)
            # ---- events on the accepted step [t, t_new] ---------------------------------------
            best = -1
            best_theta = 2.0
            for ev in range(N_EV):
                if ev == E_IMPACT and not armed:
                    continue
                if not (g_old[ev] > 0.0 and g_new[ev] <= 0.0):
                    continue
                a = 0.0
                fa = g_old[ev]
                b = 1.0
                fb = g_new[ev]
                side = 0
                for _ in range(ROOT_MAXITER):
                    if b - a <= ROOT_XTOL or fb == 0.0:
                        break
                    c = (a * fb - b * fa) / (fb - fa)
                    if not (a < c < b):
                        c = 0.5 * (a + b)
                    _dense(x, K, h, c, y_ev)
                    _closed_loop(y_ev, f_ev, aux_ev, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v,
                                 tgt_d, w, True)
                    n_rhs += 1
                    _guards(y_ev, aux_ev, ctrl, g_tmp)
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
                if b < best_theta - TIE:
                    best = ev
                    best_theta = b
            if best >= 0:
                # the event state on the dense output
                if best_theta >= 1.0:
                    for i in range(n_x):
                        y_ev[i] = y_new[i]
                else:
                    _dense(x, K, h, best_theta, y_ev)
                _closed_loop(y_ev, f_ev, aux_ev, pc, pp, coeffs, ctrl, cop_s, cop_l, tgt_s, tgt_v, tgt_d, w, True)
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
                    if y_ev[X_S] < ctrl[K_SCUFF_S]:
                        code = status.SCUFF
                    else:
                        code = -2  # impact
                else:
                    code = _EVENT_CODE[best]
                s_end = y_ev[X_S]
                break
            # ---- no event: advance ---------------------------------------------------------------
            t = t_new
            for i in range(n_x):
                x[i] = y_new[i]
                f[i] = f_new[i]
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
        table[row, T_DURATION] = t - table[row, T_T0]
        table[row, T_MINRZ] = stats[0]
        table[row, T_MAXFRIC] = stats[1]
        table[row, T_COPMIN] = stats[2]
        table[row, T_COPMAX] = stats[3]
        table[row, T_MAXTQ] = stats[4]
        table[row, T_WORK] = x[X_W]
        table[row, T_ERR1] = aux[A_ERR]
        table[row, T_S1] = x[X_S]
        table[row, T_SD1] = x[X_SD]
        if code != -2:
            # the run ends inside this step
            table[row, T_S1] = np.nan
            table[row, T_SD1] = np.nan
            row += 1
            break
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
