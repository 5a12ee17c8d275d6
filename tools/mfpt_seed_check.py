"""The Monte Carlo walks' own height sequences judged by one survivable interval: is a gap between the
chain's MFPT and the walks' mean the physics or the sample?

    python tools/mfpt_seed_check.py --sigma 0.004 --sigma 0.005 --sigma 0.006 [--walks 1000] [--set KEY=VALUE]

For each sigma: the survivable interval [h_lo, h_hi] of one step from the cycle's section sdot
(bisection to 1e-5 m on full-order transitions, as the chain does), then, for walk k, the heights
that ``copwalk mfpt --monte-carlo`` draws for it (stream k + 1 of terrain.seed) and the first step
whose height falls outside the interval. If the full-order walks' mean equals this one's, the walks
fail where the chain says and the gap to the chain is the sample's; the chain's p = F(h_lo) + 1 - F(h_hi)
gives 1/p beside it.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import scipy.stats

from copwalk.analysis import mfpt as M
from copwalk.analysis.terrain import draw_heights, rng_of
from copwalk.config import load_config
from copwalk.problem import Problem


def interval(problem, sdot, sigma):
    step = M.one_step_map(problem.config, problem)
    lo, _ = M._edge(step, sdot, 0.0, -M.TAIL_SIGMAS * sigma)
    hi, _ = M._edge(step, sdot, 0.0, M.TAIL_SIGMAS * sigma)
    return lo, hi


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sigma", type=float, action="append", required=True)
    ap.add_argument("--walks", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    print("| sigma [mm] | survivable interval at the cycle [mm] | 1/p [steps] | walks' first height outside: mean +- s.e. |")
    print("|---|---|---|---|")
    for sigma in a.sigma:
        cfg = load_config(None, a.set + ["terrain.distribution=normal", f"terrain.sigma={sigma}"])
        problem = Problem.from_config(cfg)
        lo, hi = interval(problem, M.cycle_section_sdot(problem), sigma)
        p = scipy.stats.norm.cdf(lo / sigma) + scipy.stats.norm.sf(hi / sigma)
        first = []
        for k in range(a.walks):
            h = draw_heights(cfg.terrain, a.steps, rng_of(cfg.terrain, k + 1))
            out = np.flatnonzero((h < lo) | (h > hi))
            first.append(out[0] + 1 if out.size else a.steps)
        v = np.array(first, float)
        print(f"| {sigma * 1e3:g} | [{lo * 1e3:.3f}, {hi * 1e3:.3f}] | {1 / p:.4g} | "
              f"{v.mean():.4g} +- {v.std(ddof=1) / math.sqrt(len(v)):.2g} |")


if __name__ == "__main__":
    main()
