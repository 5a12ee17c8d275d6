"""Cost of the post-impact correction (control.correction: bezier) in the full-order model.

    python benchmarks/bench_correction.py [--repeat 7]

Prints, for law 1 with and without the correction, the best of ``repeat`` wall times of one plain step
and one exact monodromy (analysis.floquet.monodromy, 10 tangent columns) from the cycle's post-impact
state and from a state 1 mrad off the path (where the correction's coefficients and their tangents are
nonzero). No asserts of timing.
"""

from __future__ import annotations

import argparse
import time

from copwalk.analysis import floquet as fq
from copwalk.config import load_config
from copwalk.problem import Problem


def best(fn, repeat: int) -> float:
    out = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    print(f"{'correction':12s} {'state':8s} {'plain step':>12s} {'monodromy':>12s}")
    for kind in ("none", "bezier"):
        problem = Problem.from_config(load_config(None, [f"control.correction={kind}"]))
        z = fq.floquet(problem).fixed_state
        z_off = z.copy()
        z_off[:5] += 1e-3
        for label, state in (("cycle", z), ("off", z_off)):
            plain = best(lambda: fq.step_map(problem, state), args.repeat)
            mono = best(lambda: fq.monodromy(problem, state), args.repeat)
            print(f"{kind:12s} {label:8s} {plain * 1e3:9.1f} ms {mono * 1e3:9.1f} ms")


if __name__ == "__main__":
    main()
