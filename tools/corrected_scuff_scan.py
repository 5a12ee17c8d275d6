"""Where the reduced map's swing foot meets the next foothold on the corrected stretch (a scuff before s_c: the
one landing its compiled batches hand to the Python path, tests/problem/test_rough_groups.py).

    python tools/corrected_scuff_scan.py [--lo -0.08] [--hi 0.08] [--n 321] [--impact-h H]

For the paper's gait, the HZD example and every gait in configs/optimized (law 2, K_vs 20, the correction, its
blend s_c = mfpt.section = 0.5 and 0.8), each foothold height of the grid's landing by the map's Python path
(RoughMap.landing), counted by (landing outcome, second outcome, a scuff before s_c), with the first and last height of
each class (a class need not be one interval). ``--impact-h``: the swing foot's contact counted that far above the ground (K_IMPACT_H;
default the gait's own). No asserts.
"""

from __future__ import annotations

import argparse
import glob

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lo", type=float, default=-0.08)
    ap.add_argument("--hi", type=float, default=0.08)
    ap.add_argument("--n", type=int, default=321)
    ap.add_argument("--impact-h", type=float, default=None)
    a = ap.parse_args()
    from copwalk.config import load_config
    from copwalk.outcomes import Outcome
    from copwalk.problem import Problem
    from copwalk.problem.rough import RoughMap

    hs = np.linspace(a.lo, a.hi, a.n)
    total = 0
    for f in [None, "configs/hzd-example.yaml"] + sorted(glob.glob("configs/optimized/*.yaml")):
        for blend in (0.5, 0.8):
            cfg = load_config(f, ["control.law=2", "control.kvs=20", "mfpt.model=reduced", "control.correction=bezier",
                                  f"control.blend={blend}", f"mfpt.section={blend}"])
            problem = Problem.from_config(cfg)
            if a.impact_h is not None:
                problem = problem.with_ctrl(K_IMPACT_H=a.impact_h)
            rm = RoughMap(problem)
            found: dict = {}
            for h in hs.tolist():
                L = rm.landing(h)
                key = (Outcome(L.code).label, Outcome(L.code2).label, bool(L.code == 0 and L.s_end2 < rm.s_c))
                found.setdefault(key, []).append(h)
            n = sum(len(v) for k, v in found.items() if k[2])
            total += n
            print(f"{f or 'paper.yaml'} s_c {blend}: corrected-stretch scuffs {n} of {len(hs)}; "
                  + "; ".join(f"{k[0]}/{k[1]}{' (scuff before s_c)' if k[2] else ''}: {len(v)} "
                              f"[{1e3 * v[0]:+.1f}, {1e3 * v[-1]:+.1f}] mm" for k, v in found.items()))
    print(f"heights with a scuff on the corrected stretch, all gaits: {total}")


if __name__ == "__main__":
    main()
