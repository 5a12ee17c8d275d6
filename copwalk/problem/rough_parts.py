"""The reduced rough-ground map's parts that are not the map (copwalk.problem.rough): the correction's
coefficients, the tables' points, what a height fixes (:class:`Landing`), the landing root's errors, the
model's refusal, and the compiled batch's steps from the section (:func:`section_rows`)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from copwalk.core import rough_groups as rg
from copwalk.core import rough_landing as rl
from copwalk.core import status
from copwalk.core import zd_table as zt

# Bernstein B_0^4 = (1-x)^4, B_1^4 = 4 x (1-x)^3 in monomials of x
_B0 = np.array([1.0, -4.0, 6.0, -4.0, 1.0])
_B1 = np.array([0.0, 4.0, -12.0, 12.0, -4.0])
_POWERS = np.arange(5)


def correction_coeffs(e0: np.ndarray, e1: np.ndarray, s_c: float) -> np.ndarray:
    """Monomial coefficients in s (5, 5) of q_c = e0 B_0^4 + (e0 + s_c e1 / 4) B_1^4 in sigma = s / s_c:
    q_c = (1 - sigma)^3 (e0 (1 + 3 sigma) + s_c e1 sigma)."""
    b0 = np.asarray(e0, float)
    b1 = b0 + 0.25 * s_c * np.asarray(e1, float)
    # np.outer's own products (a per-height cost of the chain: no temporaries beyond these)
    c = b0[:, None] * _B0
    c += b1[:, None] * _B1
    return c / s_c ** _POWERS


def _points(knots: np.ndarray) -> np.ndarray:
    """A table's points on ``knots``: each interval's start, middle and end."""
    a, b = knots[:-1], knots[1:]
    pts = np.empty(3 * a.shape[0])
    pts[0::3] = a
    pts[1::3] = 0.5 * (a + b)
    pts[2::3] = b
    return pts


def corrected_coeffs(coeffs: np.ndarray, e0: np.ndarray, e1: np.ndarray, s_c: float) -> np.ndarray:
    """The corrected path q^d + q_c on [0, s_c] as monomial coefficients (5, max(n, 5))."""
    n = max(coeffs.shape[1], 5)
    out = np.zeros((5, n))
    out[:, : coeffs.shape[1]] += coeffs
    out[:, :5] += correction_coeffs(e0, e1, s_c)
    return np.ascontiguousarray(out)


class Landing(NamedTuple):
    """What a foothold height h fixes, whatever sdot: the landing, the impact's ratio, the corrected table."""

    code: int  # status.COMPLETED, or SCUFF / GUARD_MISSED where the swing foot ends the first step
    s_land: float  # s* (or where the first step ends)
    rows: int  # rows of the nominal table from the section up to the last knot <= s_land
    tail: np.ndarray  # (3, N_COLS) rows of [that knot, s_land] (0 rows if s_land is a knot)
    ratio: float  # sdot+ / sdot-
    code2: int  # status.COMPLETED, or SCUFF where the swing foot meets the next foothold before the section
    s_end2: float  # the section, or that scuff's s
    corr: np.ndarray  # table of the corrected path over [0, min(s_c, s_end2)] (0 rows where ``affine`` holds it)
    corr_coeffs: np.ndarray
    mid: tuple  # (rows of the nominal table from s_c, tail) up to s_end2, or None if s_end2 <= s_c
    affine: np.ndarray | None = None  # law 1's closed-form record of the corrected stretch (copwalk.core.zd_affine)
    # what a step on ``corr`` is given for its rows between table points: ``corr_coeffs``, or the interpolated
    # table's ChebRows (copwalk.core.zd_cheb_table: law 2's)
    corr_path: object = None

    @property
    def corr_step_path(self):
        return self.corr_coeffs if self.corr_path is None else self.corr_path


