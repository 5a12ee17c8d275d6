"""The reduced MFPT chain (mfpt.model=reduced) against full-order Monte Carlo walks, with the
post-impact correction (issue 27), and the MFPT at one sigma with and without the correction.

    python tools/mfpt_reduced_check.py [--sigma 0.012 --sigma 0.013 --sigma 0.014] [--walks 1000]
        [--workers 2] [--six 0.006 [--six-full]] [--set KEY=VALUE]

For each case (law 1; law 2 K_vs = 2 and 20) and sigma: the reduced chain (control.correction=bezier,
the default 1000 bins and 16 strata unless --set) and N full-order walks with the same correction
(``copwalk mfpt --monte-carlo``'s walks: from the cycle, stream k + 1 of terrain.seed); the chain's
expected steps from the cycle inside the walks' 95 % interval or not. Then, at sigma = --six, the
MFPT of each case: the reduced chain with the correction and, with --six-full, the full-order chain
with it and without it (today's model). Prints markdown tables and the times. First it checks
that the full-order loop applies the correction (one transition against the reduced map, 1e-6):
on a tree without it, it stops with exit 1.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

CASES = ((1, 20.0, "law 1"), (2, 2.0, "law 2, K_vs = 2"), (2, 20.0, "law 2, K_vs = 20"))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sigma", type=float, action="append")
    ap.add_argument("--walks", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--six", type=float, default=0.006, help="the sigma of the with / without table (0: none)")
    ap.add_argument("--six-full", action="store_true",
                    help="also the full-order chains (with and without the correction) at --six")
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    sigmas = a.sigma or [0.012, 0.013, 0.014]
    from copwalk.analysis import mfpt as M
    from copwalk.cli.pool import pool_map
    from copwalk.config import load_config
    from copwalk.problem import Problem
    from copwalk.problem.rough import RoughMap

    def cfg_of(law, kvs, sigma, model, corr="bezier"):
        return load_config(None, ["terrain.distribution=normal", f"terrain.sigma={sigma!r}", f"control.law={law}",
                                  f"control.kvs={kvs!r}", f"control.correction={corr}", f"mfpt.model={model}"]
                           + a.set)

    pr = Problem.from_config(cfg_of(1, 20.0, sigmas[0], "full"))
    r, f = RoughMap(pr).transition(2.3, -0.006), M.transition(pr, 2.3, -0.006)
    if not abs(r[1] - f[1]) < 1e-6:
        print(f"the full-order closed loop does not apply control.correction (reduced {r[1]!r}, full {f[1]!r})")
        sys.exit(1)
    print("| case | sigma [mm] | reduced chain: MFPT [steps] | expected steps from the cycle | failures | "
          "full-order Monte Carlo: walks, mean +- s.e. [95 % CI] | censored | chain inside | times [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    with pool_map(a.workers) as pmap:
        for law, kvs, name in CASES:
            for sigma in sigmas:
                t0 = time.perf_counter()
                ch = M.build_chain(cfg_of(law, kvs, sigma, "reduced"))
                t1 = time.perf_counter()
                full = cfg_of(law, kvs, sigma, "full")
                steps, codes = M.monte_carlo(full, a.walks, pmap)
                t2 = time.perf_counter()
                n = len(steps)
                mean = float(steps.mean())
                se = float(steps.std(ddof=1) / math.sqrt(n))
                lo, hi = mean - 1.96 * se, mean + 1.96 * se
                cens = int(sum(int(c) in [int(x) for x in M.CENSORED] for c in codes))
                inside = "yes" if lo <= ch.start_expected_steps <= hi else "**no**"
                modes = ", ".join(f"{k} {v:.0%}" for k, v in ch.failure_modes().items() if v >= 0.005)
                print(f"| {name} | {sigma * 1e3:g} | {ch.mfpt:.4g} | {ch.start_expected_steps:.4g} | {modes} | "
                      f"{n}, {mean:.4g} +- {se:.2g} [{lo:.4g}, {hi:.4g}] | {cens} | {inside} | "
                      f"{t1 - t0:.1f} / {t2 - t1:.1f} |", flush=True)
        if a.six:
            print(f"\nsigma = {a.six * 1e3:g} mm:\n")
            print("| case | reduced chain, correction [steps] | " + ("full-order chain, correction [steps] | "
                  "full-order chain, no correction [steps] | " if a.six_full else "") + "times [s] |")
            print("|---|---|" + ("---|---|" if a.six_full else "") + "---|")
            for law, kvs, name in CASES:
                out, times = [], []
                runs = (("reduced", "bezier"), ("full", "bezier"), ("full", "none")) if a.six_full else (("reduced", "bezier"),)
                for model, corr in runs:
                    t0 = time.perf_counter()
                    ch = M.build_chain(cfg_of(law, kvs, a.six, model, corr), pmap)
                    times.append(time.perf_counter() - t0)
                    modes = ", ".join(f"{k} {v:.0%}" for k, v in ch.failure_modes().items() if v >= 0.005)
                    out.append(f"{ch.mfpt:.4g} ({modes})")
                print(f"| {name} | {' | '.join(out)} | {' / '.join(f'{t:.1f}' for t in times)} |", flush=True)


if __name__ == "__main__":
    main()
