"""Full-order periodic orbit and its Floquet multipliers (the full model's counterpart of Delta).

The Poincare section is the start of a step: s = 0 right after an impact, state z = (q, dq) in the
new labels (10 numbers; sdot is the least-squares projection of dq on q'(0), as after every impact).
P(z) simulates one step of the full-order closed loop (:mod:`copwalk.core.hybrid`) on the plant,
applies the impact map and relabels. A periodic gait is a fixed point z* = P(z*), found by Newton's
method from the reduced model's cycle (q^d(0), q'(0) sdot_c(1) / alpha); the multipliers are the
eigenvalues of the Jacobian DP(z*), by central differences. Because P(z) always lies on the impact
surface (its q is E q- with q- on the guard), DP has rank at most 9 and one multiplier is ~0; the
tracking errors die out within a step (finite-time controller), so with a perfect model the
remaining ones are ~0 too and the dominant multiplier is the slope Delta of the reduced return map.

>>> from copwalk.analysis.floquet import floquet
>>> fl = floquet(load_config())
>>> fl.multipliers[0], fl.reduced_slope
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from copwalk.config import to_yaml
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.outcomes import Outcome
from copwalk.problem import Problem
from copwalk.analysis.simulate import no_push

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config

RTOL = 1e-12  # integrator tolerances of the one-step map (tighter than sim.rtol for differences)
ATOL = 1e-12
FD_STEP = 1e-6  # central-difference step, relative to max(1, |z_j|)
NEWTON_TOL = 1e-9  # max |P(z) - z| at convergence
NEWTON_MAXITER = 12


@dataclass(frozen=True)
class FloquetResult:
    """The full-order cycle on the post-impact section and its multipliers."""

    converged: bool
    outcome: Outcome  # of the last one-step map evaluated (COMPLETED unless a step failed)
    fixed_state: np.ndarray  # (10,) z* = (q, dq) just after the impact, new labels
    sdot_start: float  # sdot(0) of the cycle (projection of dq on q'(0)), 1/s
    sdot_end: float  # sdot_k(1) of the cycle, 1/s
    period: float  # step duration, s
    multipliers: np.ndarray  # (10,) complex eigenvalues of DP(z*), by decreasing modulus
    multipliers_half: np.ndarray  # the same with half the difference step
    jacobian: np.ndarray  # (10, 10) DP(z*)
    jacobian_half: np.ndarray  # DP(z*) with half the difference step
    fd_step: float
    fd_change: float  # max |J(h) - J(h/2)| / max |J(h)|
    dominant_change: float  # |lambda_1(h) - lambda_1(h/2)|
    newton_iterations: int
    residual: float  # max |P(z*) - z*|
    reduced_fixed_point: float  # the reduced model's sdot_c(1), 1/s
    reduced_slope: float  # Delta of the reduced return map
    law: int = 1
    rtol: float = RTOL
    atol: float = ATOL
    config_yaml: str = field(default="", repr=False)

    @property
    def dominant(self) -> complex:
        return complex(self.multipliers[0]) if len(self.multipliers) else complex(math.nan)

    def summary(self) -> dict:
        mult = [[float(v.real), float(v.imag)] for v in self.multipliers]
        return {
            "floquet_converged": bool(self.converged),
            "floquet_outcome": self.outcome.label,
            "floquet_multipliers": mult,
            "floquet_dominant": _num(self.dominant.real),
            "floquet_dominant_abs": _num(abs(self.dominant)),
            "floquet_sdot_end": _num(self.sdot_end),
            "floquet_period": _num(self.period),
            "floquet_fd_change": _num(self.fd_change),
            "floquet_residual": _num(self.residual),
            "reduced_slope": _num(self.reduced_slope),
        }


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def step_map(problem: Problem, z: np.ndarray, rtol: float = RTOL, atol: float = ATOL):
    """One step of the full-order loop from the post-impact state z = (q, dq).

    Returns (outcome, P(z) (10,), duration, sdot_k(1)); P(z) is NaN if the step failed.
    """
    z = np.asarray(z, dtype=np.float64)
    x0 = problem.state(z[:5], z[5:10], 0.0)
    code, t, _, _, x_end, _, table, _, _, _, _, _ = hy.simulate_steps(
        x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.lp,
        problem.ctrl, 1, rtol, atol, problem.config.sim.max_time, False, 0, np.zeros(1), problem.restart, no_push(),
    )
    outcome = Outcome(int(code))
    if outcome != Outcome.COMPLETED:
        return outcome, np.full(10, np.nan), math.nan, math.nan
    return outcome, x_end[:10].copy(), float(t), float(table[0, hy.T_SD1])


def jacobian(problem: Problem, z: np.ndarray, step: float = FD_STEP, rtol: float = RTOL,
             atol: float = ATOL):
    """DP(z) by central differences with steps ``step * max(1, |z_j|)``; returns (J, outcome)."""
    n = len(z)
    J = np.empty((n, n))
    for j in range(n):
        h = step * max(1.0, abs(z[j]))
        zp = z.copy()
        zm = z.copy()
        zp[j] += h
        zm[j] -= h
        op, fp, _, _ = step_map(problem, zp, rtol, atol)
        om, fm, _, _ = step_map(problem, zm, rtol, atol)
        if op != Outcome.COMPLETED:
            return None, op
        if om != Outcome.COMPLETED:
            return None, om
        J[:, j] = (fp - fm) / (2.0 * h)
    return J, Outcome.COMPLETED


def _sorted_eig(J: np.ndarray) -> np.ndarray:
    ev = np.linalg.eigvals(J)
    return ev[np.argsort(-np.abs(ev), kind="stable")]


def floquet(cfg: "Config | Problem", fd_step: float = FD_STEP,
            rtol: float = RTOL, atol: float = ATOL, tol: float = NEWTON_TOL,
            max_iter: int = NEWTON_MAXITER) -> FloquetResult:
    """Newton on z = P(z) from the reduced cycle, then the multipliers of DP at the fixed point.

    Raises :class:`copwalk.outcomes.NoCycleError` when the reduced model has no cycle to start from,
    :class:`copwalk.problem.ProblemError` for an inadmissible path.
    """
    problem = cfg if isinstance(cfg, Problem) else Problem.from_config(cfg)
    cycle = problem.cycle
    fixed_point, slope = cycle.fixed_point, cycle.slope
    if not math.isfinite(fixed_point):
        from copwalk.outcomes import NoCycleError

        raise NoCycleError("the reduced return map has no fixed point to start Newton from")
    q0, d1, _ = problem.reference.point(0.0)
    z = np.concatenate([q0, d1 * fixed_point / problem.alpha])
    outcome = Outcome.COMPLETED
    converged = False
    residual = math.nan
    iterations = 0
    J = None
    for iterations in range(max_iter + 1):
        outcome, pz, _, _ = step_map(problem, z, rtol, atol)
        if outcome != Outcome.COMPLETED:
            break
        r = pz - z
        residual = float(np.max(np.abs(r)))
        if residual <= tol:
            converged = True
            break
        if iterations == max_iter:
            break
        J, outcome = jacobian(problem, z, fd_step, rtol, atol)
        if J is None:
            break
        try:
            dz = np.linalg.solve(J - np.eye(len(z)), -r)
        except np.linalg.LinAlgError:
            break
        z = z + dz
    nan10 = np.full(10, np.nan)
    nan_mat = np.full((10, 10), np.nan)
    result = dict(
        converged=converged, outcome=outcome, fixed_state=z.copy(), sdot_start=math.nan, sdot_end=math.nan,
        period=math.nan, multipliers=nan10.astype(complex), multipliers_half=nan10.astype(complex),
        jacobian=nan_mat, jacobian_half=nan_mat, fd_step=fd_step, fd_change=math.nan,
        dominant_change=math.nan, newton_iterations=iterations, residual=residual,
        reduced_fixed_point=float(fixed_point), reduced_slope=float(slope), law=problem.law.code, rtol=rtol,
        atol=atol, config_yaml=to_yaml(problem.config),
    )
    if converged:
        outcome, _, period, sdot_end = step_map(problem, z, rtol, atol)
        J, outcome = jacobian(problem, z, fd_step, rtol, atol)
        Jh, outcome_h = jacobian(problem, z, 0.5 * fd_step, rtol, atol)
        if J is not None and Jh is not None:
            ev = _sorted_eig(J)
            evh = _sorted_eig(Jh)
            x0 = problem.state(z[:5], z[5:10], 0.0)
            result.update(
                sdot_start=float(x0[cl.X_SD]), sdot_end=sdot_end, period=period, multipliers=ev,
                multipliers_half=evh, jacobian=J, jacobian_half=Jh,
                fd_change=float(np.max(np.abs(J - Jh)) / max(np.max(np.abs(J)), 1e-300)),
                dominant_change=float(abs(ev[0] - evh[0])),
            )
        else:
            result.update(converged=False, outcome=outcome if J is None else outcome_h)
    return FloquetResult(**result)
