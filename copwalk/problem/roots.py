"""Brent's root finder without the import of scipy.optimize.

``scipy.optimize.brentq`` is a thin wrapper over the compiled routine ``scipy.optimize._zeros._brentq``;
importing it through ``scipy.optimize`` loads the whole package (0.3-0.5 s, most of a warm
``copwalk poincare``: benchmarks/bench_startup.py). :func:`brentq` loads only that compiled module,
from scipy's own files, and calls it as the wrapper does, so the iterates and the root are scipy's,
bit for bit (``tests/problem/test_roots.py``). If scipy's layout ever differs, it falls back to
``scipy.optimize.brentq`` itself.
"""

from __future__ import annotations

import functools
import importlib.machinery
import importlib.util
import math
from pathlib import Path


@functools.lru_cache(maxsize=1)
def _compiled():
    """scipy.optimize's compiled ``_zeros`` module, loaded alone (None if it cannot be found)."""
    try:
        import scipy

        folder = Path(scipy.__file__).parent / "optimize"
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            path = folder / f"_zeros{suffix}"
            if path.exists():
                loader = importlib.machinery.ExtensionFileLoader("scipy.optimize._zeros", str(path))
                spec = importlib.util.spec_from_loader(loader.name, loader)
                module = importlib.util.module_from_spec(spec)
                loader.exec_module(module)
                return module if hasattr(module, "_brentq") else None
    except (ImportError, OSError):  # pragma: no cover (a scipy without the compiled module)
        return None
    return None  # pragma: no cover


def _no_nan(f):
    def wrapped(x):  # as scipy's wrapper: a NaN inside the bracket is an error, not a root
        v = f(x)
        if math.isnan(v):
            raise ValueError(f"the function is NaN at {x!r}")
        return v
    return wrapped


def brentq(f, a: float, b: float, xtol: float = 2e-12, rtol: float = 8.881784197001252e-16,
           maxiter: int = 100) -> float:
    """The root of ``f`` in [a, b] (f(a), f(b) of opposite signs), as ``scipy.optimize.brentq``."""
    compiled = _compiled()
    if compiled is not None:
        try:
            return compiled._brentq(_no_nan(f), a, b, xtol, rtol, maxiter, (), False, True)
        except TypeError:  # pragma: no cover (another signature: use the public wrapper)
            pass
    from scipy.optimize import brentq as public  # pragma: no cover

    return public(f, a, b, xtol=xtol, rtol=rtol, maxiter=maxiter)  # pragma: no cover
