"""CPU time per call for the benchmarks (process_time: a shared machine's load skews it less than the
wall clock). Imported by the scripts beside it (`python benchmarks/<script>.py` puts this folder on the
path)."""

from __future__ import annotations

import time

CLK = time.process_time


def per_call(f, n: int) -> float:
    """CPU seconds per call of ``f`` over ``n`` calls, after one call (compiled, cached)."""
    f()
    t0 = CLK()
    for _ in range(n):
        f()
    return (CLK() - t0) / n
