"""One evaluation of a candidate gait for the optimiser: law 1's cyclic step in closed form on the
zero-dynamics table, with every quantity the objective and the constraints need, dtype-generic.

Law 1's zero dynamics (25) is linear in zeta = sdot^2 / 2: d zeta / ds = P(s) zeta + Q(s) with
P = -2 (A0 + l Al) / (D0 + l Dl), Q = -(G0 + l Gl) / (D0 + l Dl) (copwalk.core.zd_table's columns).
RK4 on a linear equation is an affine map per interval, zeta_b = M zeta_a + N (copwalk.problem.law1), for all
intervals at once; the step is then zeta(s_i) = A_i zeta(0) + B_i at every table point, the same
numbers as :func:`copwalk.core.zero_dynamics.run_step` (the same stages; the tests check it) but with
no early stop where zeta or R_z leave their bounds, so that an infeasible candidate still has finite,
smooth constraint values for the solver. The cyclic gait is zeta_c(1) = B_n / (1 - A_n / alpha^2),
its slope Delta = A_n / alpha^2, law 1's basin the intersection of the bounds on zeta(0) that
zeta(s) > 0 and R_z(s) > 0 (both affine in zeta(0)) set at each point.

Everything is numpy on the packed arrays, so a complex configuration (complex-step derivatives) gives
complex results whose imaginary parts are the derivatives.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from copwalk.core import biped as core
from copwalk.core import zd_table as zt
from copwalk.core.impact import impact_solve
from copwalk.core.laws import LAW_MONITOR, LAW_TRACK
from copwalk.problem import phases
from copwalk.problem.laws import TRACKED_FLAGS, header
from copwalk.problem.model import pack_robot
from copwalk.problem.law1 import chain as _chain
from copwalk.problem.law1 import coefficients as _coefficients
from copwalk.problem.law1 import rk4_affine as _rk4_affine
from copwalk.problem.profiles import profile_of
from copwalk.problem.paths import path_type_of

LAW1_LP = np.array(header(LAW_TRACK, 0.0, 0, TRACKED_FLAGS))  # copwalk.core.laws: law 1, K_vs 0, no target segments
# the laws with a cyclic step in closed form here: law 1's affine step, law 2's free branch (Lambert's W)
CLOSED_FORMS = {LAW_TRACK: "tracked", LAW_MONITOR: "monitored"}
ZETA_FLOOR = 1e-3  # zeta = sdot^2/2 must stay above this along the step (1/s^2): no fall-back
# Below this zeta (where the zeta constraint already fails) 1/sdot and sqrt(2 zeta) are continued by
# smooth finite extensions, so that a candidate with no cycle (or one falling back) still has finite,
# smooth values for the solver (:func:`_inv_sdot`, :func:`_sdot`); above it they are exact.
ZETA_CONTINUE = ZETA_FLOOR


@dataclass(frozen=True)
class Gait:
    """The cyclic step of one candidate (arrays over the table's points, 3 per interval)."""

    s: np.ndarray
    zeta: np.ndarray  # sdot^2 / 2 on the cycle
    sddot: np.ndarray
    torque: np.ndarray  # (points, 5), N m
    rz: np.ndarray  # N
    rx: np.ndarray  # N
    cop: np.ndarray  # l^d(s), m
    clearance_s: np.ndarray  # where the swing foot is checked
    swing_height: np.ndarray  # swing-foot height above the line from take-off (s = 0) to landing (s = 1), m
    impact_height: complex | float  # swing foot at q^d(1), m (0: double support)
    impulse: np.ndarray  # I_R2 at sdot = 1 (x, z), N s
    old_foot_vz: complex | float  # vertical velocity of the leaving foot after impact at sdot = 1, m/s
    step_length: complex | float  # m
    duration: complex | float  # s
    fixed_point: complex | float  # sdot_c(1), 1/s
    slope: complex | float  # Delta
    J: complex | float  # (1/d) int |Gamma|^2 dt, N^2 m s
    zeta_bounds: tuple  # (lower, upper) bounds on zeta(0) at each point from zeta > 0 and R_z > 0 (law 2: nan)
    alpha: complex | float
    dsddot_dzeta: np.ndarray  # d sddot / d zeta along the cycle: the variational equation's coefficient
    cop_gain: np.ndarray  # d sddot / d l: the CoP away from where the law puts it (the GSN's disturbance), 1/(m s^2)
    law: int = 1
    joints: np.ndarray | None = None  # (points, 5) q^d at :attr:`joint_s`, rad (with robot.joint_limits only)
    joint_s: np.ndarray | None = None  # s = 0, the clearance points and s = 1
    foot_angle: np.ndarray | None = None  # q_f^d at :attr:`joint_s` with a toe roll, rad (None: flat all step)

    @property
    def speed(self):
        return self.step_length / self.duration

    @property
    def basin(self) -> tuple:
        """(basin_min, basin_max) in sdot_k(1), 1/s, on the table's points (nan if empty)."""
        lo, hi = self.zeta_bounds
        if not np.real(lo) < np.real(hi) or np.real(hi) <= 0:
            return math.nan, math.nan
        return self.alpha * np.sqrt(2.0 * lo), self.alpha * np.sqrt(2.0 * hi)


class Evaluator:
    """Evaluates gaits of one robot and CoP geometry (the robot is never a decision variable, so it is
    packed once; a complex evaluation packs a complex copy)."""

    def __init__(self, cfg, grid: int, clearance_points: int = 201):
        self.toe = getattr(cfg.path, "toe_roll", None) is not None
        if self.toe and CLOSED_FORMS.get(cfg.control.law) != "tracked":
            from copwalk.problem import ProblemError

            # law 2's closed form is its free branch sddot = K_vs (c - sdot) all step; in the rotation
            # sub-phase the CoP is at the toe and sddot is the toe row's, so Lambert's W does not hold there
            err = cfg.error("control.law", "copwalk optimize takes path.toe_roll under law 1 only (law 2's closed "
                                           "form, its free branch, does not hold in the rotation sub-phase)")
            raise ProblemError(err.source, err.key, err.problem)
        self.cfg = cfg
        self.p = pack_robot(cfg.robot)
        self.pc = self.p.astype(complex)
        self.grid = grid
        # clustered at the ends (Chebyshev points), where the sinusoid and the foot both reach 0 and the
        # clearance is a condition on the slopes
        self.clearance_s = (0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, clearance_points)))[1:-1]
        self.joint_s = np.concatenate([[0.0], self.clearance_s, [1.0]])
        # the path's angles are needed only against robot.joint_limits (the config's key, read with getattr)
        self.joint_limited = getattr(cfg.robot, "joint_limits", None) is not None
        self.s_points = _stage_points(np.linspace(0.0, 1.0, grid + 1))
        # with a toe roll s_r is a knot (q_f^d'' jumps there) that moves with s_r: n_flat intervals on
        # [0, s_r], the rest on [s_r, 1], fixed at the start's s_r so that the grid is smooth in s_r
        self.n_flat = min(grid - 1, max(1, round(grid * float(cfg.path.toe_roll.start)))) if self.toe else 0

    def gait(self, cfg) -> Gait:
        """The cyclic step of ``cfg`` (its path, CoP profile and alpha; law 1)."""
        path = cfg.path
        cop = profile_of(cfg.cop).pack(cfg.cop)
        kind = path_type_of(path)
        complex_run = any(_has_complex(getattr(path, k)) for k in kind.keys) \
            or cop.dtype.kind == "c" \
            or np.iscomplexobj(np.asarray(cfg.control.target))
        p = self.pc if complex_run else self.p
        cop = cop.astype(p.dtype)
        s_points = self.s_points
        if self.toe:
            toe = path.toe_roll
            complex_run = complex_run or _has_complex(toe.start) or _has_complex(toe.angle)
            p = self.pc if complex_run else self.p
            p = phases.pack(p, path)  # P_TOE_*: the table's rows in rotation
            path, _ = phases.landed(p, path)  # the end pose rebuilt for the flat landing on the toe
            s_points = toe_stage_points(toe.start, self.grid, self.n_flat)
        cop = cop.astype(p.dtype)
        coeffs, alpha, q_end, dq_end, _ = kind.construct(p, path)
        coeffs = np.ascontiguousarray(np.asarray(coeffs).astype(p.dtype))
        if cop_breaks_inside(cop):
            raise ValueError("the optimiser's tables need a CoP profile without interior breaks")
        if self.toe:
            s_points = s_points.astype(p.dtype)
        table = zt.build_table(p, coeffs, cop, LAW1_LP.astype(p.dtype), s_points)
        heights = np.empty(self.clearance_s.shape, dtype=p.dtype)
        core.swing_heights(p, coeffs, self.clearance_s, heights)
        impact_height = core.swing_foot_height(p, q_end)
        _, impulse, v_old = impact_solve(p, q_end, dq_end)
        step_length = core.joint_positions(p, q_end)[5, 0]
        if self.toe:  # measured from the ground: the stance ankle rises as the foot turns about its toe
            shift_x, rise_end = phases.ankle_shift(p, p[core.P_TOE_ANGLE])
            qf = _foot_angle(p, self.clearance_s)
            heights = heights + phases.ankle_shift(p, qf)[1]
            impact_height = impact_height + rise_end  # the swing ankle above the ground at landing (0 by the pose)
            step_length = step_length + shift_x  # toe to toe
        # the swing foot leaves its ground at -impact_height (s = 0: q^d(0) = E q^d(1) seen from the new
        # stance foot) and lands at +impact_height (s = 1): its clearance is measured from the line between
        above = heights - (2.0 * self.clearance_s - 1.0) * impact_height
        if cfg.control.law not in CLOSED_FORMS:
            raise ValueError(f"control.law: the optimiser covers laws 1 and 2, got {cfg.control.law}")
        if CLOSED_FORMS[cfg.control.law] == "monitored":
            g = law2_step(table, cfg.control.kvs, cfg.control.target, alpha, step_length, above,
                          self.clearance_s, impact_height, impulse, v_old[1])
        else:
            g = cyclic_step(table, alpha, step_length, above, self.clearance_s, impact_height,
                            impulse, v_old[1], den_floor=0.5 * (1.0 - cfg.optimize.rho_max))
        if self.toe:  # q5 is the shank's absolute angle: the stance ankle joint's is q5 - q_f
            g = dataclasses.replace(g, foot_angle=_foot_angle(p, self.joint_s))
        if not self.joint_limited:
            return g
        powers = self.joint_s[:, None] ** np.arange(coeffs.shape[1])  # coeffs[i, k] multiplies s**k
        joints = powers @ coeffs.T
        if self.toe:  # the stance ankle joint's angle, q5 - q_f (robot.joint_limits bounds the joints)
            joints[:, 4] = joints[:, 4] - g.foot_angle
        return dataclasses.replace(g, joints=joints, joint_s=self.joint_s)


