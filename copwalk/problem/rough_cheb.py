"""The reduced map's corrected-stretch table from Chebyshev nodes (:mod:`copwalk.core.zd_cheb_table`): the
adapter between :class:`copwalk.problem.rough.RoughMap` and the kernel (issue 27).

Per foothold height, where a law without the closed form (law 2) needs the corrected path's table at the
fine grid's ~500 distinct points (``RoughMap._build``, ~260 us), :meth:`ChebTable.table` evaluates the rows
at 24 Chebyshev nodes of [0, s_c] and interpolates the path's columns to every point (~60 us), with the
kernel's error estimate: the table is used where the estimate is at most :data:`TOL` (relative to each
column's largest value), the exact one otherwise. The RK4 step then runs over it unchanged; on the chain's
footholds the estimates are 1e-14 to 1e-13 and the map's codes and sdots those of the exact table's map
(``RoughMap(closed_form=False)``) to ~1e-12 (tests/problem/test_rough_cheb.py).
"""

from __future__ import annotations

import math

import numpy as np

from copwalk.core import rough_cheb_groups as rcg
from copwalk.core import zd_cheb_table as zc
from copwalk.core import zd_table as zt
from copwalk.core.toe import PHASE_FLAT
from copwalk.problem.rough_affine import _operator

TOL = 1e-12  # the largest estimated relative error of a table used


class ChebTable:
    """The interpolated table of a RoughMap's corrected stretch [0, s_c]; :attr:`worst` is the largest
    estimate of a table it returned, :attr:`exact` how many it left to the exact table."""

    @staticmethod
    def holds(base: np.ndarray) -> bool:
        """Whether the stretch's table ``base`` (on any path) is one smooth piece: no toe-roll row."""
        return bool(np.all(base[:, zt.C_PHASE] == PHASE_FLAT))

    @classmethod
    def of(cls, rm, base: np.ndarray | None = None) -> "ChebTable | None":
        """The map ``rm``'s ChebTable, or None where it does not hold (toe-roll rows, a complex problem: the
        exact table)."""
        if np.iscomplexobj(rm.p) or np.iscomplexobj(rm.coeffs):
            return None
        base = rm._build(rm.coeffs, rm.corr_knots, rm.corr_pts) if base is None else base
        if not cls.holds(base):
            return None
        # without a friction limit the map's runs are never recorded: the columns an unrecorded run reads (a recorded
        # run on such a table has no R_x: its friction metric is not computed, as the torques' are not on RUN_COLS)
        return cls(rm, base=base, cols=zc.STEP_COLS if rm.mu == math.inf else zc.RUN_COLS)

    def __init__(self, rm, n_nodes: int = zc.N_NODES, base: np.ndarray | None = None, cols: np.ndarray = zc.RUN_COLS):
        self.rm = rm
        base = rm._build(rm.coeffs, rm.corr_knots, rm.corr_pts) if base is None else base
        if not self.holds(base):
            raise ValueError("the interpolated table needs a stretch without toe-roll rows")
        op = _operator(int(n_nodes))
        # the map's runs read no torque (it holds no actuator limit): RUN_COLS, the torques NaN
        self.grid = zc.cheb_table_grid(rm.corr_pts, base, op.u, op.bary, op.to_cheb, cols)
        self.worst = 0.0
        self.exact = 0

    def estimate(self, coeffs: np.ndarray) -> tuple[np.ndarray, float, zc.ChebRows]:
        """(the interpolated table of the path ``coeffs``, its error estimate, its rows anywhere on the stretch:
        what a step on the table is given in place of ``coeffs``)."""
        rm = self.rm
        out = np.empty(self.grid.base.shape)
        vals = np.empty((self.grid.nodes.shape[0], self.grid.cols.shape[0]))
        est = zc.cheb_table_into(self.grid, rm.p, np.ascontiguousarray(coeffs), out, vals)
        return out, float(est), zc.rows_of(self.grid, vals)

    def table(self, coeffs: np.ndarray) -> tuple[np.ndarray, zc.ChebRows] | None:
        """(the interpolated table, its rows) where its estimate is within :data:`TOL`, else None (use the
        exact one)."""
        out, est, rows = self.estimate(coeffs)
        if not est <= TOL:
            self.exact += 1
            return None
        self.worst = max(self.worst, est)
        return out, rows

    def groups(self, ctx, tag, batch, sec, out) -> None:
        """A batch's height groups by :func:`copwalk.core.rough_cheb_groups.cheb_groups` (RoughMap's compiled
        call for law 2), the estimates of the tables it made counted as :meth:`table` counts them."""
        ests = np.full(batch.hs.shape[0], -1.0)
        rcg.cheb_groups(ctx, tag, self.grid, TOL, self.rm.corr_pts, batch, sec, out, ests)
        made = ests[(ests >= 0.0) & (out.done == 1)]
        self.exact += int(np.count_nonzero(made == np.inf))
        if np.any(made < np.inf):
            self.worst = max(self.worst, float(made[made < np.inf].max()))
