"""copwalk 0.1 against this tree in ONE process, the calls alternating: per-call speed under the same
machine state.

    git worktree add /tmp/copwalk-0.1 5637021        # the 0.1 release (once)
    python benchmarks/bench_ab.py --before /tmp/copwalk-0.1 [--rounds 25] [--repeat 3]
    python benchmarks/bench_ab.py --before /tmp/copwalk-0.1 --before-fastmath none   # 0.1 in IEEE order
    python benchmarks/bench_ab.py --before . --before-fastmath contract   # this tree against itself with FMAs

Why one process: on the shared 2-core machine the speed of this tree's reduced step moves by up to
1.8x within seconds, while 0.1's moves by 1.1x (measured with this script; docs/compile.md). Runs in
separate processes (benchmarks/bench_before_after.py) then compare two different machine states.
Here each round times the before and after calls back to back (best of ``repeat``; the order
swaps every round), and the ratio is taken per round.

The before tree's package is copied to a temporary folder as ``copwalk_before`` (its imports
rewritten), so both trees load side by side. Both compile their kernels in this process, into an
empty numba cache folder (about two minutes): with this tree's kernels loaded from its cache and the
copy's compiled here, two checkouts of the same commit timed 0.95-1.06 per row (2026-12-24); compiled
alike, 0.97-1.02. Ratios within about 3 % of 1 are not resolved. Prints, per row, both trees'
best time, and the median, lowest and highest of the per-round ratios after / before. No asserts.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ALIAS = "copwalk_before"


FASTMATH = re.compile(r",\s*fastmath=\{[^}]*\}")


def load_before(tree: Path, into: Path, fastmath: str = "keep"):
    """The before tree's ``copwalk`` package, copied to ``into`` as ALIAS and imported. ``fastmath``:
    "keep" its kernels' flags, "none" (every ``fastmath=...`` removed: IEEE operation order) or
    "contract" (fused multiply-adds in every kernel)."""
    dst = into / ALIAS
    shutil.copytree(tree / "copwalk", dst, ignore=shutil.ignore_patterns("__pycache__"))
    for f in dst.rglob("*.py"):
        text = f.read_text(encoding="utf-8")
        if fastmath != "keep":
            text = FASTMATH.sub("", text)
        if fastmath == "contract":
            text = text.replace("njit(cache=True", 'njit(cache=True, fastmath={"contract"}')
        text = re.sub(r"\bcopwalk\.", f"{ALIAS}.", text)
        text = re.sub(r"\bimport copwalk\b", f"import {ALIAS}", text)
        text = re.sub(r"\bfrom copwalk import\b", f"from {ALIAS} import", text)
        text = text.replace('resources.files("copwalk")', f'resources.files("{ALIAS}")')
        f.write_text(text, encoding="utf-8")
    sys.path.insert(0, str(into))
    return importlib.import_module(ALIAS)


def calls(package: str):
    """The rows' calls in ``package`` (this tree's API, or 0.1's)."""
    mod = lambda name: importlib.import_module(f"{package}.{name}")
    load_config = mod("config").load_config
    try:  # 0.2
        problem = mod("problem")
        rows = _calls(load_config, lambda c: problem.Problem.from_config(c).zero_dynamics(),
                      mod("analysis.poincare").analyse, mod("analysis.simulate").simulate,
                      _tangent_step(problem.Problem.from_config, mod("analysis.floquet").one_step))
        rows["law 2 K_vs=2: a table of 1500 rows"] = _table(load_config, problem.Problem.from_config,
                                                            mod("core.zd_table").build_table)
        chain = _reduced_chain(load_config, mod("analysis.mfpt"), mod("errors").ConfigError)
        if chain is not None:
            rows["law 2 K_vs=20: reduced MFPT chain"] = chain
        return rows
    except ImportError:  # 0.1
        return _calls(load_config, mod("poincare").zero_dynamics, mod("poincare").analyse,
                      mod("simulate").simulate)


def _table(load_config, from_config, build_table):
    """The nominal path's table at 1500 points (zd_table.build_table: 1500 rows by table_row)."""
    pb = from_config(load_config(None, ["control.law=2", "control.kvs=2"]))
    coeffs, pts = np.ascontiguousarray(pb.reference.coeffs), np.linspace(0.0, 1.0, 1500)
    return lambda: build_table(pb.pc, coeffs, pb.cop, pb.lp, pts)


