"""Cost of the exact monodromy (variational equations with saltation) against one plain step.

    python benchmarks/bench_monodromy.py [--repeat 7]

For law 1 and law 2 (K_vs = 2 and 20), at the Floquet tolerance (rtol = atol = 1e-12), from the
full-order cycle's post-impact state, best of ``repeat`` wall-clock times of:

  * one plain step (copwalk.analysis.floquet.step_map: the closed loop alone);
  * one exact monodromy (copwalk.analysis.floquet.monodromy: 10 tangent columns, their error control);
  * the linearised step of the gait sensitivity norm (13 columns: + ground, two push columns, ankle torque);
  * the finite-difference DP that was the only method before 0.2 (20 plain steps);
  * a whole `floquet()` call, monodromy and fd.

and the ratios to one plain step, measured in the same run. No asserts: the issue's target is that
the monodromy costs at most 5 plain steps.
"""

from __future__ import annotations

import argparse
import time

from copwalk.analysis.floquet import floquet, jacobian, monodromy, step_map
from copwalk.analysis.gsn import linearised_step
from copwalk.config import load_config
from copwalk.problem import Problem


def best(fn, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return min(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    cases = [("law 1", ["control.law=1"]), ("law 2, K_vs = 2", ["control.law=2", "control.kvs=2"]),
             ("law 2, K_vs = 20", ["control.law=2", "control.kvs=20"])]
    print(f"{'case':18s} {'plain step':>11s} {'monodromy':>16s} {'GSN step':>16s} {'fd DP':>16s} "
          f"{'floquet()':>10s} {'floquet fd':>11s}")
    for name, sets in cases:
        problem = Problem.from_config(load_config(None, sets))
        fl = floquet(problem)  # warm: compiles, and gives the cycle
        z = fl.fixed_state
        floquet(problem, method="fd")
        t_plain = best(lambda: step_map(problem, z), args.repeat)
        t_mono = best(lambda: monodromy(problem, z), args.repeat)
        t_gsn = best(lambda: linearised_step(problem, z), args.repeat)
        t_fd = best(lambda: jacobian(problem, z), max(2, args.repeat // 3))
        t_fl = best(lambda: floquet(problem), max(2, args.repeat // 3))
        t_flfd = best(lambda: floquet(problem, method="fd"), 2)
        r = lambda t: f"{t * 1e3:7.2f} ms {t / t_plain:4.1f}x"  # noqa: E731
        print(f"{name:18s} {t_plain * 1e3:8.2f} ms {r(t_mono):>16s} {r(t_gsn):>16s} {r(t_fd):>16s} "
              f"{t_fl * 1e3:7.1f} ms {t_flfd * 1e3:8.1f} ms")


if __name__ == "__main__":
    main()
