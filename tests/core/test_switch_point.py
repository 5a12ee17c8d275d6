"""Law 2's switch of branch inside an interval (copwalk.core.zero_dynamics._switch_point) against a
brute-force root: on the real switch intervals of law 2's steps, the switch value's first sign change
on the trial step's interpolant found by scanning and bisecting on rows from table_row to round-off."""

from __future__ import annotations

import os
import subprocess
import sys
from typing import NamedTuple

import numpy as np
import pytest
from numba import njit

from copwalk.config import load_config
from copwalk.core import zero_dynamics as zd
from copwalk.core.cop import RIGHT
from copwalk.core.interpolants import hermite
from copwalk.core.laws import LP_CODE, MODE_HEEL, MODE_TOE
from copwalk.core import zd_laws
from copwalk.core.zd_laws import STEP_KEYS
from copwalk.core.zd_table import C_S, ROW0, _natural_mode, _row_value, _speed, table_row
from copwalk.problem import Problem
from copwalk.problem.rough import RoughMap


def _kernels(code):
    @njit(error_model="numpy")
    def trial(R, z, lp, l_min, l_max, mode):
        none = np.nan + z
        return zd._rk4(R, ROW0, z, 1.0 + 0.0 * z, lp, code, l_min, l_max, mode, False, none, none)

    @njit(error_model="numpy")
    def locate(R, z, zb, zm, k0, k3, lp, l_min, l_max, mode, p, coeffs, cop, row, pt, w):
        return zd._switch_point(R, z, zb, zm, k0, k3, lp, code, l_min, l_max, mode, p, coeffs, cop, row, pt, w)

    @njit(error_model="numpy")
    def value(p, coeffs, cop, lp, s, zc, l_min, l_max, mode, row, pt, w):
        """(switch value, heel minus toe) at s for zeta zc, on a row from table_row."""
        table_row(p, coeffs, cop, lp, s, RIGHT, pt, w, row[0])
        sd = _speed(zc, code)
        return (_row_value(row, ROW0, zc, sd, lp, code, l_min, l_max, mode)[3],
                (_row_value(row, ROW0, zc, sd, lp, code, l_min, l_max, MODE_HEEL)[0]
                 - _row_value(row, ROW0, zc, sd, lp, code, l_min, l_max, MODE_TOE)[0]))

    @njit(error_model="numpy")
    def natural(table, r, z, lp, l_min, l_max):
        return _natural_mode(table, r, z, lp, code, l_min, l_max)
    return trial, locate, value, natural


class _Tables(NamedTuple):
    table: np.ndarray
    p: np.ndarray
    coeffs: np.ndarray
    cop: np.ndarray
    lp: np.ndarray
    l_min: float
    l_max: float


def _flat(kvs):
    zdyn = Problem.from_config(load_config(None, ["control.law=2", f"control.kvs={kvs}"])).zero_dynamics()
    return _Tables(zdyn.table, zdyn.p, zdyn.reference.coeffs, zdyn.cop, zdyn.lp, zdyn.l_min, zdyn.l_max)


def _corrected(kvs, h):
    """The corrected stretch of law 2's rough-ground map after a landing on a foothold h high."""
    pr = Problem.from_config(load_config(None, ["control.law=2", f"control.kvs={kvs}", "control.correction=bezier"]))
    m = RoughMap(pr)
    L = m.landing(h)
    return _Tables(L.corr, m.p, L.corr_coeffs, m.cop, m.lp, m.l_min, m.l_max)


