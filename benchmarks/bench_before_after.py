"""copwalk 0.1 against this tree, in one run: cold compile CPU time and per-call speed.

    git worktree add /tmp/copwalk-0.1 5637021        # the 0.1 release (once)
    python benchmarks/bench_before_after.py --before /tmp/copwalk-0.1 [--skip-compile] [--repeat 7] [--rounds 2]

For each tree, in fresh processes with ``PYTHONPATH`` set to it:

  * cold: CPU seconds of importing copwalk, one reduced analysis (``analyse``) and one one-step
    full-order simulation, with ``NUMBA_CACHE_DIR`` an empty temporary folder (everything compiled);
  * warm (cache filled): best of ``repeat`` of law 1's and law 2's (K_vs = 2) reduced analysis, their
    return maps over 1000 initial speeds, a 20-step full-order run of Fig. 7 (API), and the
    full-order Floquet analysis (0.1: finite differences; 0.2: the exact monodromy).

The API calls take a Config. This tree caches the Problem built from it (robot, path, zero-dynamics
table, reduced cycle), so from the second call on ``analyse(cfg)`` skips what 0.1's ``analyse``
rebuilt on every call (0.1's simulate and floquet already cached their reduced model by config
sections, so those rows compare like with like); the row "analyse, all rebuilt" times this
tree's ``analyse(Problem.build(cfg))`` (robot, path and table anew; law 2's cyclic target still
comes from the cached law-1 Problem) against the same 0.1 ``analyse(cfg)``.

The two trees' runs alternate ``--rounds`` times (each figure the best over the rounds), so that a
change of the machine's load moves both columns. Prints both columns and the ratio after/before.
No asserts. The two trees' APIs differ; the worker
below speaks both.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

WORKER = r"""
import json, sys, time, resource
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF); return r.ru_utime + r.ru_stime
mode, repeat = sys.argv[1], int(sys.argv[2])
c0 = cpu()
import numpy as np
from copwalk.config import load_config
try:  # 0.2
    from copwalk.analysis.poincare import analyse
    from copwalk.analysis.simulate import simulate
    from copwalk.analysis.floquet import floquet
    from copwalk.problem import Problem
    zdyn = lambda c: Problem.from_config(c).zero_dynamics()
    rebuilt = lambda c: analyse(Problem.build(c))  # robot, path, table anew (0.1's analyse always does)
except ImportError:  # 0.1
    from copwalk.poincare import analyse, zero_dynamics as zdyn
    from copwalk.simulate import simulate
    from copwalk.floquet import floquet
    rebuilt = analyse
law1 = load_config(None, [])
law2 = load_config(None, ["control.law=2", "control.kvs=2"])
out = {}
if mode == "cold":
    small = load_config(None, ["analysis.phase_curves=2", "analysis.map_samples=5"])
    analyse(small); c1 = cpu()
    simulate(small, steps=1, record=False); c2 = cpu()
    out = {"cold: import + first analyse [CPU s]": c1 - c0, "cold: then first simulate [CPU s]": c2 - c1}
else:
    def best(f, n=repeat):
        ts = []
        for _ in range(n):
            t = time.perf_counter(); f(); ts.append(time.perf_counter() - t)
        return min(ts)
    x = np.linspace(1.0, 7.0, 1000)
    for name, cfg in (("law 1", law1), ("law 2 K_vs=2", law2)):
        analyse(cfg); z = zdyn(cfg); z.return_map(x)
        out[f"{name}: analyse [ms]"] = 1e3 * best(lambda: analyse(cfg))
        out[f"{name}: analyse, all rebuilt [ms]"] = 1e3 * best(lambda: rebuilt(cfg))
        out[f"{name}: return map x1000 [ms]"] = 1e3 * best(lambda: z.return_map(x))
    simulate(law1, steps=20, record=False)
    out["law 1: simulate 20 steps [ms]"] = 1e3 * best(lambda: simulate(law1, steps=20, record=False))
    floquet(law1)
    out["law 1: floquet [ms]"] = 1e3 * best(lambda: floquet(law1), max(2, repeat // 3))
print(json.dumps(out))
"""


def run(tree: Path, mode: str, repeat: int, cache: str | None) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    env.setdefault("COPWALK_COMPILE_NOTICE", "0")
    with tempfile.TemporaryDirectory() as cwd:
        proc = subprocess.run([sys.executable, "-c", WORKER, mode, str(repeat)], env=env, cwd=cwd,
                              capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{tree}: {mode} run failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", type=Path, required=True, help="a checkout of copwalk 0.1")
    ap.add_argument("--after", type=Path, default=HERE, help="default: this tree")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--skip-compile", action="store_true")
    ap.add_argument("--rounds", type=int, default=2, help="alternations of the two trees (default 2)")
    args = ap.parse_args()
    rows = {}
    trees = (("before", args.before), ("after", args.after))
    # the trees alternate, ``rounds`` times, each figure the best over the rounds: a change of the
    # machine's load between the two trees' runs then moves both columns, not one
    for _ in range(args.rounds):
        for label, tree in trees:
            if not args.skip_compile:
                with tempfile.TemporaryDirectory() as cache:
                    for k, v in run(tree, "cold", args.repeat, cache).items():
                        rows.setdefault(k, {})[label] = min(v, rows.get(k, {}).get(label, v))
            for k, v in run(tree, "warm", args.repeat, None).items():  # each tree's own cache folder
                rows.setdefault(k, {})[label] = min(v, rows.get(k, {}).get(label, v))
    print(f"{'':42s} {'0.1':>10s} {'this tree':>10s} {'ratio':>7s}")
    for k, v in rows.items():
        b, a = v.get("before", float("nan")), v.get("after", float("nan"))
        print(f"{k:42s} {b:10.2f} {a:10.2f} {a / b:7.2f}")
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    print(f"(children CPU {r.ru_utime + r.ru_stime:.0f} s; load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