def _check_root(flag: int, x: float) -> None:
    """scipy's brentq's errors where the landing's root failed (a NaN guard, no convergence)."""
    if flag == rl.B_NAN:
        raise ValueError(f"the function is NaN at {x!r}")
    if flag == rl.B_NOT_CONVERGED:
        raise RuntimeError(f"the landing's root failed to converge after 100 iterations, value is {x!r}")
    if flag == rl.B_SIGN:
        raise ValueError("f(a) and f(b) must have different signs")


def refusal_of(cfg, section: float | None = None) -> tuple[str, str] | None:
    """(key, why) the reduced rough-ground model is not the full-order motion of ``cfg`` (None: it is)."""
    if getattr(cfg.path, "toe_roll", None) is not None:
        return ("path.toe_roll", "mfpt.model=reduced has no toe-rotation sub-phase (the full-order plant's "
                "rough-ground guards have none either): a flat-foot gait only")
    if cfg.control.correction != "bezier":
        return ("control.correction", f"mfpt.model=reduced needs control.correction=bezier (got "
                f"{cfg.control.correction!r}): without the post-impact correction the full-order motion leaves "
                "the path after an impact on uneven ground, and the reduced model is not it")
    sec = float(cfg.mfpt.section if section is None else section)
    if cfg.control.blend > sec:
        return ("control.blend", f"s_c = {cfg.control.blend:g} must be <= mfpt.section = {sec:g} for the reduced "
                "model (the state at the section is then on the nominal path, sdot alone)")
    return None


def section_rows(rm, uniq: np.ndarray) -> np.ndarray:
    """The rows of the distinct sdots ``uniq`` in the map ``rm``'s compiled batch's :class:`rough_groups.Sections`,
    the new ones' steps from the section made together (:func:`section_steps`) and recorded (the table grows by
    doubling)."""
    new = [sd for sd in uniq.tolist() if sd not in rm._sec_rows]
    for sdot, (code, done, zetas, slip) in zip(new, section_steps(rm, new)):
        row = len(rm._sec_rows)
        sec = rm._sec
        if sec is None or row >= sec.code.shape[0]:  # (done <= the table's intervals: the width)
            cap = max(64, 2 * row)
            grown = rg.Sections(np.zeros(cap, np.int64), np.zeros(cap, np.int64), np.full(cap, -1, np.int64),
                                np.full((cap, rm.post.shape[0] // 3), np.nan))
            if sec is not None:
                for a, b in zip(grown, sec):
                    a[:row] = b[:row]
            sec = rm._sec = grown
        sec.code[row], sec.done[row], sec.slip[row] = code, done, -1 if slip is None else slip
        sec.zetas[row, :done] = zetas
        rm._sec_rows[sdot] = row
    return np.array([rm._sec_rows[sd] for sd in uniq.tolist()], dtype=np.int64)


def section_steps(rm, sdots: list) -> list:
    """The map ``rm``'s :meth:`RoughMap._section_step` of each of ``sdots``, bit for bit: without a friction limit
    (which reads the recorded rows) by the zero dynamics' batch, sdot at its intervals' ends (zd_laws.step_batch's
    ``ends``, the recorded step's RC_SDOT there)."""
    if rm.mu < math.inf or len(sdots) < 2:
        return [rm._section_step(sd) for sd in sdots]
    sd0 = np.array(sdots, dtype=float)
    n = sd0.shape[0]
    codes, s_ev = np.empty(n, dtype=np.int64), np.empty(n)
    ends = np.full((n, rm.post.shape[0] // 3), np.nan)
    rm._batch(rm.post, rm.lp, 0.5 * sd0 * sd0, rm.l_min, rm.l_max, rm.p, rm.coeffs, rm.cop, codes, s_ev, np.empty(n),
              np.empty(n), ends)
    s_end = rm.post[2::3, zt.C_S]
    out = []
    for code, s_e, sd in zip(codes.tolist(), s_ev.tolist(), ends):
        # the intervals that ended before the event (a take-off is found after its interval's rows)
        done = len(sd) if code == status.COMPLETED else int(np.count_nonzero(np.isfinite(sd) & (s_end < s_e)))
        out.append((code, done, 0.5 * sd[:done] ** 2, None))
    return out