def _switch_intervals(zdyn, sdots):
    """(kernels, [(row index, zeta there, trial step, mode)]) of each interval whose trial step leaves its
    branch, over law 2's steps on ``zdyn``'s table from the given sdot(0)."""
    ks = _kernels(STEP_KEYS[int(zdyn.lp[LP_CODE].real)])
    trial, _, _, natural = ks
    out = []
    for sdot0 in sdots:
        rec = zd_laws.run_step(zdyn.table, zdyn.lp, 0.5 * sdot0 ** 2, zdyn.l_min, zdyn.l_max, True, zdyn.p,
                               zdyn.coeffs, zdyn.cop)[9]
        zeta = 0.5 * rec[:, zd.RC_SDOT] ** 2
        for ra in range(0, zdyn.table.shape[0] - 2, 3):
            if not np.isfinite(zeta[ra + 2]):
                break
            mode = natural(zdyn.table, ra, zeta[ra], zdyn.lp, zdyn.l_min, zdyn.l_max)
            R = zdyn.table[ra:ra + 3].copy()
            t = trial(R, zeta[ra], zdyn.lp, zdyn.l_min, zdyn.l_max, mode)
            if t[0] == -1 and (t[9] != mode or t[10] != mode):
                out.append((ra, zeta[ra], R, t, mode))
    return ks, out


def _brute_root(value, zdyn, R, z, zb, k0, k3, mode, row, pt, w):
    """The first sign change (positive to non-positive) of the switch value on the interpolant, from a
    scan of 2000 points, bisected on s until the bracket cannot shrink; and whether the switch value
    jumps there (heel minus toe changes sign with it)."""
    sa, sb = R[0, C_S], R[2, C_S]
    h = sb - sa
    args = (zdyn.l_min, zdyn.l_max, mode, row, pt, w)

    def g(s):
        u = (s - sa) / h
        return value(zdyn.p, zdyn.coeffs, zdyn.cop, zdyn.lp, s, hermite(z, zb, k0, k3, h, u), *args)

    us = np.linspace(0.0, 1.0, 2001)
    sign = [g(sa + u * h)[0] > 0.0 for u in us]
    i = sign.index(False)
    lo, hi = sa + us[i - 1] * h, sa + us[i] * h
    d_lo = g(lo)[1]
    while True:
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            break
        if g(mid)[0] > 0.0:
            lo = mid
        else:
            hi = mid
    return hi, (d_lo > 0.0) != (g(hi)[1] > 0.0)


_CASES = {"flat K_vs 20": (lambda: _flat(20.0), (0.9, 1.0, 1.1, 1.25)),
          "flat K_vs 2": (lambda: _flat(2.0), (0.8, 1.0, 1.2)),
          # the corrected stretches, where heel and toe swap order under a clamped target (the switch value
          # jumps) as well as switching by a root
          "corrected h -6 mm": (lambda: _corrected(20.0, -0.006), (1.6, 2.0, 2.4)),
          "corrected h +6 mm": (lambda: _corrected(20.0, 0.006), (1.6, 2.0, 2.4))}


@pytest.mark.parametrize("case", list(_CASES))
def test_switch_point_within_its_tolerance_of_the_brute_force_root(case):
    make, sdots = _CASES[case]
    zdyn = make()
    (_, locate, value, _), found = _switch_intervals(zdyn, sdots)
    assert found, "no switch interval on these steps"
    row = np.empty((1, zdyn.table.shape[1]))
    pt = np.empty(zd.PT_SIZE)
    w = np.empty(zd.TB_SIZE + 12)
    kinds = []
    for ra, z, R, t, mode in found:
        zb, zm, k0, k3 = t[2], t[3], t[4], t[5]
        s_star, at_b = locate(R, z, zb, zm, k0, k3, zdyn.lp, zdyn.l_min, zdyn.l_max, mode, zdyn.p, zdyn.coeffs,
                              zdyn.cop, row, pt, w)
        kept = row.copy()
        s_true, jump = _brute_root(value, zdyn, R, z, zb, k0, k3, mode, row, pt, w)
        kinds.append(jump)
        assert abs(s_star - s_true) <= zd.SWITCH_STOL, (ra, s_star, s_true, jump)
        if at_b:  # the row it says it left is the row at the switch (reused by the sub-step)
            table_row(zdyn.p, zdyn.coeffs, zdyn.cop, zdyn.lp, s_star, RIGHT, pt, w, row[0])
            assert np.array_equal(kept, row)
    print(f"{case}: {len(found)} switch intervals, {sum(kinds)} of them jumps")


