"""Full-order periodic orbit and its Floquet multipliers (the full model's counterpart of Delta).

The Poincare section is the start of a step: s = 0 right after an impact, state z = (q, dq) in the
new labels (10 numbers; sdot is the least-squares projection of dq on q'(0), as after every impact).
P(z) simulates one step of the full-order closed loop (:mod:`copwalk.core.hybrid`) on the plant,
applies the impact map and relabels. A periodic gait is a fixed point z* = P(z*).

``method="monodromy"`` (the default) integrates the variational equations along the step
(:mod:`copwalk.core.variational`) with the saltation matrices of law 2's switches and of the impact
(:mod:`copwalk.core.resets`): DP(z) comes exact (to the integration tolerance), Newton with it finds
z*, and the multipliers are the eigenvalues of DP computed again at 10x tighter tolerances. Each
has an accuracy estimate through the eigenvalue's condition number: the larger change of DP over
the two decades of tolerance looser than the reported run (from 10x looser than asked to the asked
ones, and from those to the reported ones). One decade's change is no bound: the integrator's error
need not fall with its tolerance over a single decade (law 2 at K_vs = 20 and rtol 1e-11: the
reported multiplier's error was 1.06x that change; tools/estimate_scan.py). ``method="fd"``
differences P by central differences instead (a cross-check only: near law 2's switches the
differences straddle a kink and depend on their step).

Because P(z) always lies on the impact surface, DP has rank at most 9 and one multiplier is ~0; the
tracking errors die out within a step (finite-time controller), so with a perfect model the others
are ~0 too and the dominant multiplier is the slope Delta of the reduced return map.

>>> from copwalk.analysis.floquet import floquet
>>> fl = floquet(load_config())
>>> fl.multipliers[0], fl.reduced_slope, fl.multiplier_error[0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from copwalk.analysis.correction import correction_summary
from copwalk.analysis.joints import JointReport, limits_of, recorded_range
from copwalk.analysis.simulate import no_push, run
from copwalk.config import to_yaml
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core import step_table as st
from copwalk.core.variational import N_V
from copwalk.outcomes import NoCycleError, Outcome
from copwalk.problem import Problem

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config

RTOL = 1e-12  # integrator tolerances of the one-step map
ATOL = 1e-12
CHECK_FACTOR = 10.0  # monodromy: the reported DP runs at tolerances this much tighter, the asked ones are the check
FD_STEP = 1e-6  # central-difference step, relative to max(1, |z_j|) (method "fd")
NEWTON_TOL = 1e-9  # max |P(z) - z| at convergence
NEWTON_MAXITER = 12
N_SECTION = 10  # z = (q, dq)
METHODS = ("monodromy", "fd")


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
    multipliers_half: np.ndarray  # the check: fd, half the difference step; monodromy, the asked tolerances
    jacobian: np.ndarray  # (10, 10) DP(z*) (monodromy: at rtol, atol / CHECK_FACTOR)
    jacobian_half: np.ndarray  # DP(z*) of the check
    fd_step: float  # fd: the difference step; monodromy: NaN
    fd_change: float  # max |J - J_check| / max |J|
    dominant_change: float  # |lambda_1 - lambda_1 of the check|
    newton_iterations: int
    residual: float  # max |P(z*) - z*|
    reduced_fixed_point: float  # the reduced model's sdot_c(1), 1/s
    reduced_slope: float  # Delta of the reduced return map
    law: int = 1
    rtol: float = RTOL
    atol: float = ATOL
    config_yaml: str = field(default="", repr=False)
    method: str = "fd"  # how DP was computed (files written before 0.2 hold "fd")
    multiplier_error: np.ndarray = field(default_factory=lambda: np.zeros(0))  # accuracy estimate of each
    joint_range: np.ndarray | None = None  # (5, 2) deg: q over the recorded cycle step (None: not available)
    joint_limits: np.ndarray | None = None  # (5, 2) deg: robot.joint_limits (None: not set)

    @property
    def joints(self) -> JointReport:
        """The full-order cycle's recorded joint range against robot.joint_limits (as simulate reports
        its run's); not available without a converged cycle, nor for a result read back from a file."""
        return JointReport(self.joint_range, self.joint_limits, unavailable="no full-order cycle recorded")

    @property
    def dominant(self) -> complex:
        return complex(self.multipliers[0]) if len(self.multipliers) else complex(math.nan)

    def summary(self) -> dict:
        mult = [[float(v.real), float(v.imag)] for v in self.multipliers]
        return {
            "floquet_method": self.method,
            "floquet_converged": bool(self.converged),
            "floquet_outcome": self.outcome.label,
            "floquet_multipliers": mult,
            "floquet_multiplier_error": [_num(v) for v in self.multiplier_error],
            "floquet_dominant": _num(self.dominant.real),
            "floquet_dominant_abs": _num(abs(self.dominant)),
            "floquet_sdot_end": _num(self.sdot_end),
            "floquet_period": _num(self.period),
            "floquet_fd_change": _num(self.fd_change),
            "floquet_residual": _num(self.residual),
            "reduced_slope": _num(self.reduced_slope),
            **{f"floquet_{k}": v for k, v in self.joints.summary().items()},
        } | correction_summary(self.config_yaml)  # nothing at the default


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def section_embedding(problem: Problem) -> np.ndarray:
    """(N_V, 10) d x(0) / d z of the section: q and dq as given, s = 0, sdot the projection of dq on
    q'(0)."""
    E = np.zeros((N_V, N_SECTION))
    E[:10, :10] = np.eye(10)
    d1 = np.real(problem.reference.coeffs[:, 1])
    E[11, 5:10] = d1 / (d1 @ d1)
    return E


