"""Jitted numerics of copwalk: plain float64 arrays in, arrays and integer status codes out.

Nothing here does I/O, logging or holds mutable module state. Parameters travel as flat float64
vectors whose offsets are named in :mod:`copwalk.core.biped` (robot) and
:mod:`copwalk.core.zero_dynamics` (tables along the path).

Numba's ``cache=True`` keys a cached kernel on the source file that defines it, not on the files it
calls. So that an edit (or an upgrade) of any core file never reuses a stale kernel, the cache lives in
a folder named after a hash of all core sources, unless the user sets ``NUMBA_CACHE_DIR`` themselves.

BLAS and LAPACK (numpy's, scipy's) run on one thread unless the user sets a thread count themselves:
copwalk's matrices are small and its parallelism is processes (sweeps, starts, Monte Carlo walks), and
OpenBLAS's spinning threads on a loaded 2-core machine made one 501 x 41 least-squares fit (law 2's
cyclic target) take 180 ms instead of 0.7 ms (benchmarks/bench_blas_threads.py).
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path


def _core_source_hash() -> str:
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _configure_numba_cache() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    cache_dir = base / "copwalk" / "numba" / _core_source_hash()
    try:
        cache_dir.mkdir(parents=True, exist_ok=True)
    except OSError:  # read-only home: fall back to numba's own default
        return
    os.environ["NUMBA_CACHE_DIR"] = str(cache_dir)
    if "numba" in sys.modules:  # imported before copwalk: it has read its environment already
        import numba.core.config

        numba.core.config.CACHE_DIR = str(cache_dir)


_BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _configure_blas_threads() -> None:
    if any(os.environ.get(v) for v in _BLAS_THREAD_VARIABLES):
        return  # the user's choice
    for v in _BLAS_THREAD_VARIABLES:  # read by a BLAS loaded later, here or in a child process
        os.environ[v] = "1"
    if "numpy" in sys.modules:  # loaded already: limit its threads at run time
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=1, user_api="blas")


_configure_numba_cache()
_configure_blas_threads()
