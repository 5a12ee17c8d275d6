"""Law 2's target series (copwalk.core.laws._clenshaw3) and the table row's split (copwalk.core.zd_table.model_row),
both rewritten for speed without changing a bit."""

from __future__ import annotations

import numpy as np
import numpy.polynomial.chebyshev as C
import pytest

from copwalk.config import load_config
from copwalk.core import laws
from copwalk.core import zd_table as zt
from copwalk.core.biped import TB_SIZE
from copwalk.core.path import PT_SIZE
from copwalk.problem import Problem


def _clenshaw_one(c, x):
    """Clenshaw's recurrence for one series, in the order of operations the kernel keeps (plain Python floats)."""
    b1 = 0.0 * c[0]
    b2 = b1
    for k in range(len(c) - 1, 0, -1):
        b0 = 2.0 * x * b1 - b2 + c[k]
        b2 = b1
        b1 = b0
    return x * b1 - b2 + c[0]


@pytest.mark.parametrize("n", [1, 2, 5, 41])
def test_the_three_series_side_by_side_are_each_series_alone(n):
    """Each of the three values is one series' recurrence bit for bit, and numpy's chebval to round-off."""
    rng = np.random.default_rng(n)
    buf = np.concatenate([rng.normal(size=3), rng.normal(size=3 * n) / (1.0 + np.arange(3 * n))])
    o = 3
    for x in (-1.0, -0.37, 0.0, 0.123456789, 0.999, 1.0, 1.3):
        got = laws._clenshaw3(buf, o, n, x)
        for j in range(3):
            c = buf[o + j * n : o + (j + 1) * n]
            assert got[j] == _clenshaw_one(c.tolist(), x), (n, x, j)
            assert got[j] == pytest.approx(C.chebval(x, c), rel=1e-13, abs=1e-13)


def test_the_model_row_is_the_table_rows_model_columns():
    """table_row = model_row's columns (the robot and the path) + the path-independent rest; model_row writes
    no other column."""
    cfg = load_config(None, ["control.law=2", "control.kvs=20"])
    pr = Problem.from_config(cfg)
    coeffs = np.ascontiguousarray(pr.reference.coeffs)
    model = [zt.C_D0, zt.C_DL, zt.C_A0, zt.C_AL, zt.C_G0, zt.C_GL, zt.C_RX1, zt.C_RX2] + list(range(zt.C_TQ1, zt.C_TQ0 + 5))
    pt, w = np.empty(PT_SIZE), np.empty(TB_SIZE + 12)
    for s in (0.0, 0.21, 0.5, 0.87, 1.0):
        full = np.full(zt.N_COLS, np.nan)
        zt.table_row(pr.pc, coeffs, pr.cop, pr.lp, s, 0, pt, w, full)
        part = np.full(zt.N_COLS, np.nan)
        zt.model_row(pr.pc, coeffs, s, pt, w, part)
        assert np.array_equal(part[model], full[model])
        rest = np.setdiff1d(np.arange(zt.N_COLS), model)
        assert np.all(np.isnan(part[rest])) and not np.any(np.isnan(full))
