"""The registry of control laws: what each one reads from the config and how it packs its parameters
for the one dispatcher :func:`copwalk.core.laws.law_sddot` (layout in :mod:`copwalk.core.laws`).

A new law is a kernel branch in :mod:`copwalk.core.laws`, one :func:`register` call here, its keys in
:class:`copwalk.config.ControlConfig` (validated in :mod:`copwalk.config.validate`) and their defaults
in the packaged ``paper.yaml`` (docs/architecture.md). Nothing anywhere treats an unknown law as
another one: every layer asks this registry.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial import chebyshev

from copwalk.core.laws import LAW_MONITOR, LAW_TRACK
from copwalk.core.zero_dynamics import RC_S, RC_SDOT
from copwalk.outcomes import NoCycleError, Outcome
from copwalk.registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.problem import Problem

# law 2's cyclic target: the Chebyshev degree of each segment. Fixed (not searched) so that the target
# is a smooth function of the configuration (the fit error, ~3e-15 on the paper's cycle at 32 and
# above, is reported as Problem.target_fit_error)
TARGET_DEGREE = 40


@dataclass(frozen=True)
class ControlLaw:
    """One control law of the time scaling sddot."""

    code: int  # the integer the kernels dispatch on (copwalk.core.laws.LAW_*)
    title: str  # "CoP tracked"
    equations: str  # where the paper defines it
    keys: tuple[str, ...]  # the control.* keys it reads besides law, nu and epsilon
    pack: Callable[["Problem"], tuple[np.ndarray, str, float]]  # (lp, target label, target fit error)

    @property
    def label(self) -> str:
        return f"law {self.code} ({self.title})"


LAWS: Registry = Registry("control law")  # code -> ControlLaw


def register(law: ControlLaw) -> ControlLaw:
    return LAWS.register(law.code, law)


def law_of(code: int) -> ControlLaw:
    return LAWS[int(code)]


def _header(code: int, kvs, nseg: int) -> list:
    return [float(code), kvs, float(nseg)]


def _pack_tracked(problem: "Problem") -> tuple[np.ndarray, str, float]:
    return np.array(_header(LAW_TRACK, 0.0, 0), dtype=problem.pc.dtype), "none", 0.0


def chebyshev_segments(s: np.ndarray, v: np.ndarray, breaks: np.ndarray) -> tuple[list, int, float]:
    """Law 2's target as Chebyshev segments between the breaks of l^d: the packed records
    [s_a, s_b, n, value (n), d/ds (n), d2/ds2 (n)], their number and the largest relative fit error
    at the data."""
    edges = np.concatenate([[s[0]], np.sort(np.real(breaks)), [s[-1]]])
    records: list = []
    worst = 0.0
    scale = float(np.max(np.abs(v)))
    for sa, sb in zip(edges[:-1], edges[1:]):
        inside = (s >= sa - 1e-12) & (s <= sb + 1e-12)
        xs, ys = s[inside], v[inside]
        series = chebyshev.Chebyshev.fit(xs, ys, min(TARGET_DEGREE, len(xs) - 1), domain=[sa, sb])
        err = float(np.max(np.abs(series(xs) - ys))) / scale
        worst = max(worst, err)
        n = len(series.coef)
        pad = lambda c: np.concatenate([c, np.zeros(n - len(c), dtype=c.dtype)])  # noqa: E731
        records += [sa, sb, float(n), *series.coef, *pad(series.deriv(1).coef), *pad(series.deriv(2).coef)]
    return records, len(edges) - 1, worst


def _pack_monitored(problem: "Problem") -> tuple[np.ndarray, str, float]:
    control = problem.config.control
    if isinstance(control.target, str):  # "cyclic": law 1's cycle for the same path and profile
        from copwalk.problem.reduced import complex_fixed_point, search_cycle

        law1 = problem.sibling(LAW_TRACK).zero_dynamics()
        cycle = search_cycle(law1.real(), basin=False)
        if cycle.outcome != Outcome.CYCLE:
            raise NoCycleError("control.target: law 2's target is law 1's cycle, but law 1 has no cycle "
                               "for this path and CoP profile; give a constant target instead")
        fixed_point = complex_fixed_point(law1) if law1.is_complex else cycle.fixed_point
        curve = law1.step(fixed_point / law1.alpha_value, record=True).curve
        ends = curve[2::3]  # the interval ends: RK4's own values, not interpolated ones
        s = np.real(np.concatenate([curve[:1, RC_S], ends[:, RC_S]]))
        v = np.concatenate([curve[:1, RC_SDOT], ends[:, RC_SDOT]])
        records, nseg, err = chebyshev_segments(s, v, problem.reference.breaks)
        return np.array(_header(LAW_MONITOR, control.kvs, nseg) + records, dtype=problem.pc.dtype), "cyclic", err
    c = control.target
    lp = _header(LAW_MONITOR, control.kvs, 1) + [0.0, 1.0, 1.0, c, 0.0, 0.0]
    return np.array(lp, dtype=problem.pc.dtype), f"{float(np.real(c)):g}", 0.0


register(ControlLaw(LAW_TRACK, "CoP tracked", "eqs. 17-23", (), _pack_tracked))
register(ControlLaw(LAW_MONITOR, "CoP monitored", "eqs. 27-31", ("kvs", "target"), _pack_monitored))