def _stage_points(knots):
    """Start, middle and end of each interval between ``knots`` (the table's rows)."""
    return np.ascontiguousarray(np.stack([knots[:-1], 0.5 * (knots[:-1] + knots[1:]), knots[1:]], axis=1).ravel())


def toe_stage_points(start, grid: int, n_flat: int):
    """The table's points with s_r a knot: ``n_flat`` uniform intervals on [0, s_r], grid - n_flat on
    [s_r, 1]; in s_r's dtype (a complex s_r moves the knots with it: the complex step's derivative is
    the discrete objective's)."""
    u = np.linspace(0.0, 1.0, n_flat + 1)
    v = np.linspace(0.0, 1.0, grid - n_flat + 1)[1:]
    return _stage_points(np.concatenate([start * u, start + (1.0 - start) * v]))


def _foot_angle(p, s):
    """q_f^d at each s (copwalk.core.toe.foot_angle_into's profile, continuous at s_r), in p's dtype,
    vectorised: angle x^2 (3 - 2x), x = (s - s_r) / (1 - s_r), zero before s_r."""
    start, angle = p[core.P_TOE_START], p[core.P_TOE_ANGLE]
    x = (np.asarray(s) - start) / (1.0 - start)
    return np.where(np.real(x) > 0.0, angle * x * x * (3.0 - 2.0 * x), 0.0 * x)


