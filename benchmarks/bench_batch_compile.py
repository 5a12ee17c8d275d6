"""Cold compile of law 2's zero-dynamics step and of its batch (zd_laws.step_batch), CPU s.

    XDG_CACHE_HOME=$(mktemp -d) python benchmarks/bench_batch_compile.py
    XDG_CACHE_HOME=$(mktemp -d) PYTHONPATH=<another checkout> python benchmarks/bench_batch_compile.py

Run with an empty cache (a new XDG_CACHE_HOME: copwalk's numba cache lives under it), one process per tree.
Prints the setup (law 2's problem and table: the model's kernels and law 1's, for law 2's target), the scalar
step's first call and the batch's first call. No asserts.
"""

from __future__ import annotations

import time

import numpy as np


def main() -> None:
    t0 = time.process_time()
    from copwalk.config import load_config
    from copwalk.core import zd_laws
    from copwalk.problem import Problem

    zd = Problem.from_config(load_config(None, ["control.law=2", "control.kvs=20.0"])).zero_dynamics()
    t1 = time.process_time()
    zd_laws.run_step(zd.table, zd.lp, 1.0, zd.l_min, zd.l_max, False, zd.p, zd.reference.coeffs, zd.cop)
    t2 = time.process_time()
    z0 = np.linspace(0.1, 3.0, 50) ** 2 / 2
    zd_laws.step_batch(zd.table, zd.lp, z0, zd.l_min, zd.l_max, zd.p, zd.reference.coeffs, zd.cop)
    t3 = time.process_time()
    print(f"setup {t1 - t0:.1f} s, scalar step {t2 - t1:.1f} s, batch {t3 - t2:.1f} s (CPU, cold)")


if __name__ == "__main__":
    main()