def _reduced_chain(load_config, mfpt, config_error):
    """The reduced MFPT chain of benchmarks/bench_mfpt_reduced.py (law 2, K_vs 20, 200 bins), each call on a new
    map (every height new; the problem cached); None for a tree without the reduced model."""
    try:
        cfg = load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.006", "control.law=2", "control.kvs=20",
                                 "mfpt.model=reduced", "control.correction=bezier", "mfpt.bins=200"])
    except config_error:  # no mfpt.model
        return None

    def run():
        mfpt._ROUGH.clear()
        return mfpt.build_chain(cfg)
    return run


def _tangent_step(from_config, one_step):
    """One full-order step with 10 tangent columns (the monodromy's), from the start state of ``cfg``."""
    def run(cfg):
        problem = from_config(cfg)
        return one_step(problem, problem.initial_state()[:10], np.eye(12)[:, :10])
    return run


def _calls(load_config, zdyn, analyse, simulate, tangent_step=None):
    law1 = load_config(None, [])
    law2 = load_config(None, ["control.law=2", "control.kvs=2"])
    x = np.linspace(1.0, 7.0, 1000)
    z1, z2 = zdyn(law1), zdyn(law2)
    rows = {
        "law 2 K_vs=2: return map x1000": lambda: z2.return_map(x),
        "law 2 K_vs=2: analyse": lambda: analyse(law2),
        "law 1: return map x1000": lambda: z1.return_map(x),
        "law 1: simulate 20 steps": lambda: simulate(law1, steps=20, record=False),
        "law 2 K_vs=2: simulate 20 steps": lambda: simulate(law2, steps=20, record=False),
    }
    if tangent_step is not None:  # the variational equations: 0.2 on
        rows["law 1: one step, 10 tangents"] = lambda: tangent_step(law1)
        rows["law 2 K_vs=2: one step, 10 tangents"] = lambda: tangent_step(law2)
    return rows


def best(f, n):
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", type=Path, required=True,
                    help="a checkout of copwalk 0.1 (or of a later copwalk, to compare two revisions)")
    ap.add_argument("--rounds", type=int, default=25)
    ap.add_argument("--repeat", type=int, default=3, help="calls per figure, the best kept (default 3)")
    ap.add_argument("--only", default="", help="time only the rows whose name contains this text")
    ap.add_argument("--before-fastmath", choices=("keep", "none", "contract"), default="keep",
                    help="compile the before tree as it is, in IEEE order (every fastmath flag removed), or "
                         "with fused multiply-adds in every kernel (default: keep)")
    args = ap.parse_args()
    if not (args.before / "copwalk" / "__init__.py").is_file():
        raise SystemExit(f"{args.before}: not a copwalk checkout (no copwalk/__init__.py)")
    with tempfile.TemporaryDirectory() as tmp:
        # both trees' kernels compiled in this process, into one empty cache folder: code loaded from a
        # cache and code compiled in the process timed up to 6 % apart for the same source (null runs)
        os.environ["NUMBA_CACHE_DIR"] = str(Path(tmp) / "numba")
        load_before(args.before, Path(tmp), args.before_fastmath)
        trees = {label: {k: f for k, f in fs.items() if args.only in k}
                 for label, fs in (("before", calls(ALIAS)), ("after", calls("copwalk")))}
        if not trees["after"]:
            raise SystemExit(f"--only {args.only!r}: no row's name contains it")
        for fs in trees.values():  # compile and fill the caches outside the timing
            for f in fs.values():
                f()
        times = {k: {"before": [], "after": []} for k in trees["after"]}
        for r in range(args.rounds):
            order = ("before", "after") if r % 2 == 0 else ("after", "before")
            for row in times:
                for label in order:
                    times[row][label].append(best(trees[label][row], args.repeat))
    print(f"{'':34s} {'before':>9s} {'this tree':>9s}   ratio per round: median [min, max]  ({args.rounds} rounds)")
    for row, t in times.items():
        ratios = [a / b for a, b in zip(t["after"], t["before"])]
        print(f"{row:34s} {1e3 * min(t['before']):7.2f}ms {1e3 * min(t['after']):7.2f}ms   "
              f"{statistics.median(ratios):5.2f} [{min(ratios):.2f}, {max(ratios):.2f}]")


if __name__ == "__main__":
    main()