def _has_complex(v) -> bool:
    if isinstance(v, (tuple, list)):
        return any(_has_complex(x) for x in v)
    return isinstance(v, (complex, np.complexfloating))


def cop_breaks_inside(cop: np.ndarray) -> bool:
    from copwalk.core.cop import cop_breaks

    b = np.real(cop_breaks(cop))
    return bool(np.any((b > 1e-12) & (b < 1 - 1e-12)))


def _with_middles(z_ends, rk4, h):
    """The values at every table point: the ends, and the kernel's Hermite middle of each interval."""
    za, zb = z_ends[:-1], z_ends[1:]
    _, k0, k3 = rk4(za)
    zm = 0.5 * (za + zb) + h * (k0 - k3) / 8.0
    return np.stack([za, zm, zb], axis=1).ravel()


def linear_response(P, Q, h, z0):
    """z at every table point of d z / ds = P z + Q, z(0) = z0, by the kernel's RK4 stages."""
    M, N, rk4 = _rk4_affine(P, Q, h)
    A, B = _chain(M, N)
    return _with_middles(A * z0 + B, rk4, h)


def cyclic_step(table, alpha, step_length, swing_height, clearance_s, impact_height, impulse, old_foot_vz,
                den_floor=0.025) -> Gait:
    """Law 1's cycle on ``table`` (rows in triples start, middle, end of each interval). Where there is
    no cycle (1 - Delta < ``den_floor``, or a negative zeta_c(1)) the values are a smooth, finite
    continuation (:func:`_cycle_denominator`, :func:`_sdot`, :func:`_inv_sdot`): infeasible for the
    zeta and cyclic constraints, never NaN or infinite."""
    P, Q = _coefficients(table)
    s = table[:, zt.C_S]
    h = s[2::3] - s[0::3]
    M, N, rk4 = _rk4_affine(P, Q, h)
    # zeta at the interval ends: z_{i+1} = M_i z_i + N_i, i.e. z_i = A_i z_0 + B_i
    A, B = _chain(M, N)
    a_n, b_n = A[-1], B[-1]
    alpha2 = alpha * alpha
    zeta1 = b_n / _cycle_denominator(1.0 - a_n / alpha2, den_floor)  # zeta(1) = a zeta(1) / alpha^2 + b
    zeta0 = zeta1 / alpha2
    zeta = _with_middles(A * zeta0 + B, rk4, h)
    zm = zeta[1::3]
    sddot = P * zeta + Q
    common = _along(table, zeta, sddot, table[:, zt.C_LD])
    duration = _simpson(h, common["inv_sd"])  # the kernel's Simpson rule
    J = _simpson(h, common["g2"]) / step_length
    Pa, Pb = P[0::3], P[2::3]
    # law 1's basin: zeta(s) = Az zeta0 + Bz > 0 and R_z(s) = Ar zeta0 + Br > 0 at every point
    Az = np.stack([A[:-1], np.nan * A[:-1], A[1:]], axis=1).ravel()  # middle rows: from the ends' Hermite
    Bz = np.stack([B[:-1], np.nan * B[:-1], B[1:]], axis=1).ravel()
    kA0, kA3 = Pa * A[:-1], Pb * A[1:]  # d k / d zeta0 at the ends (linear)
    Az[1::3] = 0.5 * (A[:-1] + A[1:]) + h * (kA0 - kA3) / 8.0
    Bz[1::3] = zm - Az[1::3] * zeta0
    Ar = table[:, zt.C_DL] * P * Az + 2.0 * table[:, zt.C_AL] * Az
    Br = table[:, zt.C_DL] * (P * Bz + Q) + 2.0 * table[:, zt.C_AL] * Bz + table[:, zt.C_GL]
    lo, hi = 0.0 * zeta0, np.inf + 0.0 * zeta0
    for a_, b_ in ((Az[1:], Bz[1:]), (Ar, Br)):  # zeta(0) itself is the variable
        bound = -b_ / np.where(np.real(a_) != 0, a_, 1.0)
        up = np.real(a_) > 0
        if up.any():
            i = int(np.argmax(np.where(up, np.real(bound), -np.inf)))
            lo = bound[i] if np.real(bound[i]) > np.real(lo) else lo
        down = np.real(a_) < 0
        if down.any():
            i = int(np.argmin(np.where(down, np.real(bound), np.inf)))
            hi = bound[i] if np.real(bound[i]) < np.real(hi) else hi
    return Gait(s=s, zeta=zeta, sddot=sddot, torque=common["torque"], rz=common["rz"], rx=common["rx"],
                cop=table[:, zt.C_LD], clearance_s=clearance_s, swing_height=swing_height,
                impact_height=impact_height, impulse=impulse, old_foot_vz=old_foot_vz, step_length=step_length,
                duration=duration, fixed_point=_sdot(zeta1), slope=a_n / alpha2, J=J,
                zeta_bounds=(lo, hi), alpha=alpha, dsddot_dzeta=P, cop_gain=common["cop_gain"])


