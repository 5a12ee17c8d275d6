"""A pytest plugin that shows where a cold test session's numba compile goes: it listens to numba's
``numba:compile`` event (fired on real compiles only, never on cache loads) and prints, at the session's
end, the tests whose run (setup included) compiled the most, and the dispatchers by exclusive compile
time (a compile's own time, its callees' compiles taken out) with how many specialisations each got.
Compiles in subprocesses (the CLI tests that spawn ``copwalk``) are not seen.

    rm -rf /tmp/ci-suite && git clone -q . /tmp/ci-suite && cd /tmp/ci-suite && \\
    XDG_CACHE_HOME=$(mktemp -d) PYTHONPATH=/tmp/ci-suite:/tmp/ci-suite/tools \\
        python -m pytest -q -p no:cacheprovider -p suite_compile_profile

``SUITE_PROFILE_OUT=FILE`` writes the tables to FILE as well, and every compile (test, dispatcher, times,
signature) after them; ``SUITE_PROFILE_ROWS`` (default 40) is
the length of each table. Prints tables only, asserts nothing (docs/compile.md)."""

from __future__ import annotations

import os
import time
from collections import defaultdict

_STATE = {"test": "<collection>", "stack": [], "events": [], "llvm_depth": 0}


def _name(ev) -> str:
    disp = ev.data.get("dispatcher")
    fn = getattr(disp, "py_func", None)
    if fn is None:
        return repr(disp)
    return f"{fn.__module__}.{fn.__qualname__}"


def _listener():
    from numba.core import event

    class _Profile(event.Listener):
        def on_start(self, ev):
            _STATE["stack"].append([time.perf_counter(), 0.0, 0.0])  # start, callees' compile, own LLVM

        def on_end(self, ev):
            start, children, llvm = _STATE["stack"].pop()
            took = time.perf_counter() - start
            if _STATE["stack"]:
                _STATE["stack"][-1][1] += took
            args = ev.data.get("args")
            _STATE["events"].append(
                (_STATE["test"], _name(ev), str(args), took, took - children, not _STATE["stack"], llvm)
            )

    class _Llvm(event.Listener):  # numba's LLVM stage (optimisation, code generation), by innermost compile
        def on_start(self, ev):
            if _STATE["llvm_depth"] == 0:
                self.start = time.perf_counter()
            _STATE["llvm_depth"] += 1

        def on_end(self, ev):
            _STATE["llvm_depth"] -= 1
            if _STATE["llvm_depth"] == 0 and _STATE["stack"]:
                _STATE["stack"][-1][2] += time.perf_counter() - self.start

    return _Profile(), _Llvm()


def pytest_configure(config):
    from numba.core import event

    compile_listener, llvm_listener = _listener()
    event.register("numba:compile", compile_listener)
    event.register("numba:llvm_lock", llvm_listener)


def pytest_runtest_setup(item):
    _STATE["test"] = item.nodeid


def pytest_runtest_teardown(item):
    _STATE["test"] = item.nodeid


def _tables() -> list[str]:
    rows = int(os.environ.get("SUITE_PROFILE_ROWS", "40"))
    events = _STATE["events"]
    per_test = defaultdict(lambda: [0.0, 0])
    per_kernel = defaultdict(lambda: [0.0, 0.0, set(), 0.0])
    for test, name, args, took, own, top, llvm in events:
        if top:
            per_test[test][0] += took
        per_test[test][1] += 1
        k = per_kernel[name]
        k[0] += own
        k[1] += took
        k[2].add(args)
        k[3] += llvm
    total = sum(e[3] for e in events if e[5])
    out = [f"numba compile in this process: {total:.1f} s wall, {len(events)} compiles, "
           f"{len(per_kernel)} dispatchers"]
    out.append("")
    out.append(f"{'compile s':>10} {'n':>4}  test (first to need the kernels; setup included)")
    for test, (took, n) in sorted(per_test.items(), key=lambda kv: -kv[1][0])[:rows]:
        out.append(f"{took:10.1f} {n:4d}  {test}")
    out.append("")
    llvm_total = sum(k[3] for k in per_kernel.values())
    out.append(f"of which numba's LLVM stage (own, by innermost compile): {llvm_total:.1f} s")
    out.append(f"{'own s':>8} {'llvm s':>8} {'incl s':>8} {'sigs':>4}  dispatcher")
    for name, (own, incl, sigs, llvm) in sorted(per_kernel.items(), key=lambda kv: -kv[1][0])[:rows]:
        out.append(f"{own:8.1f} {llvm:8.1f} {incl:8.1f} {len(sigs):4d}  {name}")
    dup = [(name, sigs) for name, (_o, _i, sigs, _l) in per_kernel.items() if len(sigs) > 1]
    out.append("")
    out.append(f"dispatchers compiled for more than one signature: {len(dup)}")
    for name, sigs in sorted(dup, key=lambda d: -len(d[1])):
        out.append(f"  {len(sigs)}  {name}")
        for s in sorted(sigs):
            out.append(f"        {s[:300]}")
    return out


def pytest_terminal_summary(terminalreporter):
    lines = _tables()
    terminalreporter.section("numba compile profile")
    for line in lines:
        terminalreporter.write_line(line)
    path = os.environ.get("SUITE_PROFILE_OUT")
    if path:
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
            f.write("\nevery compile: test, dispatcher, own s, llvm s, incl s, signature\n")
            for test, name, args, took, own, _top, llvm in _STATE["events"]:
                f.write(f"{test}\t{name}\t{own:.2f}\t{llvm:.2f}\t{took:.2f}\t{args}\n")
