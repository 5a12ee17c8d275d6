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


def test_every_core_kernel_uses_numpys_error_model():
    """One error model everywhere (copwalk/core/jit.py): a kernel's callee takes its first caller's
    flags, and the python model's exception branch behind every division keeps the small kernels from
    being inlined."""
    kernels = dict(_dispatchers())
    other = {k: d.targetoptions.get("error_model") for k, d in kernels.items()
             if d.targetoptions.get("error_model") != "numpy"}
    assert not other, f"kernels without numpy's error model: {other}"


def test_a_division_by_zero_in_a_kernel_is_a_number_not_an_exception():
    import math

    from copwalk.core.jit import kernel, nrt_free_jit

    def inverse(x):
        return 1.0 / x

    for decorate in (kernel, nrt_free_jit):
        assert math.isinf(decorate(inverse)(0.0))  # the python model raises ZeroDivisionError here