def _along(table, zeta, sddot, cop):
    """Torques, contact forces, 1/sdot and |Gamma|^2 dt/ds at the table's points of a step, and
    d sddot / d l = -R_z / (D0 + l Dl) (eqs. 22, 29), the effect of a CoP offset the law does not know of."""
    sd2 = 2.0 * zeta
    torque = (table[:, zt.C_TQ1:zt.C_TQ1 + 5] * sddot[:, None] + table[:, zt.C_TQ2:zt.C_TQ2 + 5] * sd2[:, None]
              + table[:, zt.C_TQ0:zt.C_TQ0 + 5])
    rz = table[:, zt.C_DL] * sddot + table[:, zt.C_AL] * sd2 + table[:, zt.C_GL]
    rx = table[:, zt.C_RX1] * sddot + table[:, zt.C_RX2] * sd2
    inv_sd = _inv_sdot(zeta, slope=False)[0]
    g2 = np.sum(torque * torque, axis=1) * inv_sd  # |Gamma|^2 dt/ds (analytic: complex-step safe)
    cop_gain = -rz / (table[:, zt.C_D0] + cop * table[:, zt.C_DL])
    return {"torque": torque, "rz": rz, "rx": rx, "inv_sd": inv_sd, "g2": g2, "cop_gain": cop_gain}


