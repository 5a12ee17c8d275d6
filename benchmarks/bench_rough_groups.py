"""Law 1's reduced MFPT chain by parts, on the compiled batch (copwalk.core.rough_groups) and the kernels it calls.

    python benchmarks/bench_rough_groups.py [--reps 7] [--nodes 24,32,40,48]

The config of benchmarks/bench_mfpt_reduced.py (200 bins x 8 strata, sigma 6 mm, the correction, no cone).
Prints: the chain's CPU time (the fastest of --reps, each on a new map: every height new) and its MFPT to the
bit (repr); per height of the chain's (its distinct heights, the landed ones for the record) the landing
kernel, the closed-form record and the samples of the corrected stretch's guard that level_crossing
evaluates against all; and for each node count of the closed form (--nodes; the map's is 48, refined to
twice that where it is not exact) the chain's CPU time, how many records are exact on n nodes, on 2n, on
neither, and the MFPT (another node count: the same to ~1e-14, not bit for bit). No asserts.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np


def _chain(cfg, reps):
    from copwalk.analysis import mfpt as M

    best, res = np.inf, None
    for _ in range(reps):
        M._ROUGH.clear()  # a new map: every height new, as in bench_mfpt_reduced.py
        c0 = time.process_time()
        res = M.build_chain(cfg)
        best = min(best, time.process_time() - c0)
    return best, res


def _per_call(fn, args_list):
    fn(*args_list[0])
    c0 = time.process_time()
    for a in args_list:
        fn(*a)
    return (time.process_time() - c0) / len(args_list) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--nodes", default="24,32,40,48")
    a = ap.parse_args()
    from copwalk.analysis import mfpt as M
    from copwalk.config import load_config
    from copwalk.core import rough_landing as rl
    from copwalk.core import zd_affine as za
    from copwalk.core import status
    from copwalk.problem import rough as R
    from copwalk.problem.rough_affine import AffineStretch

    sets = ["terrain.distribution=normal", "terrain.sigma=0.006", "control.law=1", "mfpt.samples=8",
            "mfpt.model=reduced", "control.correction=bezier"]
    M.build_chain(load_config(None, sets + ["mfpt.bins=10"]))  # compiled
    cfg = load_config(None, sets + ["mfpt.bins=200"])
    heights = []
    real = R.RoughMap.transitions

    def spy(self, sdots, hs):
        heights.append(np.asarray(hs, float).copy())
        return real(self, sdots, hs)

    R.RoughMap.transitions = spy
    cpu, res = _chain(cfg, 1)
    R.RoughMap.transitions = real
    hs = np.unique(np.concatenate(heights))
    cpu, res = _chain(cfg, a.reps)
    print(f"chain: {cpu:.4f} s CPU (fastest of {a.reps}), MFPT {res.mfpt!r}, {hs.shape[0]} distinct heights, "
          f"load {os.getloadavg()[0]:.1f}")
    rm = next(iter(M._ROUGH.values()))
    cc = np.empty((5, max(rm.coeffs.shape[1], 5)))
    args = [(rm.p, rm.coeffs, rm.cop, rm.cl_lp, rm.ctrl, rm._tag, float(h), rm.post_knots, rm.post_soles,
             rm.corr_knots, rm._mid_s, rm._mid_g, rm.q_0, rm.d1_0, rm._sc_pow, rm.s_c, rm.section, rm.restart,
             R.MISSED_S, R.GUARD_XTOL, R.RTOL, cc) for h in hs]
    t_land = _per_call(rl.landing_kernel, args)
    landed = []
    for h in hs:
        L = rm._landing(float(h))
        if L.code == status.COMPLETED and L.code2 == status.COMPLETED:
            landed.append(np.ascontiguousarray(L.corr_coeffs))
    rec = np.empty(za.record_size(rm.affine.grid))
    t_rec = _per_call(za.path_record, [(rm.affine.grid, rm.p, c, rm.cop, rm.lp, rm.mu, rec) for c in landed])
    evaluated = []
    for c in landed:  # the samples level_crossing evaluates: where it stops, or all it skips past
        rate, curv = rl.swing_bounds(rm.p, c, rm.corr_knots[0], rm.corr_knots[-1])
        n, k, armed = 0, 0, False
        g = np.empty(rm.corr_knots.shape[0])
        rm_h = rm._guard(c, rm.corr_knots, 0.0)
        g[:] = rm_h
        s = rm.corr_knots
        while k < s.shape[0]:  # level_crossing's walk, counted (its reach as the kernel computes it)
            n += 1
            if armed and not g[k] > 0.0:
                break
            armed = armed or g[k] > 0.0
            r = abs(g[k]) - rl.GUARD_SLACK
            reach = r / rate
            if r > 0.0:
                one = np.array([s[k]])
                eps = 1e-7  # the slope by a central difference (counting only)
                gp = (rm._guard(c, one + eps, 0.0)[0] - rm._guard(c, one - eps, 0.0)[0]) / (2 * eps)
                reach = max(reach, 2 * r / (abs(gp) + np.sqrt(gp * gp + 2 * curv * r)))
            s_e = s[k]
            k += 1
            while k < s.shape[0] and s[k] - s_e < reach:
                k += 1
        evaluated.append(n)
    print(f"per height: landing kernel {t_land:.1f} us ({hs.shape[0]} heights), closed-form record {t_rec:.1f} us "
          f"({len(landed)} landed), the corrected stretch's guard at {np.mean(evaluated):.1f} of "
          f"{rm.corr_knots.shape[0]} samples (about: the slope by differences)")
    orig = R.RoughMap.__init__
    for n_nodes in [int(x) for x in a.nodes.split(",")]:
        def init(self, *args, n_nodes=n_nodes, **kw):
            orig(self, *args, **kw)
            if self.affine is not None:
                self.affine = AffineStretch(self, n_nodes, refine=1)

        R.RoughMap.__init__ = init
        cpu, res = _chain(cfg, a.reps)
        rm = next(iter(M._ROUGH.values()))
        on_n = on_2n = neither = 0
        for c in landed:
            r1 = np.empty(za.record_size(rm.affine.grid))
            za.path_record(rm.affine.grid, rm.p, c, rm.cop, rm.lp, rm.mu, r1)
            r2 = np.empty(r1.shape[0])
            za.path_record(rm.affine.finer.grid, rm.p, c, rm.cop, rm.lp, rm.mu, r2)
            on_n += bool(r1[za.H_OK])
            on_2n += bool(not r1[za.H_OK] and r2[za.H_OK])
            neither += bool(not r1[za.H_OK] and not r2[za.H_OK])
        print(f"{n_nodes} nodes: chain {cpu:.4f} s CPU, records exact on {n_nodes}: {on_n}, on {2 * n_nodes}: {on_2n}, "
              f"on neither: {neither}; MFPT {res.mfpt!r}")
    R.RoughMap.__init__ = orig


if __name__ == "__main__":
    main()
