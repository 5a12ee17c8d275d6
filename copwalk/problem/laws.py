"""The registry of control laws: each law is one declared :class:`ControlLaw`, the contract written on
the class (as SciPy's ``OdeSolver``): what it reads from the config, how it packs ``lp`` (layout in
:mod:`copwalk.core.laws`), its jitted kernels and capability flags, and how it is presented.

Every layer asks this registry (``law_of(code)``) and the law's flags, never ``law == 2``; an unknown
code is an error, never another law. The conformance suite (tests/test_laws_contract.py) runs on every
registered law, a test-only law 3 included.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial import chebyshev

from copwalk.core import laws as core_laws
from copwalk.core.laws import (LAW_MONITOR, LAW_TRACK, LF_COP_ON_FOOT, LF_TRACKS_COP, LawKernels,
                               register_kernels)
from copwalk.core import zd_table as zt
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
class Shown:
    """A parameter a law's name shows: config key, its symbol in text and in TeX; ``brief``: in titles
    and legends too (else only in a command's summary head)."""

    key: str
    text: str
    tex: str
    brief: bool = True


@dataclass(frozen=True)
class ControlLaw:
    """One control law of the time scaling sddot: its declaration, in full.

    Required (a law is not registered without them):

    * ``code``: the integer packed at ``lp[LP_CODE]`` (copwalk.core.laws.LAW_* for the core's laws);
    * ``title``, ``equations``: "CoP tracked", where the paper (or its author) defines it;
    * ``keys``: the ``control.*`` keys it reads besides law, nu and epsilon (its JSON parameters);
    * ``pack(problem) -> (lp, target label, target fit error)``: its packed parameters, header
      ``[code, K_vs, n_seg, flags]`` (:func:`header`) then its own;
    * ``kernels``: :class:`copwalk.core.laws.LawKernels`, its flags ``LF_*``, the zero dynamics' row
      kernels (sddot and d sddot / d zeta at a table row) and the full-order closed loop's (sddot and
      its gradient at the state), registered with the core under ``code``.

    Optional: ``shown`` (the parameters its name shows, :meth:`name`); ``example`` (``--set``
    overrides besides ``control.law`` under which it walks the paper's path: the conformance suite's
    case). The zero dynamics and the closed loop compile
    the law's hooks in (chosen at compile time, copwalk.core.zd_table and copwalk.core.cl_laws), so a
    law registered here runs every analysis, reduced and full-order. Presentation (:meth:`name`, :meth:`parameters`, :meth:`admissible`)
    follows from the declaration and the flags.
    """

    code: int
    title: str
    equations: str
    keys: tuple[str, ...]
    pack: Callable[["Problem"], tuple[np.ndarray, str, float]]
    kernels: LawKernels
    shown: tuple[Shown, ...] = ()
    example: tuple[str, ...] = ()

    def __post_init__(self):
        missing = [n for n in ("title", "equations", "pack", "kernels") if not getattr(self, n)]
        if missing:
            raise TypeError(f"control law {self.code}: missing {', '.join(missing)} (the ControlLaw contract)")
        k = self.kernels
        if not isinstance(k, LawKernels):
            raise TypeError(f"control law {self.code}: kernels must be a LawKernels (copwalk.core.laws)")
        missing = [n for n in LawKernels._fields[1:] if not callable(getattr(k, n))]
        if missing:
            raise TypeError(f"control law {self.code}: LawKernels without the hook(s) {', '.join(missing)} "
                            "(the zero dynamics' row_sddot, row_dsdd and the closed loop's cl_sddot, cl_gradient)")

    @property
    def flags(self) -> int:
        return int(self.kernels.flags)

    def has(self, flag: int) -> bool:
        """Whether the law declares capability ``flag`` (copwalk.core.laws.LF_*)."""
        return bool(self.flags & flag)

    @property
    def label(self) -> str:
        return f"law {self.code} ({self.title})"

    def name(self, values=None, tex: bool = False, sep: str = " = ", full: bool = False) -> str:
        """'law 1', 'law 2, K_vs = 20' for titles, legends and lines: the shown parameters read from
        ``values`` (an object with them as attributes: a result, a config's ``control``); ``full``:
        the summary-only ones too."""
        return f"law {self.code}" + self.settings(values, tex, sep, full)

    def settings(self, values, tex: bool = False, sep: str = " = ", full: bool = False) -> str:
        """The shown parameters of :meth:`name` alone: ', K_vs = 20' ('' for law 1)."""
        out = ""
        for p in self.shown:
            v = getattr(values, p.key, None)
            if v is not None and (p.brief or full):
                out += f", {p.tex if tex else p.text}{sep}{v:g}" if isinstance(v, float) else \
                    f", {p.tex if tex else p.text}{sep}{v}"
        return out

    def parameters(self, values, control=None) -> dict:
        """{key: value} of its ``keys`` for a JSON summary: from ``values`` (a result) where it has them,
        else from ``control`` (the config's control section)."""
        return {k: getattr(values, k) if hasattr(values, k) else getattr(control, k) for k in self.keys}

    def admissible(self, zdyn, rows, sdot: np.ndarray) -> np.ndarray:
        """Where (rows of the zero-dynamics table x sdot) the law can walk: R_z > 0 with its CoP on the
        foot. A law holding the CoP at l^d (LF_TRACKS_COP) needs R_z(l^d(s)) > 0; a law keeping it on the
        foot (LF_COP_ON_FOOT) some l in ]-l_min, l_max[ with R_z(l) > 0; any other law, its own sddot
        with R_z > 0 and the CoP it implies on the foot.

        On the path, R_z(l) = (El D0 - Dl E0) / (D0 + l Dl), E0 = A0 sdot^2 + G0, El = Al sdot^2 + Gl:
        the numerator does not depend on l."""
        t = np.real(zdyn.table)
        sd2 = sdot[None, :] ** 2
        col = lambda c: t[rows, c][:, None]  # noqa: E731
        e0 = col(zt.C_A0) * sd2 + col(zt.C_G0)
        el = col(zt.C_AL) * sd2 + col(zt.C_GL)
        num = el * col(zt.C_D0) - col(zt.C_DL) * e0
        if self.has(LF_TRACKS_COP):
            return num / (col(zt.C_D0) + col(zt.C_LD) * col(zt.C_DL)) > 0.0
        if self.has(LF_COP_ON_FOOT):
            mask = np.zeros(num.shape, bool)
            for l in np.linspace(-zdyn.l_min, zdyn.l_max, 61)[1:-1]:
                mask |= num / (col(zt.C_D0) + l * col(zt.C_DL)) > 0.0
            return mask
        from copwalk.core.zd_laws import sddot_at_row

        mask = np.zeros(num.shape, bool)
        for i, r in enumerate(rows):
            for j, v in enumerate(sdot):
                if v > 0.0:
                    _, l, rz, ok, _, _ = sddot_at_row(t[r], 0.5 * v * v, np.real(zdyn.lp), zdyn.l_min, zdyn.l_max)
                    mask[i, j] = ok and rz > 0.0 and -zdyn.l_min < l < zdyn.l_max
        return mask


LAWS: Registry = Registry("control law")  # code -> ControlLaw


def register(law: ControlLaw) -> ControlLaw:
    """Register a law and its kernels (with the core, under its code)."""
    register_kernels(law.code, law.kernels)
    return LAWS.register(law.code, law)


class UnknownLaw(KeyError):
    """A code no law is registered under."""

    def __str__(self) -> str:
        return self.args[0]


def law_of(code: int) -> ControlLaw:
    try:
        return LAWS[int(code)]
    except KeyError:
        known = ", ".join(f"{c} ({law.title})" for c, law in LAWS.items())
        raise UnknownLaw(f"{code} is not a control law: expected {known}") from None


def header(code: int, kvs, nseg: int, flags: int) -> list:
    """The ``lp`` header (copwalk.core.laws.LP_*)."""
    return [float(code), kvs, float(nseg), float(flags)]


def _pack_tracked(problem: "Problem") -> tuple[np.ndarray, str, float]:
    return np.array(header(LAW_TRACK, 0.0, 0, TRACKED_FLAGS), dtype=problem.pc.dtype), "none", 0.0


TRACKED_FLAGS = core_laws.KERNELS[LAW_TRACK].flags
MONITORED_FLAGS = core_laws.KERNELS[LAW_MONITOR].flags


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
        lp = header(LAW_MONITOR, control.kvs, nseg, MONITORED_FLAGS) + records
        return np.array(lp, dtype=problem.pc.dtype), "cyclic", err
    c = control.target
    lp = header(LAW_MONITOR, control.kvs, 1, MONITORED_FLAGS) + [0.0, 1.0, 1.0, c, 0.0, 0.0]
    return np.array(lp, dtype=problem.pc.dtype), f"{float(np.real(c)):g}", 0.0


register(ControlLaw(LAW_TRACK, "CoP tracked", "eqs. 17-23", (), _pack_tracked, core_laws.KERNELS[LAW_TRACK]))
register(ControlLaw(LAW_MONITOR, "CoP monitored", "eqs. 27-31", ("kvs", "target"), _pack_monitored,
                    core_laws.KERNELS[LAW_MONITOR],
                    shown=(Shown("kvs", "K_vs", r"$K_{vs}$"), Shown("target", "target sdot_c", r"target $\dot s_c$",
                                                                    brief=False)),
                    example=("control.kvs=2",)))