def test_a_switch_value_that_jumps_is_located_in_a_few_rows_to_its_tolerance():
    """Four switch intervals of law 2's reduced MFPT chain (K_vs 20, sigma 6 mm; stored by a run with its
    arguments) where heel and toe swap order under a clamped target: the switch value jumps from +g to -g,
    so that its secant only halves the bracket. Located to SWITCH_STOL of the brute-force jump, in at most
    12 rows (bisection: ~40)."""
    path = os.path.join(os.path.dirname(__file__), "data", "law2_switch_jumps.npz")
    d = np.load(path)
    for i in range(4):
        R, (z, zb, zm, k0, k3), mode = d[f"R{i}"], d[f"z{i}"], int(d[f"mode{i}"])
        zdyn = _Tables(R, d[f"p{i}"], d[f"coeffs{i}"], d[f"cop{i}"], d[f"lp{i}"], *d[f"lim{i}"])
        _, locate, value, _ = _kernels(STEP_KEYS[int(zdyn.lp[LP_CODE].real)])
        row = np.empty((1, R.shape[1]))
        pt = np.empty(zd.PT_SIZE)
        w = np.empty(zd.TB_SIZE + 12)
        s_star, _ = locate(R.copy(), z, zb, zm, k0, k3, zdyn.lp, zdyn.l_min, zdyn.l_max, mode, zdyn.p, zdyn.coeffs,
                           zdyn.cop, row, pt, w)
        s_true, jump = _brute_root(value, zdyn, R, z, zb, k0, k3, mode, row, pt, w)
        assert jump
        assert abs(s_star - s_true) <= zd.SWITCH_STOL, (i, s_star, s_true)
    rows = _rows_of(path)
    assert rows <= 12, rows


_COUNT = """
import sys
import numpy as np
from copwalk.core import zd_cheb_table as zc
from copwalk.core import zero_dynamics as zd
from copwalk.core.laws import LP_CODE
calls = [0]
row_at = zd.row_at


def counting(*args):
    calls[0] += 1
    return row_at(*args)


zd.row_at = counting
d = np.load(sys.argv[1])
out = []
for i in range(4):
    R, (z, zb, zm, k0, k3), lp = d[f"R{i}"], d[f"z{i}"], d[f"lp{i}"]
    calls[0] = 0
    zd._switch_point(R.copy(), z, zb, zm, k0, k3, lp, int(lp[LP_CODE].real), *d[f"lim{i}"], int(d[f"mode{i}"]),
                     d[f"p{i}"], d[f"coeffs{i}"], d[f"cop{i}"], np.empty((1, R.shape[1])), np.empty(zd.PT_SIZE),
                     np.empty(zd.TB_SIZE + 12))
    out.append(calls[0])
print(max(out))
"""


def _rows_of(path):
    """The most rows a switch location computes among the stored intervals: its Python body, run with a
    counting row_at (NUMBA_DISABLE_JIT in a subprocess; no compile)."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run([sys.executable, "-c", _COUNT, path], env=env, capture_output=True, text=True, check=True)
    return int(done.stdout.split()[-1])


def test_quadratic_root_is_exact_for_a_quadratic_inverse():
    """u(f) = 0.3 + 0.5 f + 0.2 f^2 sampled where u = 0, 1/2, 1: its value at f = 0 is 0.3 to round-off."""
    from copwalk.core.interpolants import quadratic_root
    f = [(-0.5 + np.sqrt(0.25 - 0.8 * (0.3 - u))) / 0.4 for u in (0.0, 0.5, 1.0)]
    assert quadratic_root(*f) == pytest.approx(0.3, abs=1e-14)
    assert np.isnan(quadratic_root(1.0, 1.0, 2.0))
