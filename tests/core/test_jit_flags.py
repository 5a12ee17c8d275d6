"""Every core kernel is compiled with the same flags: numba compiles a kernel once per signature with
the fastmath flags of its first caller (tools/fma_inheritance.py), so mixed flags would make results
depend on which command compiled first (copwalk/core/jit.py)."""

from __future__ import annotations

import importlib
import pkgutil

from numba.core.registry import CPUDispatcher

import copwalk.core


def _dispatchers():
    for info in pkgutil.iter_modules(copwalk.core.__path__):
        module = importlib.import_module(f"copwalk.core.{info.name}")
        for name, obj in vars(module).items():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == module.__name__:
                yield f"{info.name}.{name}", obj


def test_no_core_kernel_uses_fastmath():
    kernels = dict(_dispatchers())
    assert len(kernels) > 50  # the walk finds the kernels
    fast = {k: d.targetoptions["fastmath"] for k, d in kernels.items() if d.targetoptions.get("fastmath")}
    assert not fast, f"kernels compiled with fastmath (their callees would inherit it): {fast}"
