"""Law 2's corrected stretches in the reduced MFPT chain: how many hold the CoP at a foot edge (the heel or the
toe) and how many switch branch inside [0, s_c] (why law 1's closed form, an affine zero dynamics with the CoP
at l^d, has no direct law-2 counterpart: docs/robustness.md, "Speed").

    PYTHONPATH=. python tools/law2_branch_stats.py [--kvs 20] [--sigma 0.006] [--bins 200]

Runs the chain of benchmarks/bench_mfpt_reduced.py (law 2, the correction, no cone), records every transition
it asks, then re-runs each one's corrected stretch with the zero dynamics' recorded step (RC_COP: the CoP at
each row) and counts. Prints a table; no asserts.
"""

from __future__ import annotations

import argparse
import math

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--kvs", type=float, default=20.0)
    ap.add_argument("--sigma", type=float, default=0.006)
    ap.add_argument("--bins", type=int, default=200)
    a = ap.parse_args()
    from copwalk.analysis.mfpt import build_chain
    from copwalk.config import load_config
    from copwalk.core import status
    from copwalk.core import zero_dynamics as zd
    from copwalk.problem import rough as R

    asked: list[tuple[object, np.ndarray, np.ndarray]] = []
    original = R.RoughMap.transitions

    def recording(self, sdots, hs):
        asked.append((self, np.array(sdots, float).ravel(), np.array(hs, float).ravel()))
        return original(self, sdots, hs)

    R.RoughMap.transitions = recording
    sets = ["terrain.distribution=normal", f"terrain.sigma={a.sigma!r}", "control.law=2", f"control.kvs={a.kvs!r}",
            "mfpt.samples=8", "mfpt.model=reduced", "control.correction=bezier", f"mfpt.bins={a.bins}"]
    res = build_chain(load_config(None, sets))
    R.RoughMap.transitions = original
    n = held_start = switched = all_edge = failed = 0
    heights: set[float] = set()
    for rm, sdots, hs in asked:
        tol = 1e-12
        for sd, h in zip(sdots.tolist(), hs.tolist()):
            L = rm.landing(h)
            if L.code != status.COMPLETED or L.code2 == status.FELL_BACK or L.corr.shape[0] == 0:
                continue
            code, zeta = rm._from_section(sd, L.rows)
            if code == status.COMPLETED:
                code, zeta = rm._seg(L.tail, rm.coeffs, zeta, L.rows == 0)
            if code != status.COMPLETED:
                continue
            sd_plus = L.ratio * math.sqrt(2.0 * zeta)
            out = rm._run(L.corr, rm.lp, 0.5 * sd_plus * sd_plus, rm.l_min, rm.l_max, True, False, rm.p,
                          L.corr_coeffs, rm.cop)
            cop = out[9][:, zd.RC_COP]
            cop = cop[np.isfinite(cop)]
            edge = (np.abs(cop + rm.l_min) < tol) | (np.abs(cop - rm.l_max) < tol)
            n += 1
            heights.add(h)
            held_start += bool(edge.size and edge[0])
            all_edge += bool(edge.size and edge.all())
            switched += bool(edge.any() and not edge.all())
            failed += int(out[0]) != status.COMPLETED
    print(f"law 2, K_vs {a.kvs:g}, sigma {a.sigma * 1e3:g} mm, {a.bins} bins x 8 strata: MFPT {res.mfpt:.6g}")
    print("| corrected stretches run | distinct heights | CoP at an edge at s = 0 | at an edge throughout "
          "| switching branch inside | failing |")
    print("|---|---|---|---|---|---|")
    print(f"| {n} | {len(heights)} | {held_start} | {all_edge} | {switched} | {failed} |")


if __name__ == "__main__":
    main()
