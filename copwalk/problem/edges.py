"""The continuous zero dynamics of one recorded step, for the basin's edges: the step's interpolants in
s (:class:`_Curve`), the s where a condition on zeta(0) binds, law 1's bounds on zeta(0) from them
(:func:`curve_zeta0_bounds`, the reference of :mod:`copwalk.core.zd_basin`), and Newton's method on
a basin edge (:func:`edge_newton`, also complex: the derivative of the edge).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from copwalk.core import zd_table as zt
from copwalk.core import zd_laws
from copwalk.core import zero_dynamics as zd
from copwalk.outcomes import Outcome

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.problem.reduced import ZeroDynamics


class _Curve:
    """A recorded step with its variational columns, interpolated continuously in s: zeta and
    d zeta/d zeta(0) by cubic Hermite through the table's interval ends (values and slopes in s,
    4th order), R_z from the model's coefficients computed at s. Real or complex (complex-step)."""

    def __init__(self, zdyn: ZeroDynamics, x: float):
        self.zdyn = zdyn
        self.z0 = 0.5 * (x / zdyn.alpha_value) ** 2
        out = zd_laws.run_step(zdyn.table, zdyn.lp, self.z0, zdyn.l_min, zdyn.l_max, True, zdyn.p, zdyn.reference.coeffs,
                          zdyn.cop)
        self.code, rec = out[0], out[9]
        self.s = np.real(rec[:, zd.RC_S])
        self.zeta = 0.5 * rec[:, zd.RC_SDOT] ** 2
        self.dzeta_ds = rec[:, zd.RC_SDDOT]
        self.tangent = rec[:, zd.RC_DZETA]  # d zeta / d zeta(0)
        self.dtangent_ds = rec[:, zd.RC_DSDD] * self.tangent
        self.rz = rec[:, zd.RC_RZ]
        self.drz = rec[:, zd.RC_DRZ]  # d R_z / d zeta(0)
        self.n_int = len(self.s) // 3

    def interval(self, s: float) -> int:
        return int(min(max(np.searchsorted(self.s[2::3], s), 0), self.n_int - 1))

    def _hermite(self, i, s, values, slopes):
        a, b = 3 * i, 3 * i + 2
        h = self.s[b] - self.s[a]
        return _hermite(values[a], values[b], slopes[a] * h, slopes[b] * h, (s - self.s[a]) / h)

    def at(self, quantity: str, s: float):
        """(value, d value / d zeta(0)) of "zeta" or "rz" at s."""
        i = self.interval(s)
        z = self._hermite(i, s, self.zeta, self.dzeta_ds)
        dz = self._hermite(i, s, self.tangent, self.dtangent_ds)
        if quantity == "zeta":
            return z, dz
        zdyn = self.zdyn
        row = zt.build_table(zdyn.p, zdyn.reference.coeffs, zdyn.cop, zdyn.lp, np.array([s, s, s]))[0]
        sdd, _, rz, _, natural, _ = zd_laws.sddot_at_row(row, z, zdyn.lp, zdyn.l_min, zdyn.l_max)
        drz = (row[zt.C_DL] * zd_laws.dsddot_at_row(row, z, zdyn.lp, zdyn.l_min, zdyn.l_max, natural)
               + 2.0 * row[zt.C_AL]) * dz
        return rz, drz

    def binding(self, quantity: str, side: str):
        """The s where the bound on zeta(0) that ``quantity`` > 0 sets is tightest on ``side`` ("lower"
        or "upper"): the recorded point, refined by Brent's method on the interpolants. Returns
        (s, bound) or (nan, nan) if the quantity sets no bound on that side."""
        from scipy.optimize import minimize_scalar

        values, slopes = (self.zeta, self.tangent) if quantity == "zeta" else (self.rz, self.drz)
        d = np.real(slopes)
        b = np.real(self.z0) - np.real(values) / np.where(d != 0.0, d, np.nan)
        mask = d > 0.0 if side == "lower" else d < 0.0
        if not mask.any():
            return math.nan, math.nan
        r0 = int(np.nanargmax(np.where(mask, b, -np.inf)) if side == "lower" else np.nanargmin(np.where(mask, b, np.inf)))
        sign = -1.0 if side == "lower" else 1.0
        best_s, best = self.s[r0], b[r0]
        for i in sorted({min(max(r0 // 3 + k, 0), self.n_int - 1) for k in (-1, 0, 1)}):
            def f(s):
                v, dv = self.at(quantity, s)
                dv = float(np.real(dv))
                return sign * (float(np.real(self.z0)) - float(np.real(v)) / dv) if dv * -sign > 0 else math.inf
            res = minimize_scalar(f, bounds=(self.s[3 * i], self.s[3 * i + 2]), method="bounded",
                                  options={"xatol": 1e-12})
            candidate = sign * res.fun  # the bound at the refined s
            if (candidate > best) if side == "lower" else (candidate < best):
                best_s, best = float(res.x), candidate
        return best_s, best


def curve_zeta0_bounds(curve: _Curve) -> tuple[float, float]:
    """(lo, hi) of zeta(0) from the four bindings of a recorded step (NaNs if it does not complete)."""
    if curve.code != 0:
        return math.nan, math.nan
    lo, hi = 0.0, math.inf
    for quantity in ("zeta", "rz"):
        for side in ("lower", "upper"):
            _, bound = curve.binding(quantity, side)
            if math.isfinite(bound):
                lo, hi = (max(lo, bound), hi) if side == "lower" else (lo, min(hi, bound))
    return lo, hi


EDGE_INSETS = (1e-6, 1e-10)  # relative: where each Newton step on a basin edge's condition starts


def edge_newton(zdyn: ZeroDynamics, x_edge: float, side: str):
    """A basin edge on the continuous zero dynamics: Newton on the condition that fails there (the
    minimum over s of zeta, or of R_z, is zero), from just inside the bracketing edge ``x_edge``
    (bisection on the step's outcome), the minimum located on the interpolants (:class:`_Curve`).
    On a complex-step zero dynamics the result is complex and its imaginary part carries the
    derivative of the edge (the implicit function theorem). ``side``: "lower" or "upper"."""
    real = zdyn.real()
    sign = 1.0 if side == "lower" else -1.0
    x_out = x_edge * (1.0 - sign * 1e-9)
    failure = Outcome(int(real.steps(np.array([x_out / real.alpha]))[0][0]))
    quantity = "rz" if failure == Outcome.TOOK_OFF else "zeta"
    x = x_edge
    for inset in EDGE_INSETS:  # each Newton step starts a little inside the basin, where the step completes
        x = x + sign * inset * float(np.real(x))
        inside = _Curve(real, float(np.real(x)))
        if inside.code != 0:
            return x
        s_bind, _ = inside.binding(quantity, side)
        curve = _Curve(zdyn, x) if zdyn.is_complex or np.iscomplexobj(x) else inside
        if not math.isfinite(s_bind) or curve.code != 0:
            return x
        _, dvalue = curve.at(quantity, s_bind)
        value = _minimum_value(curve, quantity, s_bind)
        x = x - value / (dvalue * x / zdyn.alpha_value ** 2)  # d/dx = d/dzeta(0) x / alpha^2
    return x


VERTEX_H = 1e-5  # the half-width in s of the parabola through the minimum (see _minimum_value)


def _minimum_value(curve: _Curve, quantity: str, s_bind: float):
    """The minimum over s of ``quantity`` near ``s_bind``, as the vertex of the parabola through
    s_bind - h, s_bind, s_bind + h.

    The value at s_bind alone would do for the real edge (s_bind is the minimiser to ~1e-9, and the
    value is stationary there), but not for its derivative: d/dtheta of the value at a fixed s is off by
    (d2 value / ds dtheta) (s_bind - s*), 2e-6 relative on law 1's upper edge. The vertex carries the
    motion of the minimiser, so the complex step differentiates the minimum itself. Where the minimum
    sits on an end of the step (no parabola), the end's value is the minimum and is differentiated as is.
    """
    h = VERTEX_H
    v0, _ = curve.at(quantity, s_bind)
    if not (curve.s[0] < s_bind - h and s_bind + h < curve.s[-1]):
        return v0
    vm, _ = curve.at(quantity, s_bind - h)
    vp, _ = curve.at(quantity, s_bind + h)
    curvature = vp - 2.0 * v0 + vm
    if not np.real(curvature) > 0.0:
        return v0
    return v0 - (vp - vm) ** 2 / (8.0 * curvature)


def _hermite(za, zb, dza, dzb, u):
    u2 = u * u
    u3 = u2 * u
    return (2 * u3 - 3 * u2 + 1) * za + (u3 - 2 * u2 + u) * dza + (-2 * u3 + 3 * u2) * zb + (u3 - u2) * dzb
