"""The reduced map's corrected stretch for law 1 in closed form (:mod:`copwalk.core.zd_affine`): the adapter
between :class:`copwalk.problem.rough.RoughMap` and the kernels (issue 27).

Per foothold height, where RoughMap builds the corrected path's table (``Landing.corr``) and per
transition runs RK4 over it (``RoughMap._seg(L.corr, L.corr_coeffs, zeta, start=True)``), law 1 needs
one record per height (:meth:`AffineStretch.record`, ~27 us) and per transition one comparison
(:func:`copwalk.core.zd_affine.verdict`, ~15 ns in compiled code): the same code, zeta(s_c) to the
quadrature's error (1e-14) where the RK4 step is 1e-11 off. How RoughMap would call it::

    aff = AffineStretch(rm)                       # once per map (law 1 only)
    rec = aff.record(L)                           # once per height, kept with the Landing
    if rec[zd_affine.H_OK]:
        code, zeta = zd_affine.verdict(rec, zeta)  # instead of rm._seg(L.corr, L.corr_coeffs, zeta, True)
    else:                                          # (no closed form here: the RK4 step)
        code, zeta = rm._seg(L.corr, L.corr_coeffs, zeta, True)
"""

from __future__ import annotations

import numpy as np

from copwalk.core import zd_affine as za
from copwalk.core.laws import LF_AFFINE, LF_TRACKS_COP, LP_FLAGS
from copwalk.problem.rough import RoughMap


class AffineStretch:
    """The closed form of a RoughMap's corrected stretch ([0, s_c], or up to a scuff before s_c)."""

    def __init__(self, rm, n_nodes: int = za.N_NODES):
        flags = int(np.real(rm.lp[LP_FLAGS]))
        if not (flags & LF_AFFINE and flags & LF_TRACKS_COP):
            raise ValueError("the closed-form zero dynamics is law 1's (the CoP held at l^d, sddot affine in zeta)")
        self.rm = rm
        self.n_nodes = int(n_nodes)
        self.breaks = np.asarray(rm.problem.reference.breaks, float)
        self.grid = za.affine_grid(rm.corr_knots, self.breaks, self.n_nodes)
        self._short: dict[float, za.AffineGrid] = {}  # stretches ended early by a scuff, by their end

    def grid_to(self, s_end: float) -> za.AffineGrid:
        """The grid of [0, s_end]: the corrected stretch's, or for s_end < s_c the one RoughMap's table of
        that shorter stretch is on (RoughMap._knots(0, s_end))."""
        rm = self.rm
        if s_end >= rm.s_c:
            return self.grid
        g = self._short.get(s_end)
        if g is None:
            g = self._short[s_end] = za.affine_grid(rm._knots(0.0, s_end), self.breaks, self.n_nodes)
        return g

    def record(self, L) -> np.ndarray:
        """The record (zd_affine.H_*) of a Landing's corrected stretch."""
        rm = self.rm
        grid = self.grid_to(float(L.s_end2))
        rec = np.empty(za.record_size(grid))
        za.path_record(grid, rm.p, np.ascontiguousarray(L.corr_coeffs), rm.cop, rm.lp, rm.mu, rec)
        return rec

    @staticmethod
    def seg(rec: np.ndarray, zeta: float) -> tuple[int, float]:
        """(code, zeta at the stretch's end): RoughMap._seg(L.corr, L.corr_coeffs, zeta, start=True)'s
        meaning (zeta NaN unless COMPLETED)."""
        code, z = za.verdict(rec, float(zeta))
        return int(code), float(z)


class AffineRoughMap(RoughMap):
    """A RoughMap whose corrected stretch is the closed form where it applies (``H_OK``), RK4 elsewhere:
    the wiring the merge makes inside RoughMap itself, here without touching its code (a landing's
    record kept with its corrected table; the stretch's step looked up by that table)."""

    def __init__(self, problem, *args, **kwargs):
        super().__init__(problem, *args, **kwargs)
        self.affine = AffineStretch(self)
        self._records: dict[int, tuple] = {}  # id(Landing.corr) -> (the table, kept alive; its record)

    def _landing(self, h: float):
        L = super()._landing(h)
        if L.corr.shape[0]:
            rec = self.affine.record(L)
            if rec[za.H_OK]:
                if len(self._records) >= 2 * self.cache_size:  # (the landings' cache evicts; so do these)
                    self._records.clear()
                self._records[id(L.corr)] = (L.corr, rec)
        return L

    def _seg(self, table, coeffs, zeta, start=False):
        hit = self._records.get(id(table)) if start else None
        if hit is not None and hit[0] is table:
            return self.affine.seg(hit[1], zeta)
        return super()._seg(table, coeffs, zeta, start)
