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

Every kernel is cached on disk (numba's ``cache=True``) in copwalk's folder for the current core
sources (:class:`CoreCacheLocator`), whatever the process's other numba functions do.
"""

from __future__ import annotations

import functools
import os
import tempfile
from pathlib import Path

from numba import njit
from numba.core import config as numba_config
from numba.core.caching import FunctionCache
from numba.core.runtime import rtsys

try:  # newer numba (0.68) names them without the underscore
    from numba.core.caching import CompileResultCacheImpl, UserProvidedCacheLocator
except ImportError:  # pragma: no cover
    from numba.core.caching import CompileResultCacheImpl, _UserProvidedCacheLocator as UserProvidedCacheLocator

from copwalk.core import cache_root

# the numba internals the lighter cache load (CoreFunctionCache) uses; without them, numba's own load
_LIGHT_LOAD = all(hasattr(FunctionCache, name) for name in ("_load_overload", "_guard_against_spurious_io_errors"))

CORE = Path(__file__).resolve().parent


@functools.cache
def _writable(folder: str) -> bool:
    """numba's check of a cache folder (made, and a temporary file written in it), once per folder in a
    process rather than for each of the 140 kernels as they are defined."""
    try:
        os.makedirs(folder, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


class CoreCacheLocator(UserProvidedCacheLocator):
    """Caches a kernel defined in copwalk/core in ``$NUMBA_CACHE_DIR`` if the user set it, else in
    :func:`copwalk.core.cache_root` (named after the hash of the core sources), in numba's layout
    (``<root>/core_<sha1 of the folder>/``, which copwalk.compile reads without importing numba).
    A function defined anywhere else gets numba's own locators: copwalk points only its own kernels
    at its folder, never the process's (no ``NUMBA_CACHE_DIR`` set on import)."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        root = os.environ.get("NUMBA_CACHE_DIR") or numba_config.CACHE_DIR or str(cache_root())
        self._cache_path = os.path.join(root, self.get_suitable_cache_subpath(py_file))

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != CORE:
            return None
        self = cls(py_func, py_file)
        # cannot be made or written: numba's default locators then (numba saves through them)
        return self if _writable(self._cache_path) else None


class _CoreCacheImpl(CompileResultCacheImpl):
    _locator_classes = [CoreCacheLocator, *CompileResultCacheImpl._locator_classes]


class CoreFunctionCache(FunctionCache):
    """numba's per-function cache with :class:`CoreCacheLocator` tried first, and a lighter load.

    Before every cache load numba refreshes its target context: it imports all of its lowering
    registries (numba.np.arraymath among them, which imports scipy.linalg), a large part of a warm
    command's start (benchmarks/bench_startup.py's import table, docs/compile.md). Loading
    object code needs none of them, only the runtime (NRT) it links to, which is what is initialised
    here. A kernel that is not in the cache is compiled as ever, and numba's compiler refreshes the
    context itself first."""

    _impl_class = _CoreCacheImpl

    if _LIGHT_LOAD:
        def load_overload(self, sig, target_context):
            rtsys.initialize(target_context)
            with self._guard_against_spurious_io_errors():
                return self._load_overload(sig, target_context)


def _cached_njit(**options):
    """``njit(cache=True, **options)``, the cache located by :class:`CoreCacheLocator`."""
    compile_lazily = njit(**options)

    def decorate(py_func):
        dispatcher = compile_lazily(py_func)
        if not hasattr(dispatcher, "py_func"):  # NUMBA_DISABLE_JIT=1: njit gave the plain function back
            return dispatcher
        dispatcher._cache = CoreFunctionCache(dispatcher.py_func)  # what Dispatcher.enable_caching does
        return dispatcher

    return decorate


def _has_nrt_option() -> bool:
    try:
        from numba.core.cpu import CPUTargetOptions
    except ImportError:  # pragma: no cover
        return False
    return hasattr(CPUTargetOptions, "_nrt")


kernel = _cached_njit(error_model="numpy")
inline_kernel = _cached_njit(error_model="numpy", inline="always")
if _has_nrt_option():
    nrt_free_jit = _cached_njit(_nrt=False, error_model="numpy")
else:  # pragma: no cover
    nrt_free_jit = kernel
