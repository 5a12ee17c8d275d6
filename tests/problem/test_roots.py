"""copwalk.problem.roots.brentq is scipy's Brent root finder, bit for bit, without importing
scipy.optimize (the bulk of a warm `copwalk poincare`'s start)."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from scipy import optimize

from copwalk.problem.roots import _compiled, brentq

CASES = [
    (lambda x: x * x - 2.0, 0.0, 2.0),
    (lambda x: math.cos(x) - x, 0.0, 1.0),
    (lambda x: math.exp(x) - 3.0 * x * x, 3.0, 4.0),
    (lambda x: x ** 3 - x - 1.0, 1.0, 2.0),
]


@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("tol", [1e-14, 1e-10])
def test_the_same_root_as_scipy(case, tol):
    f, a, b = CASES[case]
    assert _compiled() is not None  # the fast path is the one tested
    assert brentq(f, a, b, xtol=tol, rtol=tol) == optimize.brentq(f, a, b, xtol=tol, rtol=tol)


def test_errors_as_scipy():
    with pytest.raises(ValueError):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)  # no sign change
    with pytest.raises(ValueError, match="NaN"):
        brentq(lambda x: math.nan if 0.2 < x < 0.8 else x - 0.5, 0.0, 1.0)


def test_a_law1_analysis_does_not_import_scipy_optimize():
    code = ("import sys\nfrom copwalk import load_config\nfrom copwalk.analysis.poincare import analyse\n"
            "r = analyse(load_config())\nprint(r.fixed_point, 'scipy.optimize' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, check=True)
    fixed_point, imported = out.stdout.split()
    assert imported == "False" and abs(float(fixed_point) - 3.72067) < 1e-5
