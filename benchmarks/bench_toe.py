"""Speed of the reduced analysis with the toe-rotation sub-phase against the flat foot (issue 26).

    python benchmarks/bench_toe.py [--repeat 7]

Prints, from one run (ratios are only meaningful within a run), for the paper's gait and for
configs/toe-roll.yaml, law 1 and law 2: the analysis (table + fixed point + exact slope + basin:
``copwalk.problem.reduced.tabulate`` then ``search_cycle``, the table rebuilt each time) and the whole
``copwalk.analysis.poincare.analyse`` on a cached problem; then the toe/flat ratios (the target: a
law-1 analysis with toe rotation within 2x the flat-foot one). No asserts.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from copwalk.analysis.poincare import analyse
from copwalk.config import load_config, with_overrides
from copwalk.problem import Problem
from copwalk.problem.reduced import search_cycle, tabulate

TOE = Path(__file__).resolve().parent.parent / "configs" / "toe-roll.yaml"


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    repeat = ap.parse_args().repeat
    out = {}
    for name, base in (("flat", load_config()), ("toe", load_config(TOE))):
        for law in (1, 2):
            cfg = with_overrides(base, [f"control.law={law}"])
            pr = Problem.from_config(cfg)
            grid = cfg.analysis.grid

            def reduced():
                search_cycle(tabulate(pr.pc, pr.reference, pr.cop, pr.lp, grid, pr.target))
            reduced()  # compile / warm
            analyse(cfg)
            out[name, law] = (best(reduced, repeat), best(lambda: analyse(cfg), max(3, repeat // 2)))
            a, b = out[name, law]
            print(f"{name:5s} law {law}: table + cycle + slope + basin {a * 1e3:8.2f} ms   analyse {b * 1e3:8.2f} ms")
    for law in (1, 2):
        (fa, fb), (ta, tb) = out["flat", law], out["toe", law]
        print(f"law {law}: toe / flat  reduced analysis {ta / fa:.2f}x, analyse {tb / fb:.2f}x"
              + ("   (target: within 2x)" if law == 1 else ""))


if __name__ == "__main__":
    main()
