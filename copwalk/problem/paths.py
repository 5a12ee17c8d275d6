"""Path types: the kinds of reference path q^d(s) a configuration can give (the ``path`` section).

Every kind ends in the same thing the kernels read, one polynomial in s per joint (``coeffs[i, k]``
multiplies s**k, :mod:`copwalk.core.path`), impact invariant in the sense of eq. (15):
q^d(0) = E q^d(1) and dq^d(0)/ds = alpha E Delta(q^d(1)) dq^d(1)/ds, so that a perfectly tracked step
lands on the path again with sdot_{k+1}(0) = sdot_k(1) / alpha.

How to add a path type (the contract; :class:`PathType` raises until each hook is given):

1. subclass :class:`PathType` with its ``name`` (the value that selects it) and ``keys`` (the
   ``path.*`` keys it reads), and implement :meth:`PathType.construct` (the polynomial and alpha on
   the controller's robot ``p``, in ``p``'s dtype so that complex-step derivatives pass through) and
   :meth:`PathType.describe` (one line for summaries);
2. :func:`register` an instance;
3. give its keys in :class:`copwalk.config.PathConfig`.

Nothing else branches on the path type: :func:`copwalk.problem.reference.build_reference` asks
:func:`path_type_of`, which refuses an unknown kind. ``tests/problem/test_path_contract.py`` runs the
same checks on every registered type and on a test-only one.

The Bezier form of the field's tools (Westervelt et al., *Feedback Control of Dynamic Bipedal Robot
Locomotion*, 2007, Sect. 6.2; FROST) is q^d(s) = sum_k C(M, k) s^k (1 - s)^(M - k) c_k on s in [0, 1],
with M + 1 control points c_k per joint. :func:`bezier_to_monomial` and :func:`monomial_to_bezier`
convert exactly (integer matrices); :func:`complete_bezier` makes a Bezier path impact invariant the
way eq. (15) makes the paper's; :func:`hzd_to_bezier` takes a gait in an HZD tool's output form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from copwalk.core.impact import impact_matrix, relabel
from copwalk.registry import Registry


class PathError(ValueError):
    """The reference path or CoP profile is physically inadmissible (``key``: the config key to blame)."""

    def __init__(self, key: str, problem: str):
        super().__init__(f"{key}: {problem}")
        self.key = key
        self.problem = problem

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import PathConfig


class Constructed(NamedTuple):
    """What a path type gives: the polynomial, and its end exactly as the configuration states it (so
    that the impact checks read the given numbers, not the polynomial's round-off at s = 1)."""

    coeffs: np.ndarray  # (5, n): coeffs[i, k] multiplies s**k
    alpha: object  # eq. (15)
    q_end: np.ndarray  # q^d(1), rad
    dq_end: np.ndarray  # dq^d(1)/ds, rad
    note: str = ""  # what the construction changed or found (a Bezier path's completion), for stderr


class PathType:
    """One kind of reference path. Subclasses set ``name``, ``keys`` and the keys to blame for a bad end
    pose or end velocity, and implement the hooks."""

    name: str = ""
    keys: tuple[str, ...] = ()
    end_key: str = "path"  # the key named when q^d(1) is not a double-support pose
    velocity_key: str = "path"  # the key named when the impact at dq^d(1)/ds is not a walking impact

    def construct(self, p: np.ndarray, path: "PathConfig") -> Constructed:
        """The polynomial (5, n) in s**k, alpha and the end of ``path`` on the robot ``p``, in ``p``'s
        dtype, impact invariant (eq. 15)."""
        raise NotImplementedError(f"path type {self.name!r} does not implement construct")

    def describe(self, path: "PathConfig") -> str:
        """One line naming the path for summaries and titles."""
        raise NotImplementedError(f"path type {self.name!r} does not implement describe")


PATH_TYPES: Registry = Registry("path type")  # name -> PathType


def register(kind: PathType) -> PathType:
    for hook in ("construct", "describe"):
        if getattr(type(kind), hook) is getattr(PathType, hook):
            raise TypeError(f"path type {kind.name!r} does not implement {hook}")
    if not kind.name:
        raise TypeError(f"{type(kind).__name__}: a path type needs a name")
    return PATH_TYPES.register(kind.name, kind)


def path_type_of(path: "PathConfig") -> PathType:
    """The registered type of ``path`` (``path.kind``); an unknown kind is an error, never another one."""
    kind = getattr(path, "kind", FOUR_POINT)
    if kind not in PATH_TYPES:
        raise PathError("path", f"no path type {kind!r} (known: {', '.join(PATH_TYPES)})")
    return PATH_TYPES[kind]


# ---- the Bezier form ------------------------------------------------------------------------------
def bernstein_matrix(degree: int) -> np.ndarray:
    """B with a = B c: monomial coefficients a (of s**j) from Bezier control points c, exact integers."""
    M = int(degree)
    B = np.zeros((M + 1, M + 1))
    for k in range(M + 1):
        for j in range(k, M + 1):
            B[j, k] = math.comb(M, k) * math.comb(M - k, j - k) * (-1) ** (j - k)
    return B


def bezier_to_monomial(ctrl: np.ndarray) -> np.ndarray:
    """(n, M + 1) control points -> (n, M + 1) coefficients of s**k (the kernels' form)."""
    ctrl = np.asarray(ctrl)
    return np.ascontiguousarray(ctrl @ bernstein_matrix(ctrl.shape[1] - 1).T.astype(ctrl.dtype))


def monomial_to_bezier(coeffs: np.ndarray) -> np.ndarray:
    """The inverse of :func:`bezier_to_monomial`: c_k = sum_{j <= k} C(k, j) / C(M, j) a_j."""
    coeffs = np.asarray(coeffs)
    M = coeffs.shape[1] - 1
    inv = np.zeros((M + 1, M + 1))
    for k in range(M + 1):
        for j in range(k + 1):
            inv[k, j] = math.comb(k, j) / math.comb(M, j)
    return np.ascontiguousarray(coeffs @ inv.T.astype(coeffs.dtype))


def elevate(ctrl: np.ndarray) -> np.ndarray:
    """The same curve with one degree more (Bezier degree elevation, exact):
    c'_k = k/(M+1) c_{k-1} + (1 - k/(M+1)) c_k."""
    ctrl = np.asarray(ctrl)
    n, m1 = ctrl.shape
    out = np.zeros((n, m1 + 1), dtype=ctrl.dtype)
    for k in range(m1 + 1):
        w = k / m1
        if k > 0:
            out[:, k] += w * ctrl[:, k - 1]
        if k < m1:
            out[:, k] += (1.0 - w) * ctrl[:, k]
    return out


@dataclass(frozen=True)
class Completion:
    """A Bezier path made impact invariant (or checked, with ``complete`` false)."""

    ctrl: np.ndarray  # (5, M + 1) control points used, rad
    alpha: object  # |q'(0)| along E Delta q'(1), as eq. (15) defines it for the paper's path
    moved_c0: float  # largest change of a c_0 entry, rad (0 when not completed)
    moved_c1: float  # largest change of a c_1 entry, rad
    residual_position: float  # max |c_0 - E c_M|, rad, of the path used
    residual_angle: float  # angle between q'(0) and E Delta(q^d(1)) q'(1), rad, of the path used


def post_impact_direction(p: np.ndarray, q_end: np.ndarray, dq_end: np.ndarray) -> np.ndarray:
    """E Delta(q^d(1)) dq^d(1)/ds (eq. 15 without alpha): the direction the impact sends the path's
    end velocity to."""
    return relabel(impact_matrix(p, q_end) @ dq_end)


def complete_bezier(p: np.ndarray, ctrl: np.ndarray, complete: bool = True) -> Completion:
    """Impact invariance of a Bezier path on the robot ``p`` (controller's model).

    With ``complete``: c_0 = E c_M and c_1 = c_0 + alpha d / M, d = E Delta(c_M) q'(1),
    q'(1) = M (c_M - c_{M-1}); alpha is the least-squares fit of the given c_1 - c_0 to d / M, so a path
    that is invariant already keeps its c_1 and its alpha is eq. (15)'s. Without, the columns are used
    as given and alpha is the same fit, reported beside the residuals.
    """
    ctrl = np.array(ctrl, dtype=np.result_type(np.asarray(ctrl).dtype, p.dtype))
    M = ctrl.shape[1] - 1
    q_end = np.ascontiguousarray(ctrl[:, M])
    dq_end = np.ascontiguousarray(M * (ctrl[:, M] - ctrl[:, M - 1]))
    d = post_impact_direction(p, q_end, dq_end)
    c0 = relabel(q_end)
    given0, given1 = ctrl[:, 0].copy(), ctrl[:, 1].copy()
    if complete:
        v = M * (given1 - c0)
        alpha = (d @ v) / (d @ d)
        ctrl[:, 0] = c0
        ctrl[:, 1] = c0 + alpha * d / M
    else:
        v = M * (given1 - given0)
        alpha = (d @ v) / (d @ d)
    v_used = np.real(M * (ctrl[:, 1] - ctrl[:, 0]))
    dr = np.real(d) / np.linalg.norm(np.real(d))
    along = float(v_used @ dr)
    across = float(np.linalg.norm(v_used - along * dr))  # atan2, not acos: exact near 0
    return Completion(
        ctrl=np.ascontiguousarray(ctrl),
        alpha=alpha,
        moved_c0=float(np.max(np.abs(np.real(ctrl[:, 0] - given0)))),
        moved_c1=float(np.max(np.abs(np.real(ctrl[:, 1] - given1)))),
        residual_position=float(np.max(np.abs(np.real(ctrl[:, 0] - c0)))),
        residual_angle=float(math.atan2(across, along)),
    )


def hzd_to_bezier(H: np.ndarray, c: np.ndarray, theta_plus: float, theta_minus: float, alpha: np.ndarray,
                  T: np.ndarray, t0: np.ndarray) -> np.ndarray:
    """An HZD tool's gait as copwalk's Bezier control points (rad, (5, M + 1)).

    The tool's virtual constraints are y = H q_t - h_d(tau) = 0 with the phase theta = c q_t linear in
    its coordinates q_t, tau = (theta - theta_plus) / (theta_minus - theta_plus) in [0, 1], and
    h_d(tau) = sum_k alpha[:, k] C(M, k) tau^k (1 - tau)^(M - k) (``alpha``: (4, M + 1)). On the
    constraint surface [H; c] q_t = [h_d(tau); theta(tau)], and theta(tau) is the degree-M Bezier curve
    with control points theta_plus + (k / M)(theta_minus - theta_plus) (a line, elevated). Bezier
    curves are affine invariant, so with copwalk's q = T q_t + t0 (a linear map of coordinates) the
    whole path is a Bezier curve of the same degree in s = tau, with control points
    T [H; c]^-1 [alpha_k; theta_k] + t0.
    """
    H = np.atleast_2d(np.asarray(H, dtype=float))
    c = np.asarray(c, dtype=float).reshape(1, -1)
    alpha = np.atleast_2d(np.asarray(alpha, dtype=float))
    M = alpha.shape[1] - 1
    Hbar = np.vstack([H, c])
    if Hbar.shape[0] != Hbar.shape[1] or abs(np.linalg.det(Hbar)) < 1e-12:
        raise ValueError("hzd_to_bezier: [H; c] must be square and invertible (the outputs and the phase "
                         "must determine the configuration)")
    theta = theta_plus + np.arange(M + 1) / M * (theta_minus - theta_plus)
    q_t = np.linalg.solve(Hbar, np.vstack([alpha, theta[None, :]]))
    return np.ascontiguousarray(np.asarray(T, dtype=float) @ q_t + np.asarray(t0, dtype=float).reshape(-1, 1))


def path_coefficients(p: np.ndarray, q_end, dq_end, q_mid, alpha) -> np.ndarray:
    """Coefficients of the five 4th-order polynomials of Sect. 5.1 on the robot ``p``."""
    q_end = np.asarray(q_end)
    dq_end = np.asarray(dq_end)
    q_start = relabel(q_end.astype(p.dtype))
    dq_start = relabel(impact_matrix(p, q_end.astype(p.dtype)) @ dq_end.astype(p.dtype)) * alpha  # eq. (15)
    # rows: q(0), q'(0), q(0.5), q(1), q'(1) in terms of c0..c4
    A = np.array(
        [
            [1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 0.5, 0.25, 0.125, 0.0625],
            [1.0, 1.0, 1.0, 1.0, 1.0],
            [0.0, 1.0, 2.0, 3.0, 4.0],
        ]
    )
    rhs = np.stack([q_start, dq_start, np.asarray(q_mid), q_end, dq_end])
    return np.ascontiguousarray(np.linalg.solve(A, rhs).T)


def hzd_complete(p: np.ndarray, H: np.ndarray, c: np.ndarray, theta_plus: float, theta_minus: float,
                 alpha: np.ndarray, T: np.ndarray, t0: np.ndarray) -> tuple[np.ndarray, float]:
    """The HZD book's impact invariance (Westervelt et al. 2007, Sect. 6.3.2) on copwalk's impact map:
    alpha_0 = H q_t+ and alpha_1 = alpha_0 + (theta_minus - theta_plus) / M H dq_t+ / (c dq_t+), with
    q+ = E q-, dq+ = E Delta(q-) dq-/ds at the gait's end (q = T q_t + t0). The phase stays linear in
    tau, which is what makes the path Bezier in copwalk's q too. Returns the new ``alpha`` and the
    distance |c q_t+ - theta_plus| (0 for a consistent theta_plus)."""
    H = np.atleast_2d(np.asarray(H, dtype=float))
    c = np.asarray(c, dtype=float).ravel()
    alpha = np.array(np.atleast_2d(alpha), dtype=float)
    T = np.asarray(T, dtype=float)
    M = alpha.shape[1] - 1
    ctrl = hzd_to_bezier(H, c, theta_plus, theta_minus, alpha, T, t0)  # rad, copwalk's q
    q_minus = np.ascontiguousarray(ctrl[:, M])
    dq_minus = np.ascontiguousarray(M * (ctrl[:, M] - ctrl[:, M - 1]))
    q_plus = relabel(q_minus)
    dq_plus = post_impact_direction(np.asarray(p, dtype=float), q_minus, dq_minus)
    qt_plus = np.linalg.solve(T, q_plus - np.asarray(t0, dtype=float))
    dqt_plus = np.linalg.solve(T, dq_plus)
    alpha[:, 0] = H @ qt_plus
    alpha[:, 1] = alpha[:, 0] + (theta_minus - theta_plus) / M * (H @ dqt_plus) / (c @ dqt_plus)
    return alpha, float(abs(c @ qt_plus - theta_plus))


# ---- the registered kinds -------------------------------------------------------------------------
FOUR_POINT = "four_point"


class FourPointPath(PathType):
    """The paper's path (Sect. 5.1): one 4th-order polynomial per joint through q^d(0) = E q^d(1),
    q^d(1/2), q^d(1), with dq^d(1)/ds given and dq^d(0)/ds from eq. (15)."""

    name = FOUR_POINT
    keys = ("q_end", "dq_end", "q_mid", "alpha")
    end_key = "path.q_end"
    velocity_key = "path.dq_end"

    def construct(self, p, path):
        q_end, dq_end = path.q_end_rad, path.dq_end_rad
        coeffs = path_coefficients(p, q_end, dq_end, path.q_mid_rad, path.alpha)
        return Constructed(coeffs, path.alpha, np.asarray(q_end).astype(p.dtype), np.asarray(dq_end).astype(p.dtype))

    def describe(self, path):
        return f"four-point path, alpha {float(np.real(path.alpha)):g}"


register(FourPointPath())


BEZIER = "bezier"


class BezierPath(PathType):
    """``path.bezier``: 5 rows of M + 1 control points (deg). With ``path.complete`` (the default) c_0
    and c_1 are computed by :func:`complete_bezier`; without, the given ones are used and a residual
    above ``path.tolerance`` (deg) is an error naming it."""

    name = BEZIER
    keys = ("bezier", "complete", "tolerance")
    end_key = "path.bezier"
    velocity_key = "path.bezier"

    def completion(self, p, path) -> Completion:
        ctrl = np.asarray(path.bezier_rad).astype(np.result_type(p.dtype, np.asarray(path.bezier_rad).dtype))
        done = complete_bezier(p, ctrl, bool(path.complete))
        if not path.complete:
            tol = math.radians(float(path.tolerance))
            if done.residual_position > tol:
                raise PathError("path.bezier", f"not impact invariant: c_0 is {math.degrees(done.residual_position):.3g}"
                                f" deg from E c_M (path.tolerance {float(path.tolerance):g} deg; path.complete: "
                                "true computes it)")
            if done.residual_angle > tol:
                raise PathError("path.bezier", f"not impact invariant: q'(0) is {math.degrees(done.residual_angle):.3g}"
                                f" deg off E Delta q'(1) (path.tolerance {float(path.tolerance):g} deg; "
                                "path.complete: true computes c_1)")
        if not np.real(done.alpha) > 0:
            raise PathError("path.bezier", f"c_1 - c_0 points against E Delta q'(1) (alpha {float(np.real(done.alpha)):.3g}"
                            "): the step would restart backwards")
        return done

    def construct(self, p, path):
        done = self.completion(p, path)
        M = done.ctrl.shape[1] - 1
        q_end = np.ascontiguousarray(done.ctrl[:, M])
        dq_end = np.ascontiguousarray(M * (done.ctrl[:, M] - done.ctrl[:, M - 1]))
        if path.complete:
            note = (f"path.bezier completed (eq. 15): c_0 moved by up to {math.degrees(done.moved_c0):.3g} deg, c_1 by "
                    f"up to {math.degrees(done.moved_c1):.3g} deg; alpha = {float(np.real(done.alpha)):.6g}")
        else:
            note = (f"path.bezier as given: |c_0 - E c_M| <= {math.degrees(done.residual_position):.3g} deg, q'(0) "
                    f"{math.degrees(done.residual_angle):.3g} deg off E Delta q'(1); alpha (fit) = "
                    f"{float(np.real(done.alpha)):.6g}; the full-order restart follows sim.restart")
        return Constructed(bezier_to_monomial(done.ctrl), done.alpha, q_end, dq_end, note)

    def describe(self, path):
        form = "completed" if path.complete else "as given"
        return f"Bezier path of degree {len(path.bezier[0]) - 1} ({form})"


register(BezierPath())


def as_bezier(coeffs: np.ndarray) -> list[list[float]]:
    """The control points (deg, to 15 significant digits) of a path's polynomial, for a
    ``path.bezier`` section (``copwalk config --bezier``)."""
    return [[float(f"{x:.15g}") for x in row] for row in np.degrees(np.real(monomial_to_bezier(coeffs)))]
