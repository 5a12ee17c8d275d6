"""A pytest plugin that lists, at the end of a session, every numba dispatcher of copwalk.core with the
signatures it compiled or loaded: a kernel with more than one, for the same kind of run, is compiled twice
(a dtype, contiguity or literal mismatch between its callers; docs/compile.md). In a cold cache the
callees show too, in a warm one only the entries loaded from the cache.

    XDG_CACHE_HOME=$(mktemp -d) PYTHONPATH=.:tools SIGNATURES_OUT=/tmp/sigs.txt \\
        python -m pytest -p kernel_signatures tests/analysis/test_sensitivity.py

writes one line per dispatcher (count, name), its signatures below it, most signatures first."""

from __future__ import annotations

import os
import sys


def pytest_sessionfinish(session, exitstatus):
    from numba.core.registry import CPUDispatcher

    rows = []
    for name, module in list(sys.modules.items()):
        if not name.startswith("copwalk.core") or module is None:
            continue
        for attr, obj in list(vars(module).items()):
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name:
                rows.append((len(obj.signatures), f"{name}.{attr}", obj.signatures))
    rows.sort(key=lambda r: -r[0])
    with open(os.environ.get("SIGNATURES_OUT", "kernel-signatures.txt"), "w") as out:
        for n, qualname, sigs in rows:
            out.write(f"{n}\t{qualname}\n")
            for sig in sigs:
                out.write(f"\t\t{sig}\n")
