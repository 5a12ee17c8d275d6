"""The law-1 analysis (tables, fixed point, slope, basin) per call, and before / after in ONE process.

    python benchmarks/bench_law1.py                          # this tree
    git archive <rev> | tar -x -C /tmp/before                # (once) the tree to compare with
    python benchmarks/bench_law1.py --before /tmp/before [--rounds 15] [--repeat 5]

What one law-1 analysis is, as a sweep cell or an optimiser's re-analysis pays it: from a loaded
``Config`` to the ``CycleSearch`` (fixed point, slope, basin): ``Problem.build(cfg)`` (the robot,
the path and its checks, the packed arrays), the zero-dynamics table on ``analysis.grid``, and
``search_cycle``. Rows:

- ``law 1: build + table + search``: that, for the paper's config (and the point-foot robot's);
- ``law 1: table + search``: the part after the Problem is built;
- ``law 1: analyse(build)``: the whole ``copwalk.analysis.poincare.analyse`` of a sweep's poincare
  cell (the cycle's recorded step, the phase-plane curves, the sampled map, the admissible region too);
- ``law 2 K_vs=20: analyse(build)``: law 2's, whose cyclic target is law 1's cycle;
- ``config_hash, new Config``: the config's hash that ``Problem.from_config`` and the result's
  provenance take (a YAML dump, memoised per Config; a sweep cell's config is new, so it pays one).

Each row prints the median and the fastest of all ``rounds`` x ``repeat`` calls; with ``--before``,
each round times the before and after calls back to back (the order swapping every round), both
trees' kernels compiled in this process into one empty numba cache (benchmarks/bench_ab.py: why,
and how the before tree is loaded beside this one), and the ratio after / before is that of the
round's medians.
No asserts.
"""

from __future__ import annotations

import argparse
import importlib
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))


def calls(package: str) -> dict:
    mod = lambda name: importlib.import_module(f"{package}.{name}")  # noqa: E731
    load_config, loader = mod("config").load_config, mod("config.loader")
    Problem, reduced, analyse = mod("problem").Problem, mod("problem.reduced"), mod("analysis.poincare").analyse
    paper = load_config(None, [])
    point_foot = load_config(ROOT / "configs" / "rabbit-point-foot.yaml", [])
    law2 = load_config(None, ["control.law=2", "control.kvs=20"])
    built = Problem.build(paper)
    grid = paper.analysis.grid

    def table_and_search():
        reduced.search_cycle(reduced.tabulate(built.pc, built.reference, built.cop, built.lp, grid, built.target))

    def new_hash():
        loader._canonical_yaml.cache_clear()
        loader.config_hash(paper)

    return {
        "law 1: build + table + search": lambda: reduced.search_cycle(Problem.build(paper).zero_dynamics()),
        "law 1 point foot: build + table + search": lambda: reduced.search_cycle(
            Problem.build(point_foot).zero_dynamics()),
        "law 1: table + search": table_and_search,
        "law 1: analyse(build)": lambda: analyse(Problem.build(paper)),
        "law 2 K_vs=20: analyse(build)": lambda: analyse(Problem.build(law2)),
        "config_hash, new Config": new_hash,
    }


def per_call(f, repeat: int) -> list[float]:
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return ts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", type=Path, help="another copwalk tree, timed alternately in this process")
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--repeat", type=int, default=5, help="calls per round and tree, their median kept")
    args = ap.parse_args()
    trees = {}
    with tempfile.TemporaryDirectory() as tmp:
        if args.before is not None:
            if not (args.before / "copwalk" / "__init__.py").is_file():
                raise SystemExit(f"{args.before}: not a copwalk checkout (no copwalk/__init__.py)")
            from bench_ab import ALIAS, load_before

            os.environ["NUMBA_CACHE_DIR"] = str(Path(tmp) / "numba")
            load_before(args.before, Path(tmp))
            trees["before"] = calls(ALIAS)
        trees["after"] = calls("copwalk")
        for fs in trees.values():  # compile, fill the caches
            for f in fs.values():
                f()
        labels = list(trees)
        times = {row: {label: [] for label in labels} for row in trees["after"]}
        for r in range(args.rounds):
            order = labels if r % 2 == 0 else labels[::-1]
            for row in times:
                for label in order:
                    times[row][label].append(per_call(trees[label][row], args.repeat))
    # on the shared machine a call of a few ms is often preempted: the median of all calls is what a
    # loaded machine gives, the fastest call what the code costs when it runs
    ms = lambda ts: f"{1e3 * statistics.median(ts):7.3f} {1e3 * min(ts):7.3f}"  # noqa: E731
    flat = lambda rounds: [t for ts in rounds for t in ts]  # noqa: E731
    print(f"per call, ms: median and fastest of {args.rounds} rounds x {args.repeat} calls")
    if args.before is None:
        for row, t in times.items():
            print(f"{row:42s} {ms(flat(t['after']))}")
        return
    print(f"{'':42s} {'before':>15s} {'this tree':>15s}   after/before, per round's medians: median [min, max]")
    for row, t in times.items():
        ratios = [statistics.median(a) / statistics.median(b) for a, b in zip(t["after"], t["before"])]
        print(f"{row:42s} {ms(flat(t['before']))} {ms(flat(t['after']))}   "
              f"{statistics.median(ratios):5.3f} [{min(ratios):.3f}, {max(ratios):.3f}]")


if __name__ == "__main__":
    main()
