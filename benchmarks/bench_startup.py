"""Start-up time of copwalk's commands: median wall and CPU time of warm runs, and what the imports cost.

    python benchmarks/bench_startup.py [--runs 5] [--before DIR] [COMMAND ...]

Each COMMAND (default: ``--help``, ``poincare --no-save``, ``simulate --no-save --steps 2``) runs as
``python -m copwalk COMMAND`` in a fresh process, from a temporary working folder, with this tree (and
the ``--before`` tree) first on PYTHONPATH and the user's numba cache (each tree's own folder, so a
first run may compile: it is not counted). Then ``--runs`` warm runs per command, alternating between
the trees, so that both meet the same machine state; CPU time is the child's user + system time
(os.wait4), steadier than wall time on a shared machine (load ±30 %). Last, the imports of one warm
``poincare --no-save`` per tree (``python -X importtime``): the top-level imports by cumulative time,
which include the ones made while the command runs (numba's own, scipy's). No asserts.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = ("--help", "poincare --no-save", "simulate --no-save --steps 2")
IMPORT_LINE = re.compile(r"^import time:\s+(\d+) \|\s+(\d+) \|( *)(\S+)$")


def environment(tree: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env["PYTHONPATH"] = str(tree)
    env["COPWALK_COMPILE_NOTICE"] = "0"
    return env


def run_once(tree: Path, args: list[str], cwd: str, python_flags: tuple[str, ...] = ()) -> tuple[float, float, str]:
    """(wall s, CPU s, stderr) of one ``python -m copwalk ARGS``."""
    start = time.perf_counter()
    proc = subprocess.Popen([sys.executable, *python_flags, "-m", "copwalk", *args], env=environment(tree), cwd=cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    stderr = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"{tree}: copwalk {shlex.join(args)} exited {proc.returncode}:\n{stderr[-2000:]}")
    return wall, usage.ru_utime + usage.ru_stime, stderr


def top_imports(stderr: str, n: int) -> list[tuple[str, float]]:
    """The top-level imports (those made while no other import was running) by cumulative seconds."""
    rows = []
    for line in stderr.splitlines():
        m = IMPORT_LINE.match(line)
        if m and len(m.group(3)) == 1:
            rows.append((m.group(4), int(m.group(2)) * 1e-6))
    return sorted(rows, key=lambda r: -r[1])[:n]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("commands", nargs="*", default=list(COMMANDS), metavar="COMMAND",
                    help="copwalk arguments as one string, e.g. 'poincare --no-save' (default: %(default)s)")
    ap.add_argument("--runs", type=int, default=5, help="warm runs per command and tree (default 5)")
    ap.add_argument("--before", type=Path, help="another copwalk checkout, timed in the same rounds")
    ap.add_argument("--top", type=int, default=12, help="imports listed per tree (default 12)")
    args = ap.parse_args()
    trees = {"this tree": ROOT}
    if args.before is not None:
        if not (args.before / "copwalk" / "__init__.py").is_file():
            raise SystemExit(f"{args.before}: not a copwalk checkout (no copwalk/__init__.py)")
        trees = {"before": args.before.resolve(), "this tree": ROOT}
    commands = [shlex.split(c) for c in args.commands]
    times = {(label, i): ([], []) for label in trees for i in range(len(commands))}
    with tempfile.TemporaryDirectory() as cwd:
        for tree in trees.values():  # warm: a cold cache compiles here, outside the figures
            for command in commands:
                run_once(tree, command, cwd)
        for r in range(args.runs):
            order = list(trees.items()) if r % 2 == 0 else list(trees.items())[::-1]
            for i, command in enumerate(commands):
                for label, tree in order:
                    wall, cpu, _ = run_once(tree, command, cwd)
                    times[label, i][0].append(wall)
                    times[label, i][1].append(cpu)
        imports = {label: top_imports(run_once(tree, ["poincare", "--no-save"], cwd, ("-X", "importtime"))[2], args.top)
                   for label, tree in trees.items()}
    print(f"warm runs: median of {args.runs} per command and tree, wall / CPU seconds "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    print(f"{'copwalk ...':34s}" + "".join(f"{label:>20s}" for label in trees)
          + ("   CPU this tree / before" if len(trees) == 2 else ""))
    for i, command in enumerate(commands):
        cells = []
        for label in trees:
            wall, cpu = times[label, i]
            cells.append(f"{statistics.median(wall):9.3f} / {statistics.median(cpu):6.3f}")
        line = f"{shlex.join(command):34s}" + "".join(f"{c:>20s}" for c in cells)
        if len(trees) == 2:
            line += f"   {statistics.median(times['this tree', i][1]) / statistics.median(times['before', i][1]):6.2f}"
        print(line)
    for label, rows in imports.items():
        print(f"\ntop-level imports of `copwalk poincare --no-save` ({label}), cumulative seconds:")
        for name, seconds in rows:
            print(f"  {name:44s} {seconds:7.3f}")


if __name__ == "__main__":
    main()