def one_step(problem: Problem, z: np.ndarray, columns: np.ndarray | None = None, rtol: float = RTOL,
             atol: float = ATOL, push: np.ndarray | None = None):
    """One step of the full-order loop from the section state z = (q, dq), with tangent ``columns``
    (N_V, k) carried along (None: none).

    Returns (outcome, P(z) (10,), the tangent columns after the impact (N_V, k), duration,
    sdot_k(1), linearisation at the impact (hy.N_L, k + 1), post-impact tangent of a unit ground rise
    (N_V,), tangent error estimate); P(z) is NaN if the step failed.
    """
    z = np.asarray(z, dtype=np.float64)
    k = 0 if columns is None else columns.shape[1]
    x0 = problem.state(z[:5], z[5:10], 0.0)
    y0 = np.concatenate([x0, np.zeros(0) if columns is None else np.asarray(columns, float).T.ravel()])
    code, t, _, _, y_end, _, table, _, _, lin, gcol, tan_err = hy.simulate_steps(
        y0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.closed_loop_lp,
        problem.ctrl, 1, rtol, atol, problem.config.sim.max_time, False, k, np.zeros(1), problem.restart,
        no_push() if push is None else push, *hy.tangent_work(k),
    )
    outcome = Outcome(int(code))
    if outcome != Outcome.COMPLETED:
        nan = math.nan
        return outcome, np.full(10, nan), np.full((N_V, k), nan), nan, nan, lin[0], gcol[0], nan
    tangents = y_end[cl.N_X:].reshape(k, N_V).T.copy()
    return (outcome, y_end[:10].copy(), tangents, float(t), float(table[0, st.T_SD1]), lin[0], gcol[0],
            float(tan_err))


def step_map(problem: Problem, z: np.ndarray, rtol: float = RTOL, atol: float = ATOL):
    """One step of the full-order loop from z = (q, dq): (outcome, P(z) (10,), duration, sdot_k(1))."""
    outcome, pz, _, period, sdot_end, *_ = one_step(problem, z, None, rtol, atol)
    return outcome, pz, period, sdot_end


def monodromy(problem: Problem, z: np.ndarray, rtol: float = RTOL, atol: float = ATOL):
    """(DP(z) (10, 10) from the variational equations, outcome, P(z))."""
    outcome, pz, tangents, *_ = one_step(problem, z, section_embedding(problem), rtol, atol)
    if outcome != Outcome.COMPLETED:
        return None, outcome, pz
    return tangents[:10, :], outcome, pz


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


def two_decade_change(reported, check, coarse, size):
    """The accuracy estimate's change: ``size`` of (reported - check), or, with the run 10x looser than
    the check (``coarse``, None if it failed or was not made), the larger of that and of (check - coarse)."""
    change = size(reported - check)
    return change if coarse is None else np.maximum(change, size(check - coarse))


def sorted_eig(J: np.ndarray):
    """Eigenvalues by decreasing modulus, with each one's condition number 1 / |y^H x| (unit left and
    right eigenvectors y, x): a change dJ moves eigenvalue i by about cond_i |dJ|."""
    ev, left, right = scipy.linalg.eig(J, left=True, right=True)
    order = np.argsort(-np.abs(ev), kind="stable")
    ev, left, right = ev[order], left[:, order], right[:, order]
    cond = np.empty(len(ev))
    for i in range(len(ev)):
        x = right[:, i] / np.linalg.norm(right[:, i])
        y = left[:, i] / np.linalg.norm(left[:, i])
        d = abs(np.vdot(y, x))
        cond[i] = 1.0 / d if d > 0.0 else math.inf
    return ev, cond


def cycle_joint_range(problem: Problem, z: np.ndarray) -> np.ndarray | None:
    """(5, 2) deg: the joints' range over one recorded full-order step from the section state z (the
    cycle's, at the simulation's tolerances, as ``copwalk simulate`` records a run); None if it fails."""
    sim = run(problem, steps=1, record=True, x0=problem.state(z[:5], z[5:10], 0.0))
    return recorded_range(sim.q) if sim.outcome == Outcome.COMPLETED else None


