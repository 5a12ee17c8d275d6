"""One evaluation of a candidate gait for the optimiser: law 1's cyclic step in closed form on the
zero-dynamics table, with every quantity the objective and the constraints need, dtype-generic.

Law 1's zero dynamics (25) is linear in zeta = sdot^2 / 2: d zeta / ds = P(s) zeta + Q(s) with
P = -2 (A0 + l Al) / (D0 + l Dl), Q = -(G0 + l Gl) / (D0 + l Dl) (copwalk.core.zd_table's columns).
RK4 on a linear equation is an affine map per interval, zeta_b = M zeta_a + N, computed here for all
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

import math
from dataclasses import dataclass

import numpy as np

from copwalk.core import biped as core
from copwalk.core import zd_table as zt
from copwalk.core.impact import impact_solve
from copwalk.problem.model import pack_robot
from copwalk.problem.profiles import profile_of
from copwalk.problem.reference import path_coefficients

LAW1_LP = np.array([1.0, 0.0, 0.0])  # copwalk.core.laws: LAW_TRACK, K_vs 0, no target segments
ZETA_FLOOR = 1e-3  # zeta = sdot^2/2 must stay above this along the step (1/s^2): no fall-back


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
    zeta_bounds: tuple  # (lower, upper) bounds on zeta(0) at each point from zeta > 0 and R_z > 0
    alpha: complex | float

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
        self.cfg = cfg
        self.p = pack_robot(cfg.robot)
        self.pc = self.p.astype(complex)
        self.grid = grid
        # clustered at the ends (Chebyshev points), where the sinusoid and the foot both reach 0 and the
        # clearance is a condition on the slopes
        self.clearance_s = (0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, clearance_points)))[1:-1]
        knots = np.linspace(0.0, 1.0, grid + 1)
        self.s_points = np.ascontiguousarray(np.stack([knots[:-1], 0.5 * (knots[:-1] + knots[1:]), knots[1:]],
                                                      axis=1).ravel())

    def gait(self, cfg) -> Gait:
        """The cyclic step of ``cfg`` (its path, CoP profile and alpha; law 1)."""
        path = cfg.path
        cop = profile_of(cfg.cop).pack(cfg.cop)
        complex_run = any(np.iscomplexobj(np.asarray(v)) for v in (path.q_end, path.dq_end, path.q_mid, path.alpha)) \
            or cop.dtype.kind == "c"
        p = self.pc if complex_run else self.p
        cop = cop.astype(p.dtype)
        q_end = np.asarray(path.q_end_rad).astype(p.dtype)
        dq_end = np.asarray(path.dq_end_rad).astype(p.dtype)
        coeffs = np.ascontiguousarray(path_coefficients(p, q_end, dq_end, np.asarray(path.q_mid_rad).astype(p.dtype),
                                                        path.alpha).astype(p.dtype))
        if cop_breaks_inside(cop):
            raise ValueError("the optimiser's tables need a CoP profile without interior breaks")
        table = zt.build_table(p, coeffs, cop, LAW1_LP.astype(p.dtype), self.s_points)
        heights = np.empty(self.clearance_s.shape, dtype=p.dtype)
        core.swing_heights(p, coeffs, self.clearance_s, heights)
        impact_height = core.swing_foot_height(p, q_end)
        _, impulse, v_old = impact_solve(p, q_end, dq_end)
        step_length = core.joint_positions(p, q_end)[5, 0]
        # the swing foot leaves its ground at -impact_height (s = 0: q^d(0) = E q^d(1) seen from the new
        # stance foot) and lands at +impact_height (s = 1): its clearance is measured from the line between
        above = heights - (2.0 * self.clearance_s - 1.0) * impact_height
        return cyclic_step(table, path.alpha, step_length, above, self.clearance_s, impact_height,
                           impulse, v_old[1])


def cop_breaks_inside(cop: np.ndarray) -> bool:
    from copwalk.core.cop import cop_breaks

    b = np.real(cop_breaks(cop))
    return bool(np.any((b > 1e-12) & (b < 1 - 1e-12)))


def _coefficients(table):
    """P, Q of d zeta / ds = P zeta + Q at every row (law 1: l = l^d)."""
    l = table[:, zt.C_LD]  # noqa: E741
    den = table[:, zt.C_D0] + l * table[:, zt.C_DL]
    P = -2.0 * (table[:, zt.C_A0] + l * table[:, zt.C_AL]) / den
    Q = -(table[:, zt.C_G0] + l * table[:, zt.C_GL]) / den
    return P, Q


def cyclic_step(table, alpha, step_length, swing_height, clearance_s, impact_height, impulse, old_foot_vz) -> Gait:
    """The cycle on ``table`` (rows in triples start, middle, end of each interval)."""
    P, Q = _coefficients(table)
    Pa, Pm, Pb = P[0::3], P[1::3], P[2::3]
    Qa, Qm, Qb = Q[0::3], Q[1::3], Q[2::3]
    s = table[:, zt.C_S]
    h = s[2::3] - s[0::3]

    def rk4(z):  # the kernel's RK4 stages (copwalk.core.zero_dynamics._rk4), vectorised over intervals
        k0 = Pa * z + Qa
        k1 = Pm * (z + 0.5 * h * k0) + Qm
        k2 = Pm * (z + 0.5 * h * k1) + Qm
        k3 = Pb * (z + h * k2) + Qb
        return z + h * (k0 + 2.0 * k1 + 2.0 * k2 + k3) / 6.0, k0, k3

    N = rk4(0.0 * Pa)[0]
    M = rk4(1.0 + 0.0 * Pa)[0] - N
    # zeta at the interval ends: z_{i+1} = M_i z_i + N_i, i.e. z_i = A_i z_0 + B_i
    A = np.concatenate([[1.0 + 0.0 * M[0]], np.cumprod(M)])
    B = np.concatenate([[0.0 * M[0]], np.cumsum(N / A[1:])]) * A
    a_n, b_n = A[-1], B[-1]
    alpha2 = alpha * alpha
    zeta1 = b_n / (1.0 - a_n / alpha2)  # the fixed point: zeta(1) = a zeta(1) / alpha^2 + b
    zeta0 = zeta1 / alpha2
    z_ends = A * zeta0 + B
    za, zb = z_ends[:-1], z_ends[1:]
    _, k0, k3 = rk4(za)
    zm = 0.5 * (za + zb) + h * (k0 - k3) / 8.0  # the kernel's Hermite middle
    zeta = np.stack([za, zm, zb], axis=1).ravel()
    sddot = P * zeta + Q
    sd2 = 2.0 * zeta
    torque = (table[:, zt.C_TQ1:zt.C_TQ1 + 5] * sddot[:, None] + table[:, zt.C_TQ2:zt.C_TQ2 + 5] * sd2[:, None]
              + table[:, zt.C_TQ0:zt.C_TQ0 + 5])
    rz = table[:, zt.C_DL] * sddot + table[:, zt.C_AL] * sd2 + table[:, zt.C_GL]
    rx = table[:, zt.C_RX1] * sddot + table[:, zt.C_RX2] * sd2
    positive = np.real(zeta) > 0
    inv_sd = np.where(positive, 1.0 / np.sqrt(np.where(positive, sd2, 1.0)), 0.0)
    w = h / 6.0
    duration = np.sum(w * (inv_sd[0::3] + 4.0 * inv_sd[1::3] + inv_sd[2::3]))  # the kernel's Simpson rule
    g2 = np.sum(torque * torque, axis=1) * inv_sd  # |Gamma|^2 dt/ds (analytic: complex-step safe)
    J = np.sum(w * (g2[0::3] + 4.0 * g2[1::3] + g2[2::3])) / step_length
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
    return Gait(s=s, zeta=zeta, sddot=sddot, torque=torque, rz=rz, rx=rx, cop=table[:, zt.C_LD],
                clearance_s=clearance_s, swing_height=swing_height, impact_height=impact_height, impulse=impulse,
                old_foot_vz=old_foot_vz, step_length=step_length, duration=duration,
                fixed_point=np.sqrt(2.0 * zeta1), slope=a_n / alpha2, J=J, zeta_bounds=(lo, hi), alpha=alpha)
