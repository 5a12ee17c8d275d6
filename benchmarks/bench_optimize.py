"""Speed of the gait design (issue 11). Plain script: `PYTHONPATH=. python benchmarks/bench_optimize.py`
(from any folder: the configs are found beside this file).

Prints, from one run on the paper's footed robot (optimize.grid = 200), for law 1 (J, 18 free
variables), law 1 with the GSN as objective, and law 2 (K_vs = 5, J, 17 free variables with its target,
started from configs/optimized/paper-law2-J.yaml's neighbourhood: the law-1 J optimum):
- one evaluation of the objective and every constraint (values only), best of 20;
- one exact gradient (one complex-step evaluation per free variable);
- one whole start of SLSQP (the run's own wall time, with its iteration count), on one process.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from copwalk.config import load_config  # noqa: E402
from copwalk.optimize.design import Design  # noqa: E402
from copwalk.optimize.solve import run_start  # noqa: E402


ROOT = Path(__file__).resolve().parents[1]  # the repository: its configs/optimized/*.yaml
OPTIMUM = str(ROOT / "configs" / "optimized" / "paper-J.yaml")


def best(f, repeat=20):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


CASES = {
    "law 1, J": (None, ["optimize.free=[path.q_end, path.dq_end, path.q_mid, path.alpha, cop.start, cop.end]"]),
    "law 1, GSN (J <= 1256.69)": (OPTIMUM, ["optimize.objective=gsn", "optimize.j_max=1256.69",
                                                                      "optimize.speed=1.10819"]),
    "law 2 K_vs=5, J": (OPTIMUM, [
        "control.law=2", "control.kvs=5", "control.target=2.0", "optimize.speed=1.10819",
        "optimize.free=[path.q_end, path.dq_end, path.q_mid, path.alpha, control.target]"]),
}


def main() -> None:
    for name, (path, sets) in CASES.items():
        cfg = load_config(path, sets + ["optimize.max_iter=400"])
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

        print(f"{name}: one evaluation (objective + {m} constraint values): {best(values) * 1e3:.2f} ms")
        print(f"{name}: one exact gradient ({n} complex-step evaluations): {best(gradient, 5) * 1e3:.1f} ms")
        out = run_start(design, np.zeros(n))
        print(f"{name}: one start: {out.seconds:.1f} s, {out.iterations} iterations, {out.evaluations} objective "
              f"evaluations, feasible {out.feasible}, objective 1 -> {out.objective:.4f}", flush=True)


if __name__ == "__main__":
    main()