def _inv_sdot(zeta, slope=True):
    """(1/sdot, d(1/sdot)/d zeta) at zeta = sdot^2/2: exact from ZETA_CONTINUE up; below it the
    second-order Taylor polynomial of (2 zeta)^(-1/2) there, positive, decreasing and finite for any
    zeta, so a step through zeta <= 0 (no motion) has a finite, smooth duration and J."""
    z0 = ZETA_CONTINUE
    ok = np.real(zeta) >= z0
    if ok.all():  # every candidate near a feasible one: the exact values only (the evaluation's hot path)
        return 1.0 / np.sqrt(2.0 * zeta), (-((2.0 * zeta) ** -1.5) if slope else None)
    f0, f1, f2 = (2.0 * z0) ** -0.5, -((2.0 * z0) ** -1.5), 3.0 * (2.0 * z0) ** -2.5
    d = zeta - z0
    value = np.where(ok, 1.0 / np.sqrt(np.where(ok, 2.0 * zeta, 1.0)), f0 + f1 * d + 0.5 * f2 * d * d)
    if not slope:
        return value, None
    return value, np.where(ok, -(2.0 * np.where(ok, zeta, 1.0)) ** -1.5, f1 + f2 * d)


def _sdot(zeta):
    """sdot = sqrt(2 zeta), exact from ZETA_CONTINUE up; below it g0 / (1 + (z0 - zeta) g1 / g0), the
    positive rational extension with the same value and slope there (finite, smooth, > 0)."""
    z0 = ZETA_CONTINUE
    if np.ndim(zeta) == 0 and np.real(zeta) >= z0:  # the fixed point of a cycle (the hot path)
        return np.sqrt(2.0 * zeta)
    ok = np.real(zeta) >= z0
    g0, g1 = (2.0 * z0) ** 0.5, (2.0 * z0) ** -0.5
    return np.where(ok, np.sqrt(np.where(ok, 2.0 * zeta, 1.0)), g0 / (1.0 + (z0 - zeta) * g1 / g0))[()]


def _cycle_denominator(den, floor):
    """1 - Delta of the fixed point zeta_c(1) = B_n / (1 - Delta), exact from ``floor`` up; below it
    floor^2 / (2 floor - den), positive with the same value and slope at ``floor``, so the fixed point
    stays finite through Delta = 1 (no cycle; the cyclic constraint |Delta| <= rho_max fails there)."""
    if np.ndim(den) == 0 and np.real(den) >= floor:  # a cycle (the hot path)
        return den
    ok = np.real(den) >= floor
    return np.where(ok, den, floor * floor / (2.0 * floor - np.where(ok, 0.0, den)))[()]


def _simpson(h, f):
    """Simpson's rule over the table's intervals (f at start, middle, end of each)."""
    return np.sum(h / 6.0 * (f[0::3] + 4.0 * f[1::3] + f[2::3]))



