"""Where the reduced MFPT chain's time goes, and the floor that bounds its speed-up over the full-order chain.

    python benchmarks/bench_reduced_parts.py [--bins 200] [--samples 8] [--sigma 0.006] [--law 1 [--kvs 20]]

The chain of benchmarks/bench_mfpt_reduced.py (control.correction=bezier, mfpt.model=reduced), counted and
split: its transitions and distinct foothold heights; its time with every height new to the map (as it
runs) and with every height's landing already cached (the transitions alone), and with a map that costs
nothing (the chain's own bookkeeping). Then one height's parts (CPU time per call, process_time, so that
a loaded machine skews them less than the wall clock): the landing as a whole, the corrected table
(rows over [0, s_c], their cost per row), the swing foot's guard on the corrected stretch, the landing's
root on the nominal path; one transition whose landing is cached; one full-order transition
(analysis.mfpt.transition, the full-order chain's unit). Last, the error of the corrected stretch's
zeta(s_c) against the grid (RK4 on grid intervals per unit of s, against 4000), and, for law 1, whose
zeta equation is affine (zeta' = a(s) zeta + b(s)), the closed form zeta(s_c) = e^A (zeta0 + int e^-A b)
by Chebyshev quadrature on N nodes of the corrected path, and the cost of the map's own closed form
(copwalk.core.zd_affine: a height's record, a transition's verdict). The parts are timed on a map without
the closed form (RoughMap(closed_form=False), every law's path: the fine table and RK4). Prints figures;
no asserts.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections import Counter

import numpy as np
from numpy.polynomial import chebyshev as C

from cpu_timing import CLK, per_call  # noqa: E402  (benchmarks/cpu_timing.py, beside this script)


def with_grid(pb, n: int):
    """A RoughMap whose corrected stretch is on n intervals per unit of s (the rest on the problem's grid)."""
    from copwalk.problem.rough import RoughMap, _points

    rm = RoughMap(pb, closed_form=False)
    keep, rm.grid = rm.grid, n
    rm.corr_knots = np.ascontiguousarray(rm._knots(0.0, rm.s_c))
    rm.grid = keep
    rm.corr_pts = _points(rm.corr_knots)
    return rm


def chebyshev_operator(n: int):
    """(nodes u in [-1, 1], Q, w): for f at the nodes, Q f are int_{-1}^{u_j} f and w f is int_{-1}^{1} f, of
    f's interpolant on the n Chebyshev points (h-independent: once)."""
    u = np.sort(np.cos(np.pi * (np.arange(n) + 0.5) / n))
    V = C.chebvander(u, n - 1)
    cols = [C.chebint(c, lbnd=-1) for c in np.linalg.inv(V).T]  # the integral of each cardinal function
    Q = np.array([C.chebval(u, c) for c in cols]).T
    w = np.array([C.chebval(1.0, c) for c in cols])
    return u, Q, w


def chebyshev_zeta(rm, coeffs, zeta0: float, op) -> float:
    """Law 1's zeta(s_c) from zeta(0) = zeta0 on the corrected path ``coeffs``: zeta' = a zeta + b with
    a, b from the table at the operator's nodes (``op``: :func:`chebyshev_operator`)."""
    from copwalk.core import zd_table as zt

    u, Q, w = op
    half = 0.5 * rm.s_c
    T = zt.build_table(rm.p, coeffs, rm.cop, rm.lp, np.ascontiguousarray(half * (u + 1.0)))
    l = T[:, zt.C_LD]
    den = T[:, zt.C_D0] + l * T[:, zt.C_DL]
    a = -2.0 * (T[:, zt.C_A0] + l * T[:, zt.C_AL]) / den
    b = -(T[:, zt.C_G0] + l * T[:, zt.C_GL]) / den
    A = half * (Q @ a)
    return math.exp(half * (w @ a)) * (zeta0 + half * (w @ (np.exp(-A) * b)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bins", type=int, default=200)
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--sigma", type=float, default=0.006)
    ap.add_argument("--law", type=int, default=1)
    ap.add_argument("--kvs", type=float, default=20.0)
    a = ap.parse_args()
    from copwalk.analysis import mfpt as M
    from copwalk.config import config_hash, load_config
    from copwalk.problem import Problem

    sets = ["terrain.distribution=normal", f"terrain.sigma={a.sigma!r}", f"control.law={a.law}",
            f"control.kvs={a.kvs!r}", f"mfpt.samples={a.samples}", "mfpt.model=reduced", "control.correction=bezier"]
    M.build_chain(load_config(None, sets + ["mfpt.bins=10"]))  # compiled, cached
    cfg = load_config(None, sets + [f"mfpt.bins={a.bins}"])
    pb = Problem.from_config(cfg)
    key = config_hash(cfg)

    # ---- the chain, counted and split
    M._ROUGH.clear()
    t0, c0 = time.perf_counter(), CLK()
    M.build_chain(cfg)
    wall, cpu = time.perf_counter() - t0, CLK() - c0
    rm = M._ROUGH[key]
    rm.cache_size = 10**9
    rm.cache.clear()
    seen, asked = {}, []
    real = rm.transitions  # the chain asks its batches (analysis.mfpt_batch)

    def recording(sds, hs):
        out = real(sds, hs)
        for k, (sd, h) in enumerate(zip(sds.tolist(), hs.tolist())):
            asked.append(h)
            seen[sd, h] = (int(out[0][k]), float(out[1][k]), float(out[2][k]))
        return out

    def replaying(sds, hs):  # the same answers for nothing: the chain's own bookkeeping
        got = [seen[k] for k in zip(sds.tolist(), hs.tolist())]
        return (np.array([g[0] for g in got], dtype=np.int64), np.array([g[1] for g in got]),
                np.array([g[2] for g in got]))
    rm.transitions = recording
    M.build_chain(cfg)  # every landing into the cache, every transition recorded
    rm.transitions = real
    rm._sections.clear()
    c0 = CLK()
    M.build_chain(cfg)
    cached = CLK() - c0
    rm.transitions = replaying
    c0 = CLK()
    M.build_chain(cfg)
    null = CLK() - c0
    M._ROUGH.clear()
    heights = Counter(asked)
    n_tr, n_h = len(asked), len(heights)
    print(f"chain: {a.bins} bins x {a.samples} strata, sigma {a.sigma * 1e3:g} mm, law {a.law}"
          f"{'' if a.law == 1 else f' K_vs {a.kvs:g}'}: {n_tr} transitions, {n_h} distinct heights "
          f"({sum(1 for c in heights.values() if c == 1)} asked once); load {os.getloadavg()[0]:.1f}")
    print(f"  as it runs: {wall:.3f} s wall, {cpu:.3f} s CPU; every landing cached: {cached:.3f} s CPU; "
          f"the map's answers replayed (the chain's bookkeeping): {null:.3f} s CPU")

    # ---- one height's parts
    from copwalk.problem.rough import RoughMap, _points

    rm = RoughMap(pb, closed_form=False)
    sd0 = rm.section_sdot(pb.cycle.fixed_point / pb.alpha)
    hs = np.linspace(-0.008, 0.012, 200)
    for h in hs:
        rm._landing(float(h))
    c0 = CLK()
    for h in hs:
        rm._landing(float(h) + 1e-9)
    t_land = (CLK() - c0) / len(hs)
    L = rm._landing(0.003)
    cc = L.corr_coeffs
    rows = len(np.unique(rm.corr_pts))
    t_build = per_call(lambda: rm._build(cc, rm.corr_knots, rm.corr_pts), 200)
    t_gc = per_call(lambda: rm._guard(cc, rm.corr_knots, 0.0), 500)
    gp = rm._guard(rm.coeffs, rm.post_knots, 0.003, soles=rm.post_soles)
    t_root = per_call(lambda: rm._guard_crossing([(rm.coeffs, rm.post_knots, gp, 0.003)]), 500)
    t_seg = per_call(lambda: rm._seg(L.corr, cc, 1.0, True), 500)
    rm.transition(sd0, 0.003)
    t_tr = per_call(lambda: rm.transition(sd0, 0.003), 3000)
    t_full = per_call(lambda: M.transition(pb, sd0, 0.003), 20)
    t_rest = t_land - t_build - t_gc - t_root
    print(f"one height: landing {t_land * 1e6:.0f} us (the rest of it, {t_rest * 1e6:.0f} us: Python and small kernels);"
          f" corrected table {rows} rows over [0, {rm.s_c:g}] "
          f"({len(rm.corr_pts)} points) {t_build * 1e6:.0f} us ({t_build / rows * 1e6:.2f} us a row); guard on "
          f"the corrected stretch {t_gc * 1e6:.0f} us; landing root {t_root * 1e6:.0f} us")
    print(f"one transition, landing cached: {t_tr * 1e6:.1f} us (RK4 over the corrected table {t_seg * 1e6:.1f} us); "
          f"one full-order transition: {t_full * 1e3:.2f} ms")
    full_chain = n_tr * t_full
    floor = n_h * t_build + n_tr * t_seg + null
    print(f"full-order chain ~ {n_tr} x {t_full * 1e3:.2f} ms = {full_chain:.2f} s; the reduced chain's tables "
          f"and RK4 alone (heights x table + transitions x RK4 + bookkeeping) {floor:.3f} s: ratio <= "
          f"{full_chain / floor:.0f}; at 100x the whole chain has {full_chain / 100 * 1e3:.0f} ms")
    rest = n_h * (t_land - t_build) + n_tr * (t_tr - t_seg) + null
    print(f"everything but the corrected table and its RK4 (heights x (landing - table) + transitions x (transition "
          f"- RK4) + bookkeeping) {rest:.3f} s: ratio <= {full_chain / rest:.0f} with those two free")

    # ---- accuracy of the corrected stretch against its rows
    ref = with_grid(pb, 4000)
    cases = [(h, z) for h in (-0.006, -0.002, 0.003, 0.008) for z in (1.0, 3.0)]
    refs = {}
    for h, z in cases:
        Lr = ref.landing(h)
        refs[h, z] = (Lr, ref._seg(Lr.corr, Lr.corr_coeffs, z, True)[1])
    for n in (500, 250, 100, 50):
        m = with_grid(pb, n)
        err = max(abs(m._seg(m.landing(h).corr, m.landing(h).corr_coeffs, z, True)[1] - zr) / zr
                  for (h, z), (_, zr) in refs.items())
        print(f"RK4 on {n} intervals per unit ({len(np.unique(m.corr_pts))} rows): zeta(s_c) rel. error {err:.1e}")
    if a.law == 1:
        for n in (12, 16, 24, 32):
            op = chebyshev_operator(n)
            err = max(abs(chebyshev_zeta(ref, Lr.corr_coeffs, z, op) - zr) / zr for (h, z), (Lr, zr) in refs.items())
            t_n = per_call(lambda: chebyshev_zeta(ref, cc, 1.0, op), 1000)
            print(f"law 1 closed form, Chebyshev on {n} rows: zeta(s_c) rel. error {err:.1e}, {t_n * 1e6:.0f} us")
        from copwalk.core import zd_affine as za

        cf = RoughMap(pb)  # the map's own closed form (copwalk.problem.rough_affine, copwalk.core.zd_affine)
        rec = cf.affine.record(cc, cf.section)
        t_rec = per_call(lambda: cf.affine.record(cc, cf.section), 1000)
        t_ver = per_call(lambda: za.verdict(rec, 1.0), 20000)
        print(f"the map's closed form ({cf.affine.n_nodes} nodes a piece, {2 * cf.affine.n_nodes} where not exact): a height's record {t_rec * 1e6:.0f} us (for the "
              f"table's {t_build * 1e6:.0f} us), a transition's verdict from Python {t_ver * 1e6:.2f} us (for RK4's "
              f"{t_seg * 1e6:.1f} us)")


if __name__ == "__main__":
    main()
