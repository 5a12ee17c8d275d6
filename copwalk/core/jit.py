"""How copwalk's hot kernels are compiled.

Kernels that allocate nothing are compiled without numba's reference counting: with it, the array
arguments cost an atomic increment and decrement each per call, a quarter of the time of a simulation
(benchmarks/bench_simulate.py). ``_nrt`` is a numba compiler flag without public documentation; numba
only validates options when it compiles, so the flag is used only where numba's CPU target declares
it, and the ordinary (slower, same results) kernel is compiled otherwise.

Every kernel keeps IEEE operation order (no fastmath, not even FMA contraction). numba compiles a
kernel once per signature, with the fastmath flags of the first kernel that calls it, and caches that
code for every later caller (tools/fma_inheritance.py shows it). A closed loop compiled with
contracted FMAs (7 % faster) therefore changed the shared kernels below it (the model terms, law 2's
target, the laws) for the zero dynamics too, or not, depending on which command compiled first:
results at the round-off level depended on the order of compilation. One flag set for every kernel
makes them depend on the code only (tests/core/test_jit_flags.py).

Every kernel also uses numpy's error model: a float division by zero gives inf or nan (which the
kernels turn into an outcome, never a crash) instead of raising ZeroDivisionError. The divisions are
guarded where they can meet a zero, so no number changes; what goes is the exception branch behind
every division, which kept numba's small kernels from being inlined into their callers (law 2's
reduced step ran 1.4x faster without it, benchmarks/bench_before_after.py). The same flag everywhere,
for the reason above: a shared callee takes its first caller's flags.
"""

from __future__ import annotations

from numba import njit


def _has_nrt_option() -> bool:
    try:
        from numba.core.cpu import CPUTargetOptions
    except ImportError:  # pragma: no cover
        return False
    return hasattr(CPUTargetOptions, "_nrt")


kernel = njit(cache=True, error_model="numpy")
inline_kernel = njit(cache=True, error_model="numpy", inline="always")
if _has_nrt_option():
    nrt_free_jit = njit(cache=True, _nrt=False, error_model="numpy")
else:  # pragma: no cover
    nrt_free_jit = kernel
