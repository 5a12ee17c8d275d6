"""Speed of the gait design (issue 11). Plain script: `PYTHONPATH=. python benchmarks/bench_optimize.py`.

Prints, from one run on the paper's footed robot (optimize.grid = 200, 18 free variables):
- one evaluation of the objective and every constraint (values only), best of 20;
- one exact gradient (18 complex-step evaluations);
- one whole start of SLSQP (the run's own wall time, with its iteration count), on one process.
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from copwalk.config import load_config  # noqa: E402
from copwalk.optimize.design import Design  # noqa: E402
from copwalk.optimize.solve import run_start  # noqa: E402


def best(f, repeat=20):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    cfg = load_config(None, ["optimize.free=[path.q_end, path.dq_end, path.q_mid, path.alpha, cop.start, cop.end]",
                             "optimize.max_iter=400"])
    design = Design(cfg)
    n = len(design.vars)
    rng = np.random.default_rng(0)
    design.gradient(np.zeros(n))  # compile
    m = len(design.evaluate(np.zeros(n))["c"])

    def values():
        design._values.clear()
        design.evaluate(rng.normal(0, 0.01, n))

    def gradient():
        design._grads.clear()
        design.gradient(rng.normal(0, 0.01, n))

    print(f"one evaluation (objective + {m} constraint values): {best(values) * 1e3:.2f} ms")
    print(f"one exact gradient ({n} complex-step evaluations): {best(gradient, 5) * 1e3:.1f} ms")
    out = run_start(design, np.zeros(n))
    print(f"one start: {out.seconds:.1f} s, {out.iterations} iterations, {out.evaluations} objective evaluations, "
          f"feasible {out.feasible}, objective 1 -> {out.objective:.4f}")


if __name__ == "__main__":
    main()
