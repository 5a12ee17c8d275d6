"""The gait sensitivity norm (Hobbelen & Wisse, IEEE T-RO 2007) of the full-order cycle.

Around the periodic orbit z* on the post-impact section, one step is linear to first order:

    z_{k+1} - z* = A (z_k - z*) + B d_k        (A = DP(z*), the monodromy)
    y_k          = C (z_k - z*) + D d_k        (the gait indicators of step k)

with d_k the disturbances met during step k and y_k that step's indicators. For white disturbances
of unit variance (one step to the next independent), the variance of the indicators summed over
all later steps is the H2 norm of (A, B, C, D):

    GSN^2 = trace(C P C^T + D D^T),   P = A P A^T + B B^T       (discrete Lyapunov equation)

which is also sum_k |y_k|^2 after one unit disturbance at step 0 (the norm's definition by H&W).
``scipy.linalg.solve_discrete_lyapunov`` solves for P exactly; no series is truncated.

Disturbances (columns of B and D, each per unit; all exact tangents of the hybrid integrator):

* ``ground``: the landing surface of the step's impact a unit higher (m): the guard's saltation
  (copwalk.core.resets.impact_tangents);
* ``push_x``, ``push_z``: an impulse at the hip (N s, forward and upward) at phase s = PUSH_PHASE,
  the velocity jump M^-1 J^T located as an event (copwalk.core.resets.apply_push);
* ``ankle_torque``: a constant offset of the plant's stance-ankle torque over the step (N m), which
  the controller does not know of; by the foot's balance (9) it moves the CoP by -1/R_z per N m
  (about -2.5 mm for this robot): the CoP offset. Its column is forced by df/dp
  (copwalk.core.variational.field).

Indicators (rows of C and D): the step length (m), the step time (s) and sdot_k(1) (1/s), from the
linearisation at each impact (copwalk.core.hybrid L_*). The norms are given per disturbance (over the
three indicators) and per (indicator, disturbance) pair, in the indicators' units per unit of the
disturbance; the three are in different units, so the user sees the pair table too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from copwalk.analysis.floquet import (ATOL, CHECK_FACTOR, RTOL, N_SECTION, FloquetResult, floquet, one_step,
                                     section_embedding, two_decade_change)
from copwalk.core import hybrid as hy
from copwalk.core.resets import PUSH_HIP
from copwalk.core.variational import N_V
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

PUSH_PHASE = 0.5
DISTURBANCES = ("ground", "push_x", "push_z", "ankle_torque")
DISTURBANCE_UNITS = {"ground": "m", "push_x": "N s", "push_z": "N s", "ankle_torque": "N m"}
INDICATORS = ("step_length", "step_time", "sdot_end")
INDICATOR_UNITS = {"step_length": "m", "step_time": "s", "sdot_end": "1/s"}
_LIN_ROW = {"step_length": hy.L_LENGTH, "step_time": hy.L_TIME, "sdot_end": hy.L_SDOT}


@dataclass(frozen=True)
class GaitSensitivity:
    """The gait sensitivity norm of a full-order cycle, per disturbance and per indicator."""

    outcome: Outcome  # COMPLETED, or why the linearisation could not be taken (e.g. an unstable cycle)
    disturbances: tuple[str, ...]
    indicators: tuple[str, ...]
    norm: np.ndarray  # (n_dist,) GSN of each disturbance over the indicators
    pair: np.ndarray  # (n_ind, n_dist) H2 norm of each indicator's response to each disturbance
    error: np.ndarray  # (n_dist,) accuracy estimate: the larger change over two decades (gait_sensitivity)
    spectral_radius: float  # of A; the norm is finite only below 1
    A: np.ndarray  # (10, 10)
    B: np.ndarray  # (10, n_dist)
    C: np.ndarray  # (n_ind, 10)
    D: np.ndarray  # (n_ind, n_dist)

    def summary(self) -> dict:
        num = lambda v: float(v) if math.isfinite(float(v)) else None  # noqa: E731
        return {
            "gsn_outcome": self.outcome.label,
            "gsn": {d: num(v) for d, v in zip(self.disturbances, self.norm)},
            "gsn_error": {d: num(v) for d, v in zip(self.disturbances, self.error)},
            "gsn_pairs": {i: {d: num(self.pair[r, c]) for c, d in enumerate(self.disturbances)}
                          for r, i in enumerate(self.indicators)},
            "gsn_spectral_radius": num(self.spectral_radius),
        }


def linearised_step(problem: Problem, z: np.ndarray, rtol: float = RTOL, atol: float = ATOL):
    """(outcome, A (10, 10), B (10, 4), C (3, 10), D (3, 4)) of the step from the section state z, the
    disturbances and indicators in the order of DISTURBANCES and INDICATORS."""
    columns = np.zeros((N_V, N_SECTION + 3))
    columns[:, :N_SECTION] = section_embedding(problem)
    push = np.zeros(hy.N_PU)
    push[hy.PU_STEP] = 1.0
    push[hy.PU_S] = PUSH_PHASE
    push[hy.PU_POINT] = PUSH_HIP
    push[hy.PU_COL] = N_SECTION  # the zero impulse's unit responses land in columns 10 (x) and 11 (z)
    push[hy.PU_FORCED] = N_SECTION + 2  # column 12: the ankle-torque offset
    outcome, _, tangents, _, _, lin, gcol, _ = one_step(problem, z, columns, rtol, atol, push)
    if outcome != Outcome.COMPLETED:
        return outcome, None, None, None, None
    A = tangents[:N_SECTION, :N_SECTION]
    B = np.column_stack([gcol[:N_SECTION], tangents[:N_SECTION, N_SECTION:N_SECTION + 3]])
    rows = [_LIN_ROW[i] for i in INDICATORS]
    C = lin[rows, :N_SECTION]
    D = np.column_stack([lin[rows, -1], lin[rows, N_SECTION:N_SECTION + 3]])
    return outcome, A, B, C, D


def h2_pairs(A, B, C, D) -> np.ndarray:
    """(n_ind, n_dist) H2 norms: for disturbance j, diag(C P_j C^T) + D[:, j]^2, P_j = A P_j A^T + b_j b_j^T."""
    pair = np.empty((C.shape[0], B.shape[1]))
    for j in range(B.shape[1]):
        b = B[:, j:j + 1]
        P = scipy.linalg.solve_discrete_lyapunov(A, b @ b.T)
        pair[:, j] = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", C, P, C) + D[:, j] ** 2, 0.0))
    return pair


def norms_at(problem: Problem, z: np.ndarray, rtol: float, atol: float):
    """The GSN per disturbance from the linearised step at these tolerances (None if the step failed)."""
    outcome, *abcd = linearised_step(problem, z, rtol, atol)
    return np.sqrt(np.sum(h2_pairs(*abcd) ** 2, axis=0)) if outcome == Outcome.COMPLETED else None


def gait_sensitivity(source, fl: FloquetResult | None = None, rtol: float = RTOL,
                     atol: float = ATOL) -> GaitSensitivity:
    """The GSN at the full-order cycle of ``source`` (Config or Problem); ``fl`` is its Floquet result
    if already computed (else found here)."""
    problem = source if isinstance(source, Problem) else Problem.from_config(source)
    n_d, n_i = len(DISTURBANCES), len(INDICATORS)
    nan_result = dict(disturbances=DISTURBANCES, indicators=INDICATORS, norm=np.full(n_d, np.nan),
                      pair=np.full((n_i, n_d), np.nan), error=np.full(n_d, np.nan), spectral_radius=math.nan,
                      A=np.full((10, 10), np.nan), B=np.full((10, n_d), np.nan), C=np.full((n_i, 10), np.nan),
                      D=np.full((n_i, n_d), np.nan))
    if getattr(problem.config.path, "toe_roll", None) is not None:  # the linearised step is the numba loop's
        return GaitSensitivity(outcome=Outcome.INVALID, **nan_result)  # (no contact modes): not built, no numbers
    fl = fl if fl is not None else floquet(problem, rtol=rtol, atol=atol)
    if not fl.converged:
        return GaitSensitivity(outcome=fl.outcome if fl.outcome != Outcome.COMPLETED else Outcome.NO_CYCLE,
                               **nan_result)
    z = fl.fixed_state
    # as the Floquet multipliers (analysis.floquet): the run 10x tighter than asked is reported, the
    # estimate is the larger change over the two decades looser than it (the asked run and one 10x looser)
    outcome, A, B, C, D = linearised_step(problem, z, rtol / CHECK_FACTOR, atol / CHECK_FACTOR)
    if outcome != Outcome.COMPLETED:
        return GaitSensitivity(outcome=outcome, **nan_result)
    radius = float(np.max(np.abs(np.linalg.eigvals(A))))
    nan_result.update(A=A, B=B, C=C, D=D, spectral_radius=radius)
    if not radius < 1.0:  # no stationary variance: the cycle is unstable
        nan_result.update(norm=np.full(n_d, np.inf), pair=np.full((n_i, n_d), np.inf))
        return GaitSensitivity(outcome=Outcome.UNSTABLE, **nan_result)
    pair = h2_pairs(A, B, C, D)
    norm = np.sqrt(np.sum(pair ** 2, axis=0))
    error = np.full(n_d, np.nan)
    check = norms_at(problem, z, rtol, atol)
    if check is not None:
        coarse = norms_at(problem, z, rtol * CHECK_FACTOR, atol * CHECK_FACTOR)
        error = two_decade_change(norm, check, coarse, np.abs)
    nan_result.update(norm=norm, pair=pair, error=error)
    return GaitSensitivity(outcome=Outcome.COMPLETED, **nan_result)