def law2_cycle_start(kvs, target, alpha):
    """sdot(0) of law 2's cycle on its free branch under a constant target c (eq. 28: sddot = K_vs (c - sdot)).

    Along s, sdot moves monotonically towards c, and s(sdot) = ((x0 - sdot) + c ln((c - x0)/(c - sdot))) / K_vs
    from sdot(0) = x0. The cycle is sdot(1) = alpha x0 (the impact, eq. 15): with beta = 1 - x0/c and
    y1 = (c - alpha x0)/(c - x0), beta (y1 - 1) - ln y1 = K_vs / c, one root in ]0, c/alpha[ for alpha > 1.
    The real root by Brent's method, then one Newton step in the parameters' dtype (its imaginary part
    is the implicit-function derivative of a complex-step evaluation). Returns nan without a root.
    """
    from scipy.optimize import brentq

    k, c, a = (float(np.real(v)) for v in (kvs, target, alpha))

    def residual(x0, k=k, c=c, a=a):
        beta, y1 = 1.0 - x0 / c, (c - a * x0) / (c - x0)
        return beta * (y1 - 1.0) - np.log(y1) - k / c

    if not (a > 1.0 and c > 0.0 and k > 0.0):
        return math.nan
    hi = c / a * (1.0 - 1e-12)
    if residual(hi) <= 0.0:
        return math.nan
    x0 = brentq(residual, 1e-9 * c, hi, xtol=1e-15 * c, rtol=1e-15, maxiter=200)
    beta, y1 = 1.0 - x0 / target, (target - alpha * x0) / (target - x0)
    g = beta * (y1 - 1.0) - np.log(y1) - kvs / target  # complex parameters: the derivative's residual
    dy1 = target * (1.0 - alpha) / (target - x0) ** 2
    dg = -(y1 - 1.0) / target + beta * dy1 - dy1 / y1
    return x0 - g / dg


def law2_step(table, kvs, target, alpha, step_length, swing_height, clearance_s, impact_height, impulse,
              old_foot_vz) -> Gait:
    """Law 2's cyclic step on its free branch, in closed form: sdot(s) = c - (c - x0) y(s) with
    y = -W0(-beta exp(-beta - K_vs s / c)) / beta (Lambert's W; the relation of :func:`law2_cycle_start`
    solved for sdot), sddot = K_vs (c - sdot), the duration -ln(y(1)) / K_vs and the slope of the
    Poincare map y(1) / alpha^2 (d sdot(1) / d sdot(0) = y(1) alpha along the cycle). The CoP this asks
    for, l = -(D0 sddot + A0 sdot^2 + G0) / R_z, is :attr:`Gait.cop`: the free branch is law 2's
    motion only while it lies inside the foot (a constraint of the design)."""
    from scipy.special import lambertw

    x0 = law2_cycle_start(kvs, target, alpha)
    s = table[:, zt.C_S]
    h = s[2::3] - s[0::3]
    beta = 1.0 - x0 / target
    y = -lambertw(-beta * np.exp(-beta - kvs * s / target)) / beta
    y = y if np.iscomplexobj(np.asarray(x0)) or np.iscomplexobj(table) else np.real(y)
    sdot = target - (target - x0) * y
    zeta = 0.5 * sdot * sdot
    sddot = kvs * (target - sdot)
    sd2 = 2.0 * zeta
    rz = table[:, zt.C_DL] * sddot + table[:, zt.C_AL] * sd2 + table[:, zt.C_GL]
    cop = -(table[:, zt.C_D0] * sddot + table[:, zt.C_A0] * sd2 + table[:, zt.C_G0]) / rz
    common = _along(table, zeta, sddot, cop)
    y1 = (target - alpha * x0) / (target - x0)
    nan = math.nan + 0.0 * x0
    return Gait(s=s, zeta=zeta, sddot=sddot, torque=common["torque"], rz=common["rz"], rx=common["rx"], cop=cop,
                clearance_s=clearance_s, swing_height=swing_height, impact_height=impact_height, impulse=impulse,
                old_foot_vz=old_foot_vz, step_length=step_length, duration=-np.log(y1) / kvs,
                fixed_point=alpha * x0, slope=y1 / (alpha * alpha), J=_simpson(h, common["g2"]) / step_length,
                zeta_bounds=(nan, nan), alpha=alpha, dsddot_dzeta=-kvs / sdot, cop_gain=common["cop_gain"],
                law=2)


