"""Jitted numerics of copwalk: plain float64 arrays in, arrays and integer status codes out.

Nothing here does I/O, logging or holds mutable module state. Parameters travel as flat float64
vectors whose offsets are named in :mod:`copwalk.core.biped` (robot) and
:mod:`copwalk.core.zero_dynamics` (tables along the path).

Numba's ``cache=True`` keys a cached kernel on the source file that defines it, not on the files it
calls. So that an edit (or an upgrade) of any core file never reuses a stale kernel, the kernels are
cached in a folder named after a hash of all core sources (:func:`cache_root`), unless the user sets
``NUMBA_CACHE_DIR`` themselves. Only copwalk's own kernels are pointed there (a numba cache locator,
:mod:`copwalk.core.jit`): importing copwalk changes no environment variable and no other function's
cache, so a user's session keeps its own numba and BLAS settings (copwalk's CLI and worker processes
set BLAS to one thread: :mod:`copwalk.threads`).
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path


@functools.cache
def _core_source_hash() -> str:
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """``$XDG_CACHE_HOME/copwalk/numba/<hash of the core sources>`` (default ``~/.cache``): where the
    core's kernels are cached when ``NUMBA_CACHE_DIR`` is not set. Read at each kernel's definition."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "copwalk" / "numba" / _core_source_hash()
