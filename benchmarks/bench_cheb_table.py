"""Law 2's corrected-stretch table from Chebyshev nodes (copwalk.core.zd_cheb_table) against the exact table
(copwalk.core.zd_table.build_table at every point): time per table and the estimated and actual errors.

    python benchmarks/bench_cheb_table.py [--nodes 24] [--reps 200]

On the benchmark chain's map (law 2, K_vs = 20, sigma = 6 mm, the correction), per foothold height: the exact
table's and the interpolated table's CPU time per call (``--reps`` calls, cpu_timing.per_call), the kernel's error
estimate and the actual largest relative column error against the exact table. No asserts
(tests/problem/test_rough_cheb.py holds the estimate to the error).
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from cpu_timing import per_call


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--nodes", type=int, default=24)
    ap.add_argument("--reps", type=int, default=200)
    a = ap.parse_args()
    from copwalk.config import load_config
    from copwalk.problem import Problem
    from copwalk.problem.rough import RoughMap
    from copwalk.problem.rough_cheb import ChebTable

    cfg = load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.006", "control.law=2", "control.kvs=20",
                             "mfpt.model=reduced", "control.correction=bezier"])
    rm = RoughMap(Problem.from_config(cfg))
    ct = ChebTable(rm, a.nodes)
    print(f"{rm.corr_pts.shape[0]} rows, {np.unique(rm.corr_pts).shape[0]} distinct points, {a.nodes} nodes")
    for h in (-0.03, -0.01, -0.004, 0.0, 0.004, 0.01, 0.03):
        L = rm.landing(h)
        if L.code != 0 or L.code2 != 0:
            continue
        cc = L.corr_coeffs
        exact = rm._build(cc, rm.corr_knots, rm.corr_pts)
        table, est = ct.estimate(cc)
        err = float((np.abs(table - exact).max(axis=0) / np.abs(exact).max(axis=0).clip(1e-300)).max())
        t_exact = per_call(lambda: rm._build(cc, rm.corr_knots, rm.corr_pts), a.reps)
        t_cheb = per_call(lambda: ct.estimate(cc), a.reps)
        print(f"h {h * 1e3:+6.1f} mm: exact {t_exact * 1e6:6.1f} us, from nodes {t_cheb * 1e6:5.1f} us "
              f"({t_exact / t_cheb:.1f}x); estimate {est:.2e}, error {err:.2e}")
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