def gait_sensitivity(g: Gait) -> dict:
    """The gait sensitivity norm (Hobbelen & Wisse 2007) of law 1's reduced cycle: the H2 norm of the
    step-to-step system z_{k+1} = A z_k + B d_k, y_k = C z_k + D d_k, with z = zeta(0) after the impact,
    d the CoP's offset from where the law puts it, constant over the step (m; for law 1 a shift of l^d,
    the reduced image of copwalk.analysis.gsn's ``ankle_torque``, which moves the CoP by -1/R_z per
    N m), and the indicators sdot_k(1) (1/s) and the step time (s) (the reduced model's step length is
    the path's, so it has no row). The responses to zeta(0) and to d solve the variational equation along the cycle
    on the table's RK4 stages; the time's by Simpson's rule on them. GSN^2 = C P C^T + D D^T with
    P = B^2 / (1 - A^2), the scalar discrete Lyapunov equation. Analytic: complex-step safe.

    Of a law-2 gait it is only the response of its zero dynamics: the full-order law 2 re-plans the
    CoP at every instant, so a CoP offset never reaches s there (the design refuses it under law 2)."""
    s = g.s
    h = s[2::3] - s[0::3]
    zero = 0.0 * g.dsddot_dzeta
    r_state = linear_response(g.dsddot_dzeta, zero, h, 1.0)  # d zeta(s) / d zeta(0)
    r_cop = linear_response(g.dsddot_dzeta, g.cop_gain, h, 0.0)  # d zeta(s) / d l
    w = _inv_sdot(g.zeta)[1]  # d (1/sdot) / d zeta
    sdot1 = g.fixed_point
    a2 = g.alpha * g.alpha
    A, B = r_state[-1] / a2, r_cop[-1] / a2
    C = np.array([r_state[-1] / sdot1, _simpson(h, w * r_state)])
    D = np.array([r_cop[-1] / sdot1, _simpson(h, w * r_cop)])
    P = B * B / (1.0 - A * A)
    gsn2 = P * np.sum(C * C) + np.sum(D * D)
    return {"gsn": np.sqrt(gsn2), "A": A, "B": B, "C": C, "D": D,
            "pairs": np.sqrt(P * C * C + D * D)}  # per indicator: sdot_k(1), step time


def on_foot(g: Gait, heel: float, toe: float) -> bool:
    """Whether the CoP of ``g``'s closed form stays on the foot [-heel, toe]: then the closed form is
    the robot's motion (law 1's l^d always is; law 2's free branch only there, else it saturates)."""
    cop = np.real(g.cop)
    return bool(np.all((cop >= -heel) & (cop <= toe)))


def walked_cycle(cfg, g: Gait, grid: int) -> Gait | None:
    """The cyclic step the robot really walks, on the same table's points as ``g`` (``grid``
    intervals): ``g`` itself while its CoP stays on the foot (:func:`on_foot`), otherwise the
    kernels' cycle (copwalk.problem.reduced.search_cycle, law 2 saturated at the heel or the toe),
    with the torques, forces and J of that motion. None if the kernels find no cycle or the path is
    not admissible (copwalk.errors.ConfigError)."""
    from copwalk.core import zero_dynamics as zd
    from copwalk.errors import ConfigError
    from copwalk.outcomes import Outcome
    from copwalk.problem import Problem
    from copwalk.problem.reduced import search_cycle

    foot = cfg.robot.foot
    if on_foot(g, foot.heel, foot.toe):
        return g
    try:
        zdyn = Problem.from_config(cfg).zero_dynamics(grid)
    except ConfigError:
        return None
    found = search_cycle(zdyn, basin=False)
    if found.outcome != Outcome.CYCLE:
        return None
    step = zdyn.step(found.fixed_point / zdyn.alpha, record=True)
    if step.outcome != Outcome.COMPLETED:
        return None
    c, table = np.real(step.curve), np.real(zdyn.table)
    sdot, sddot, cop = c[:, zd.RC_SDOT], c[:, zd.RC_SDDOT], c[:, zd.RC_COP]
    zeta = 0.5 * sdot * sdot
    common = _along(table, zeta, sddot, cop)
    h = c[2::3, zd.RC_S] - c[0::3, zd.RC_S]
    return dataclasses.replace(g, s=c[:, zd.RC_S], zeta=zeta, sddot=sddot, torque=common["torque"], rz=common["rz"],
                               rx=common["rx"], cop=cop, duration=float(step.duration),
                               fixed_point=float(found.fixed_point), slope=float(found.slope),
                               J=_simpson(h, common["g2"]) / g.step_length, dsddot_dzeta=c[:, zd.RC_DSDD],
                               cop_gain=common["cop_gain"])
