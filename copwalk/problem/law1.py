"""Law 1's step in closed form on the zero-dynamics table, and its basin from one recorded step.

Law 1's zero dynamics (25) is linear in zeta = sdot^2 / 2: d zeta / ds = P(s) zeta + Q(s) with
P = -2 (A0 + l Al) / (D0 + l Dl), Q = -(G0 + l Gl) / (D0 + l Dl) (copwalk.core.zd_table's columns).
RK4 on a linear equation is an affine map per interval, zeta_b = M zeta_a + N (:func:`rk4_affine`,
the kernel's stages), so the step is zeta(s_i) = A_i zeta(0) + B_i at every interval end
(:func:`chain`); the optimiser's gait (copwalk.optimize.gait) is built on these.

The analyses take the basin from a recorded completing step instead (:func:`zeta0_bounds`, refined
over continuous s by :mod:`copwalk.core.zd_basin`); the table's interval ends give the interval it
lies in (:func:`table_zeta0_interval`), from which a completing step is picked without running any.
"""

from __future__ import annotations

import math

import numpy as np

from copwalk.core import zd_table as zt
from copwalk.core import zd_laws
from copwalk.core import zd_basin


def coefficients(table):
    """P, Q of d zeta / ds = P zeta + Q at every row (law 1: l = l^d)."""
    l = table[:, zt.C_LD]  # noqa: E741
    den = table[:, zt.C_D0] + l * table[:, zt.C_DL]
    P = -2.0 * (table[:, zt.C_A0] + l * table[:, zt.C_AL]) / den
    Q = -(table[:, zt.C_G0] + l * table[:, zt.C_GL]) / den
    return P, Q


def rk4_affine(P, Q, h):
    """RK4's step on d z / ds = P z + Q for every interval at once, as the affine map z_b = M z_a + N
    (stages at the interval's start, middle, middle, end: the kernel's, copwalk.core.zd_rk4._rk4);
    returns M, N and the stage function."""
    Pa, Pm, Pb = P[0::3], P[1::3], P[2::3]
    Qa, Qm, Qb = Q[0::3], Q[1::3], Q[2::3]

    def rk4(z):
        k0 = Pa * z + Qa
        k1 = Pm * (z + 0.5 * h * k0) + Qm
        k2 = Pm * (z + 0.5 * h * k1) + Qm
        k3 = Pb * (z + h * k2) + Qb
        return z + h * (k0 + 2.0 * k1 + 2.0 * k2 + k3) / 6.0, k0, k3

    N = rk4(0.0 * Pa)[0]
    M = rk4(1.0 + 0.0 * Pa)[0] - N
    return M, N, rk4


def chain(M, N):
    """z_i = A_i z_0 + B_i at the interval ends from z_{i+1} = M_i z_i + N_i."""
    A = np.concatenate([[1.0 + 0.0 * M[0]], np.cumprod(M)])
    B = np.concatenate([[0.0 * M[0]], np.cumsum(N / A[1:])]) * A
    return A, B


def table_zeta0_interval(table) -> tuple[float, float]:
    """(lo, hi): the zeta(0) for which zeta > 0 and R_z > 0 at every interval end of the (real) table
    (:mod:`copwalk.core.zd_basin`). Fewer conditions than the recorded step's (its middles too) and
    the continuous refinement's, so the interval holds the basin (up to round-off); (nan, nan) if it
    is empty."""
    lo, hi = zd_basin.table_zeta0_interval(table)
    return (lo, hi) if lo < hi else (math.nan, math.nan)


def recorded_step(zdyn, x):
    """(zeta(0), outcome code, recorded step) from sdot_k(1) = x (sdot(0) = x / alpha)."""
    z0 = 0.5 * (x / zdyn.alpha_value) ** 2
    out = zd_laws.run_step(zdyn.table, zdyn.lp, z0, zdyn.l_min, zdyn.l_max, True, zdyn.p, zdyn.reference.coeffs, zdyn.cop)
    return z0, out[0], out[9]


def zeta0_bounds(zdyn, x: float) -> tuple[float, float]:
    """(lo, hi) of zeta(0) whose law-1 step completes, from the step recorded at sdot_k(1) = x (real
    zero dynamics; :mod:`copwalk.core.zd_basin`); (nan, nan) if that step does not complete."""
    z0, code, rec = recorded_step(zdyn, x)
    if code != 0:
        return math.nan, math.nan
    return zd_basin.law1_zeta0_bounds(rec, z0, zdyn.p, zdyn.reference.coeffs, zdyn.cop, zdyn.lp, zdyn.l_min, zdyn.l_max)
