"""Cold compile time of copwalk's commands: CPU seconds of each command run in a fresh numba cache, the
core modules whose kernels it compiled, the notice it printed, and the warm run beside it.

    python benchmarks/bench_compile.py                         # this tree: poincare, simulate, config
    python benchmarks/bench_compile.py --repo /tmp/old-copwalk  # another checkout (before/after)
    python benchmarks/bench_compile.py --commands poincare

CPU time (``resource.getrusage(RUSAGE_CHILDREN)``), not wall time, because the machine may be shared;
numba compiles on one thread, so on an idle machine wall time is about the same. Each command runs as
``python -c "from copwalk.cli import main; main()" CMD --no-save`` with ``PYTHONPATH`` set to the tree
and ``NUMBA_CACHE_DIR`` to a new temporary folder, from a temporary working folder. The figures feed
``copwalk.compile.GROUPS`` (the notice's estimate) and README's note.
"""

from __future__ import annotations

import argparse
import collections
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = {"config": ["config"], "poincare": ["poincare", "--no-save"], "simulate": ["simulate", "--no-save"],
            "full-order": ["poincare", "--full-order", "--no-save"], "compile": ["compile"]}


def run(repo: Path, argv: list[str], cache: Path, cwd: Path) -> tuple[float, float, str, int]:
    """(CPU s, wall s, stderr, exit status) of one command in a child process."""
    env = dict(os.environ, PYTHONPATH=str(repo), NUMBA_CACHE_DIR=str(cache))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", "from copwalk.cli import main; main()", *argv], env=env,
                          cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return cpu, wall, proc.stderr, proc.returncode


def compiled_modules(cache: Path) -> dict[str, int]:
    """Index files per core module in the cache: what the command compiled."""
    count = collections.Counter(p.name.split(".")[0] for p in cache.rglob("*.nbi"))
    return dict(sorted(count.items()))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repo", type=Path, default=ROOT, help="copwalk tree to measure (default: this one)")
    parser.add_argument("--commands", nargs="+", default=["config", "poincare", "simulate"], choices=sorted(COMMANDS))
    args = parser.parse_args(argv)
    print(f"copwalk tree: {args.repo}")
    print(f"{'command':10s} {'cold CPU s':>10s} {'wall s':>7s} {'warm CPU s':>10s}  compiled kernels (index files per core module)")
    for name in args.commands:
        with tempfile.TemporaryDirectory() as tmp:
            cache, cwd = Path(tmp) / "cache", Path(tmp) / "work"
            cwd.mkdir()
            cpu, wall, err, code = run(args.repo, COMMANDS[name], cache, cwd)
            if code != 0:
                raise SystemExit(f"{name}: exit status {code}: {err.strip()[-400:]}")
            warm, _, _, _ = run(args.repo, COMMANDS[name], cache, cwd)
            mods = compiled_modules(cache)
            print(f"{name:10s} {cpu:10.1f} {wall:7.1f} {warm:10.1f}  {mods}")
            notice = [line for line in err.splitlines() if line.startswith("compiling copwalk's")]
            print(f"{'':10s} notice: {notice[0] if notice else '(none)'}")
            if name == "compile":
                for line in err.splitlines()[1:]:
                    print(f"{'':10s} {line.strip()}")


if __name__ == "__main__":
    main()
