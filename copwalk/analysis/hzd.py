"""The hybrid-zero-dynamics book's closed-form restricted Poincare map of a point-foot walker: an
independent check of copwalk's reduced law-1 analysis (Westervelt, Grizzle, Chevallereau, Choi &
Morris, *Feedback Control of Dynamic Bipedal Robot Locomotion*, 2007, Sect. 5.4 and Thm. 5.3).

With the foot a point (h_p = 0, heel and toe 0) and the CoP at it, the zero dynamics in the angular
momentum sigma about the stance contact reads d sigma/dt = m g x_c (the moment of gravity about the
contact, x_c the centre of mass ahead of it), and sigma = I(s) sdot along the path with
I(s) = e^T M(q^d(s)) dq^d/ds: e = T^-1 1 is a rigid rotation of the whole robot about the contact
(every link angle b = T q + offset turning alike), so e^T M dq is the momentum conjugate to it. Hence

    zeta_sigma = sigma^2 / 2,   d zeta_sigma / ds = I(s) m g x_c(q^d(s))      (kappa_2 / kappa_1)

is integrated by quadrature, no ODE solved. At impact the swing foot's contact takes the impulse and the
old stance foot leaves without one, so the angular momentum about the landing point is conserved:
sigma+ = sigma-_swing = sigma- + m ((p_1 - p_2) x v_c), which gives

    delta_zero = sigma+ / sigma- = I_swing(1) / I(1),
    zeta-_{k+1} = delta_zero^2 zeta-_k + W,   W = integral_0^1 I m g x_c ds,

so the slope of the restricted map is delta_zero^2 (in sdot at s = 1 as in zeta) and the fixed point
zeta* = W / (1 - delta_zero^2). Neither copwalk's impact solve nor its zero-dynamics table is used:
only M(q), the centre of mass and the swing ankle's kinematics (all checked against Pinocchio).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import integrate

from copwalk.core import biped as core
from copwalk.core.path import path_point

RIGID_ROTATION = np.linalg.solve(core.T_MATRIX, np.ones(5))  # e: every link angle turning alike


@dataclass(frozen=True)
class RestrictedMap:
    """The closed-form restricted Poincare map zeta-_{k+1} = delta^2 zeta-_k + W (zeta = sigma^2/2)."""

    delta_zero: float  # sigma+ / sigma- at impact
    work: float  # W: the change of sigma^2/2 over the step from gravity, (kg m^2/s)^2
    inertia_start: float  # I(0): sigma / sdot at s = 0, kg m^2
    inertia_end: float  # I(1)
    quadrature_error: float  # scipy.integrate.quad's estimate of W's error

    @property
    def slope(self) -> float:
        """d sdot_{k+1}(1) / d sdot_k(1) at the fixed point: delta_zero^2."""
        return self.delta_zero ** 2

    @property
    def fixed_point(self) -> float:
        """sdot(1) of the cycle, 1/s (nan without one: delta^2 >= 1 or W <= 0)."""
        if self.slope >= 1.0 or self.work <= 0.0:
            return math.nan
        return math.sqrt(2.0 * self.work / (1.0 - self.slope)) / abs(self.inertia_end)


def angular_momentum(p: np.ndarray, q: np.ndarray, dq: np.ndarray) -> float:
    """sigma about the stance contact, positive as the link angles b increase (kg m^2/s)."""
    M = core.mass_matrix(p, q)
    return float(RIGID_ROTATION @ M @ dq)


def angular_momentum_swing(p: np.ndarray, q: np.ndarray, dq: np.ndarray) -> float:
    """sigma about the swing foot's contact: sigma + m (p_1 - p_2) x v_c, with b's sign (a point r turns
    by (r_z, -r_x) per unit of b, so the moment of m v about it is m (r_z v_x - r_x v_z))."""
    _, _, _, jg, _ = core.dynamics_terms(p, q, dq)
    v_c = jg @ dq
    pos, _, _, _ = core.swing_ankle(p, q, dq)
    r = -pos  # p_1 - p_2: the stance contact is the origin
    return angular_momentum(p, q, dq) + float(p[core.P_MASS]) * float(r[1] * v_c[0] - r[0] * v_c[1])


def restricted_map(p: np.ndarray, coeffs: np.ndarray) -> RestrictedMap:
    """The closed-form map of the path ``coeffs`` (copwalk.core.path) on the point-foot robot ``p``."""
    p = np.asarray(p, dtype=float)
    if any(float(p[k]) != 0.0 for k in (core.P_HP, core.P_LMIN, core.P_LMAX)):
        raise ValueError("the closed-form restricted map is for a point foot (robot.foot height, heel and toe 0)")
    m, g = float(p[core.P_MASS]), float(p[core.P_G])

    def inertia(s: float) -> float:
        q, d1, _ = path_point(coeffs, s)
        return angular_momentum(p, q, d1)

    def rate(s: float) -> float:  # d zeta_sigma / ds
        q, d1, _ = path_point(coeffs, s)
        _, _, f, _, _ = core.dynamics_terms(p, q, d1)
        return angular_momentum(p, q, d1) * m * g * float(f[0])

    work, err = integrate.quad(rate, 0.0, 1.0, epsabs=1e-13, epsrel=1e-13, limit=200)
    q1, d1, _ = path_point(coeffs, 1.0)
    i1 = inertia(1.0)
    delta = angular_momentum_swing(p, q1, d1) / i1
    return RestrictedMap(delta_zero=delta, work=work, inertia_start=inertia(0.0), inertia_end=i1,
                         quadrature_error=err)
