"""The reduced map's corrected stretch for law 1 in closed form (:mod:`copwalk.core.zd_affine`): the adapter
between :class:`copwalk.problem.rough.RoughMap` and the kernels (issue 27).

Per foothold height, where RoughMap would build the corrected path's table over the fine grid and per
transition run RK4 over it (``RoughMap._seg(table, L.corr_coeffs, zeta, start=True)``), law 1 needs one
record per height (:meth:`AffineStretch.record`, ~27 us) and per transition one comparison
(:func:`copwalk.core.zd_affine.verdict`, ~15 ns in compiled code): the same code, zeta(s_c) to the
quadrature's error (1e-14) where the RK4 step is 1e-11 off. RoughMap keeps the record with the height's
Landing and builds the fine table only where the record's ``H_OK`` is 0.
"""

from __future__ import annotations

import functools

import numpy as np

from copwalk.core import zd_affine as za
from copwalk.core.laws import LF_AFFINE, LF_TRACKS_COP, LP_FLAGS


@functools.lru_cache(maxsize=8)
def _operator(n: int) -> za.ChebOperator:
    """n nodes' operators, once per process (every map and every stretch share them)."""
    return za.cheb_operator(n)


class AffineStretch:
    """The closed form of a RoughMap's corrected stretch ([0, s_c], or up to a scuff before s_c)."""

    @staticmethod
    def holds(lp) -> bool:
        """Whether the packed law ``lp``'s zero dynamics is affine in zeta with the CoP held at l^d (law 1)."""
        flags = int(np.real(lp[LP_FLAGS]))
        return bool(flags & LF_AFFINE and flags & LF_TRACKS_COP)

    def __init__(self, rm, n_nodes: int = za.N_NODES, refine: int = 0):
        if not self.holds(rm.lp):
            raise ValueError("the closed-form zero dynamics is law 1's (the CoP held at l^d, sddot affine in zeta)")
        self.rm = rm
        self.n_nodes = int(n_nodes)
        self.breaks = np.asarray(rm.problem.reference.breaks, float)
        self.grid = za.affine_grid(rm.corr_knots, self.breaks, self.n_nodes, _operator(self.n_nodes))
        self._short: dict[float, za.AffineGrid] = {}  # stretches ended early by a scuff, by their end
        # where the record is not exact on n_nodes (a strongly bent corrected path, a far foothold: the error
        # estimates above zd_affine.ERR_TOL), the same on twice the nodes, ``refine`` times
        self.finer = AffineStretch(rm, 2 * self.n_nodes, refine - 1) if refine > 0 else None

    def grid_to(self, s_end: float) -> za.AffineGrid:
        """The grid of [0, s_end]: the corrected stretch's, or for s_end < s_c the one RoughMap's table of
        that shorter stretch is on (RoughMap._knots(0, s_end))."""
        rm = self.rm
        if s_end >= rm.s_c:
            return self.grid
        g = self._short.get(s_end)
        if g is None:
            g = self._short[s_end] = za.affine_grid(rm._knots(0.0, s_end), self.breaks, self.n_nodes,
                                                   _operator(self.n_nodes))
        return g

    def record(self, coeffs: np.ndarray, s_end: float) -> np.ndarray:
        """The record (zd_affine.H_*) of the corrected path ``coeffs`` over [0, min(s_c, s_end)]."""
        rm = self.rm
        grid = self.grid_to(float(s_end))
        rec = np.empty(za.record_size(grid))
        za.path_record(grid, rm.p, np.ascontiguousarray(coeffs), rm.cop, rm.lp, rm.mu, rec)
        if not rec[za.H_OK] and self.finer is not None:
            return self.finer.record(coeffs, s_end)
        return rec

    @staticmethod
    def seg(rec: np.ndarray, zeta: float) -> tuple[int, float]:
        """(code, zeta at the stretch's end): RoughMap._seg(L.corr, L.corr_coeffs, zeta, start=True)'s
        meaning (zeta NaN unless COMPLETED)."""
        code, z = za.verdict(rec, float(zeta))
        return int(code), float(z)
