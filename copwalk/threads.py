"""One BLAS thread in copwalk's own processes (the CLI and the workers of its process pools).

copwalk's matrices are small and its parallelism is processes (sweeps, starts, Monte Carlo walks):
OpenBLAS's spinning threads on a loaded 2-core machine made one 501 x 41 least-squares fit (law 2's
cyclic target) take 180 ms instead of 0.7 ms (benchmarks/bench_blas_threads.py). A library import
must not decide that for a user's session, so this is called only by copwalk's command line
(copwalk.cli) and pool initializer (copwalk.sweep.init_worker), never on import.
"""

from __future__ import annotations

import os
import sys

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def one_blas_thread() -> None:
    """BLAS and LAPACK (numpy's, scipy's) on one thread, unless a thread count is set already (the
    user's choice): in the environment, read by a BLAS loaded later here or in a child process, and
    at run time if numpy is loaded already."""
    if any(os.environ.get(v) for v in BLAS_THREAD_VARIABLES):
        return
    for v in BLAS_THREAD_VARIABLES:
        os.environ[v] = "1"
    if "numpy" in sys.modules:
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=1, user_api="blas")