def newton_cycle(step, z: np.ndarray, tol: float = NEWTON_TOL, max_iter: int = NEWTON_MAXITER):
    """Newton on z = P(z) from z: ``step(z)`` gives (status, P(z) or None if the step failed, derivative),
    ``derivative()`` gives (DP(z) or None, status) and is called only when another iteration follows.
    Returns (z, converged, residual max |P(z) - z|, iterations, the last status)."""
    converged, residual, iterations, status = False, math.nan, 0, None
    for iterations in range(max_iter + 1):
        status, pz, derivative = step(z)
        if pz is None:
            break
        r = pz - z
        residual = float(np.max(np.abs(r)))
        if residual <= tol:
            converged = True
            break
        if iterations == max_iter:
            break
        J, status = derivative()
        if J is None:
            break
        try:
            dz = np.linalg.solve(J - np.eye(len(z)), -r)
        except np.linalg.LinAlgError:
            break
        z = z + dz
    return z, converged, residual, iterations, status


def floquet(cfg: "Config | Problem", method: str = "monodromy", fd_step: float = FD_STEP,
            rtol: float = RTOL, atol: float = ATOL, tol: float = NEWTON_TOL,
            max_iter: int = NEWTON_MAXITER) -> FloquetResult:
    """Newton on z = P(z) from the reduced cycle, then the multipliers of DP at the fixed point.

    Raises :class:`copwalk.outcomes.NoCycleError` when the reduced model has no cycle to start from,
    :class:`copwalk.problem.ProblemError` for an inadmissible path.
    """
    if method not in METHODS:
        raise ValueError(f"method {method!r}: expected one of {', '.join(METHODS)}")
    problem = cfg if isinstance(cfg, Problem) else Problem.from_config(cfg)
    cycle = problem.cycle
    fixed_point, slope = cycle.fixed_point, cycle.slope
    if not math.isfinite(fixed_point):
        raise NoCycleError("the reduced return map has no fixed point to start Newton from")
    q0, d1, _ = problem.reference.point(0.0)
    z = np.concatenate([q0, d1 * fixed_point / problem.alpha])
    derivative = (lambda zz: monodromy(problem, zz, rtol, atol)[:2]) if method == "monodromy" else (
        lambda zz: jacobian(problem, zz, fd_step, rtol, atol))

    def step(zz):
        outcome, pz, _, _ = step_map(problem, zz, rtol, atol)
        return outcome, (pz if outcome == Outcome.COMPLETED else None), lambda: derivative(zz)

    z, converged, residual, iterations, outcome = newton_cycle(step, z, tol, max_iter)
    nan10 = np.full(10, np.nan)
    nan_mat = np.full((10, 10), np.nan)
    result = dict(
        converged=converged, outcome=outcome, fixed_state=z.copy(), sdot_start=math.nan, sdot_end=math.nan,
        period=math.nan, multipliers=nan10.astype(complex), multipliers_half=nan10.astype(complex),
        jacobian=nan_mat, jacobian_half=nan_mat, fd_step=fd_step if method == "fd" else math.nan,
        fd_change=math.nan, dominant_change=math.nan, newton_iterations=iterations, residual=residual,
        reduced_fixed_point=float(fixed_point), reduced_slope=float(slope), law=problem.law.code, rtol=rtol,
        atol=atol, config_yaml=to_yaml(problem.config), method=method, multiplier_error=nan10.copy(),
        joint_limits=limits_of(problem.config.robot),
    )
    if converged:
        outcome, _, period, sdot_end = step_map(problem, z, rtol, atol)
        if method == "monodromy":
            # the tighter run is reported, the asked one and one 10x looser are the checks (module docstring)
            J, outcome, _ = monodromy(problem, z, rtol / CHECK_FACTOR, atol / CHECK_FACTOR)
            Jh, outcome_h, _ = monodromy(problem, z, rtol, atol)
            Jc = monodromy(problem, z, rtol * CHECK_FACTOR, atol * CHECK_FACTOR)[0]
        else:
            J, outcome = jacobian(problem, z, fd_step, rtol, atol)
            Jh, outcome_h = jacobian(problem, z, 0.5 * fd_step, rtol, atol)
            Jc = None
        if J is not None and Jh is not None:
            ev, cond = sorted_eig(J)
            evh, _ = sorted_eig(Jh)
            change = two_decade_change(J, Jh, Jc, lambda d: np.linalg.norm(d, 2))
            x0 = problem.state(z[:5], z[5:10], 0.0)
            result.update(
                joint_range=cycle_joint_range(problem, z),
                sdot_start=float(x0[cl.X_SD]), sdot_end=sdot_end, period=period, multipliers=ev,
                multipliers_half=evh, jacobian=J, jacobian_half=Jh,
                fd_change=float(np.max(np.abs(J - Jh)) / max(np.max(np.abs(J)), 1e-300)),
                dominant_change=float(abs(ev[0] - evh[0])), multiplier_error=cond * change,
            )
        else:
            result.update(converged=False, outcome=outcome if J is None else outcome_h)
    return FloquetResult(**result)
