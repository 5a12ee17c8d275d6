"""The two ways copwalk's hot kernels are compiled.

Kernels that allocate nothing are compiled without numba's reference counting: with it, the array
arguments cost an atomic increment and decrement each per call, a quarter of the time of a simulation
(benchmarks/bench_simulate.py). ``_nrt`` is a numba compiler flag without public documentation; numba
only validates options when it compiles, so the flag is used only where numba's CPU target declares
it, and the ordinary (slower, same results) kernel is compiled otherwise.

``rhs_jit`` (the closed loop's right-hand side and Jacobians) also contracts multiply-adds into FMAs
(fastmath "contract" only: no reassociation, NaN and inf semantics kept), another 7 %; that changes
results at the round-off level only. ``nrt_free_jit`` keeps IEEE operation order (the zero
dynamics' tables and step, the variational field).
"""

from __future__ import annotations

from numba import njit


def _has_nrt_option() -> bool:
    try:
        from numba.core.cpu import CPUTargetOptions
    except ImportError:  # pragma: no cover
        return False
    return hasattr(CPUTargetOptions, "_nrt")


if _has_nrt_option():
    rhs_jit = njit(cache=True, _nrt=False, fastmath={"contract"})
    nrt_free_jit = njit(cache=True, _nrt=False)
else:  # pragma: no cover
    rhs_jit = njit(cache=True, fastmath={"contract"})
    nrt_free_jit = njit(cache=True)
