"""The cost of one zero-dynamics row at an arbitrary s: the path's model (``zd_table.table_row``), the
interpolated table's (``zd_cheb_table.cheb_row``, law 2's switches on the rough map's corrected stretch),
and law 2's target series alone (``laws.target_speed``).

    python benchmarks/bench_rows.py [--rounds 15] [--calls 30000] [--height 0.003]

On the benchmark chain's map (law 2, K_vs 20, the correction; its corrected path at the foothold
``--height``): each kernel called ``--calls`` times over s in [0, s_c) inside one jitted loop, the rounds
alternating, the fastest and median time per call. No asserts.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--calls", type=int, default=30000)
    ap.add_argument("--height", type=float, default=0.003)
    a = ap.parse_args()
    from copwalk.analysis import mfpt as M
    from copwalk.config import load_config
    from copwalk.core.biped import TB_SIZE
    from copwalk.core.laws import target_speed
    from copwalk.core.path import PT_SIZE
    from copwalk.core.zd_cheb_table import row_at
    from copwalk.core.zd_table import N_COLS
    from copwalk.problem import Problem

    cfg = load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.006", "control.law=2", "control.kvs=20",
                             "mfpt.model=reduced", "control.correction=bezier"])
    problem = Problem.from_config(cfg)
    rm = M._rough_map(cfg, problem)
    L = rm.landing(a.height)
    if L.corr_path is None:
        raise SystemExit(f"the foothold {a.height} m has no interpolated corrected table")
    s_c = rm.s_c

    @numba.njit
    def rows(p, coeffs, cop, lp, n):
        row, pt, w = np.empty(N_COLS), np.empty(PT_SIZE), np.empty(TB_SIZE + 12)
        acc = 0.0
        for k in range(n):
            row_at(p, coeffs, cop, lp, s_c * k / n, 0, pt, w, row)
            acc += row[2]
        return acc

    @numba.njit
    def target(lp, n):
        acc = 0.0
        for k in range(n):
            v, d, dd = target_speed(lp, s_c * k / n)
            acc += v + d + dd
        return acc

    cases = {"table_row (the path's model)": lambda n: rows(rm.p, L.corr_coeffs, rm.cop, rm.lp, n),
             "cheb_row (the interpolated table's)": lambda n: rows(rm.p, L.corr_path, rm.cop, rm.lp, n),
             "target_speed (law 2's target)": lambda n: target(rm.lp, n)}
    for f in cases.values():
        f(10)  # compiled
    times = {k: [] for k in cases}
    for _ in range(a.rounds):
        for k, f in cases.items():
            t0 = time.perf_counter()
            f(a.calls)
            times[k].append((time.perf_counter() - t0) / a.calls * 1e6)
    for k, v in times.items():
        v.sort()
        print(f"{k:38s} fastest {v[0]:.3f} us, median {v[len(v) // 2]:.3f} us a call")


if __name__ == "__main__":
    main()
