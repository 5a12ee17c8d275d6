"""Why copwalk runs BLAS on one thread (copwalk.threads): one least-squares fit of law 2's cyclic target
(501 points, degree 40, numpy's Chebyshev.fit, LAPACK gelsd) with BLAS's default threads and with one.

    python benchmarks/bench_blas_threads.py [--busy N]

Each setting in a fresh process (a BLAS reads its thread count when it loads); the median of 20. With
``--busy N``, N other processes spin meanwhile, as the other workers of a 2-process sweep do. No asserts.
"""

from __future__ import annotations

import os
import subprocess
import sys

WORKER = r"""
import time
import numpy as np
from numpy.polynomial import chebyshev
x = np.linspace(0.0, 1.0, 501)
y = 2.0 + np.sin(3.0 * x)
ts = []
for _ in range(20):
    t = time.perf_counter(); chebyshev.Chebyshev.fit(x, y, 40, domain=[0.0, 1.0]); ts.append(time.perf_counter() - t)
ts.sort(); print(f"{ts[len(ts) // 2] * 1e3:.2f}")
"""


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--busy", type=int, default=0, help="processes spinning meanwhile")
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(ap.parse_args().busy)]
    try:
        rows = measure()
    finally:
        for p in busy:
            p.kill()
    for label, ms in rows.items():
        print(f"{label:32s} {ms:8.2f} ms")
    a, b = rows.values()
    print(f"ratio default / one thread: {a / b:.1f} (cores: {os.cpu_count()}, {len(busy)} busy processes, "
          f"load average {os.getloadavg()[0]:.1f})")


def measure() -> dict:
    rows = {}
    for label, threads in (("BLAS default threads", None), ("BLAS on one thread (copwalk)", "1")):
        env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                                "MKL_NUM_THREADS")}
        if threads:
            env["OPENBLAS_NUM_THREADS"] = threads
        out = subprocess.run([sys.executable, "-c", WORKER], env=env, capture_output=True, text=True, check=True)
        rows[label] = float(out.stdout.strip())
    return rows


if __name__ == "__main__":
    main()
