"""Law 1's corrected stretch in closed form (copwalk.core.zd_affine) against the RK4 step it replaces.

    python benchmarks/bench_zd_affine.py [--heights 40] [--friction 0.7]

Per foothold height (CPU time, process_time): RoughMap's corrected table (501 rows over [0, s_c]) and
the closed form's record (the table at the Chebyshev nodes, the quadrature, the bounds per interval);
per transition: RoughMap._seg (RK4 over the table) from Python, zd_affine.verdict from Python and in a
compiled loop (as a batch of transitions would call it). Last, the MFPT chain (mfpt.bins x mfpt.samples,
law 1) with RoughMap(closed_form=False) (RK4 over the fine table) and RoughMap (the closed form): CPU time and the largest
difference of the chain's mean first passage time. Prints figures; no asserts.
"""

from __future__ import annotations

import argparse

import numpy as np
from numba import njit

from cpu_timing import CLK, per_call  # noqa: E402  (benchmarks/cpu_timing.py, beside this script)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--heights", type=int, default=40)
    ap.add_argument("--friction", type=float, default=0.7)
    ap.add_argument("--bins", type=int, default=200)
    ap.add_argument("--samples", type=int, default=8)
    a = ap.parse_args()
    from copwalk.config import load_config
    from copwalk.core import zd_affine as za
    from copwalk.problem import Problem
    from copwalk.problem.rough import RoughMap
    from copwalk.problem.rough_affine import AffineStretch

    @njit
    def records(grid, p, ccs, cop, lp, mu, out):
        for i in range(ccs.shape[0]):
            za.path_record(grid, p, ccs[i], cop, lp, mu, out[i])

    @njit
    def verdicts(rec, zs, out):
        for i in range(zs.shape[0]):
            out[i] = za.verdict(rec, zs[i])[1]

    base = ["mfpt.model=reduced", "control.correction=bezier", "terrain.distribution=normal", "terrain.sigma=0.006"]
    for sets in ([], [f"terrain.friction={a.friction!r}"]):
        rm = RoughMap(Problem.from_config(load_config(None, base + sets)), closed_form=False)
        aff = AffineStretch(rm)
        hs = np.linspace(-0.012, 0.012, a.heights)
        Ls = [rm.landing(float(h)) for h in hs]
        aff.record(Ls[0].corr_coeffs, Ls[0].s_end2)
        c0 = CLK()
        for L in Ls:
            rm._build(L.corr_coeffs, rm.corr_knots, rm.corr_pts)
        t_table = (CLK() - c0) / len(Ls)
        c0 = CLK()
        recs = [aff.record(L.corr_coeffs, L.s_end2) for L in Ls]
        t_rec = (CLK() - c0) / len(Ls)
        ccs = np.ascontiguousarray([L.corr_coeffs for L in Ls])
        outs = np.empty((len(Ls), recs[0].shape[0]))
        records(aff.grid, rm.p, ccs, rm.cop, rm.lp, rm.mu, outs)
        c0 = CLK()
        for _ in range(10):
            records(aff.grid, rm.p, ccs, rm.cop, rm.lp, rm.mu, outs)
        t_rec_jit = (CLK() - c0) / len(Ls) / 10
        L, rec = Ls[len(Ls) // 2], recs[len(Ls) // 2]
        t_seg = per_call(lambda: rm._seg(L.corr, L.corr_coeffs, 1.0, True), 2000)
        t_py = per_call(lambda: za.verdict(rec, 1.0), 20000)
        zs = np.geomspace(0.01, 20.0, 200_000)
        out = np.empty_like(zs)
        verdicts(rec, zs, out)
        c0 = CLK()
        verdicts(rec, zs, out)
        t_jit = (CLK() - c0) / zs.shape[0]
        ok = sum(int(r[za.H_OK]) for r in recs)
        print(f"mu {rm.mu:g}, {len(Ls)} heights in [-12, 12] mm ({ok} with H_OK), {len(rm.corr_pts)} table rows, "
              f"{aff.grid.half.shape[0]} piece(s) x {aff.n_nodes} nodes:")
        print(f"  per height: corrected table {t_table * 1e6:.1f} us; closed-form record {t_rec * 1e6:.1f} us "
              f"from Python (AffineStretch.record), {t_rec_jit * 1e6:.1f} us in a compiled loop")
        print(f"  per transition: RK4 over the table {t_seg * 1e6:.2f} us; verdict from Python {t_py * 1e6:.2f} us, "
              f"in a compiled loop {t_jit * 1e9:.1f} ns")




def chain(bins: int, samples: int) -> None:
    from copwalk.analysis import mfpt as M
    from copwalk.config import config_hash, load_config
    from copwalk.problem import Problem
    from copwalk.problem.rough import RoughMap

    sets = ["mfpt.model=reduced", "control.correction=bezier", "terrain.distribution=normal", "terrain.sigma=0.006",
            f"mfpt.bins={bins}", f"mfpt.samples={samples}"]
    cfg = load_config(None, sets)
    pb = Problem.from_config(cfg)
    out = {}
    for closed in (False, True, False, True):  # twice each: the second warm
        M._ROUGH.clear()
        M._ROUGH[config_hash(cfg)] = RoughMap(pb, closed_form=closed)
        c0 = CLK()
        res = M.build_chain(cfg)
        out[closed] = (CLK() - c0, res)
    (t_rk, r_rk), (t_af, r_af) = out[False], out[True]
    print(f"MFPT chain {bins} bins x {samples} strata: RK4 {t_rk:.3f} s CPU, closed form {t_af:.3f} s CPU")
    same = np.array_equal(r_rk.q_rows, r_af.q_rows) and np.array_equal(r_rk.q_cols, r_af.q_cols)
    dq = np.max(np.abs(r_rk.q_vals - r_af.q_vals)) if same else np.inf
    print(f"  the chain's Q: the same entries {same}, largest difference {dq:.1e}; p_fall's "
          f"{np.max(np.abs(r_rk.p_fall - r_af.p_fall)):.1e}; lambda2 {r_rk.lambda2:.12g} vs {r_af.lambda2:.12g}")


if __name__ == "__main__":
    main()
    chain(200, 8)
