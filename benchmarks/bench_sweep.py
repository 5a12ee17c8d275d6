"""Throughput of `copwalk sweep` (issue 5). Plain script:

    python benchmarks/bench_sweep.py [--cells 400] [--repeat 3] [--big 10000] [--skip-big]

Prints, for a law-2 Poincaré sweep (K_vs x cop.start, target = law 1's cycle, ~30 ms a cell):

* cells per second of the compute phase in this process (serial), on a process pool of 1 and of 2
  workers, with every chunk written to an HDF5 file by this process, and the 2 / 1 ratio (best of
  ``--repeat`` interleaved runs of each, since other load on a shared machine only ever slows a run);
* the per-cell overhead of each: (workers x compute wall time - sum of the cells' own compute time) /
  sum of the cells' compute time, i.e. scheduling, transfer, writing and idle tail, relative to the work;
* the validation phase (every cell's config resolved, checked and hashed before any analysis);
* the wall time of `copwalk sweep` on a ``--big``-cell grid with 2 workers, end to end (a subprocess:
  interpreter start, numba cache load, validation, computation, writing).

The pools are started (and their numba kernels loaded) before the timed runs; the machine's load
average is printed, since other processes on a 2-core machine change every number here.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import yaml

from copwalk.storage.sweep import SweepWriter
from copwalk.sweep import executor_map, init_worker, run_sweep, spec_from_dict, warm


def law2_spec(n_kvs: int, n_start: int) -> dict:
    return {
        "name": f"bench-{n_kvs * n_start}",
        "base": {"control": {"law": 2, "target": "cyclic"}},
        "analysis": "poincare",
        "axes": [{"key": "control.kvs", "logspace": [0.5, 50, n_kvs]},
                 {"key": "cop.start", "linspace": [-0.06, 0.0, n_start]}],
    }


def _prestart(spec) -> int:
    """Runs in a worker: load the kernels, then hold the worker so that the next task goes to another."""
    warm(spec)
    time.sleep(0.5)
    return os.getpid()


def timed(spec, workers: int | None, folder: Path, cell_seconds: float) -> dict:
    path = folder / f"w{workers or 0}.h5"
    if workers is None:
        with SweepWriter(path, spec) as sink:
            run = run_sweep(spec, sink, cell_seconds=cell_seconds)
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(workers, mp_context=context, initializer=init_worker) as pool:
            pids = {f.result() for f in [pool.submit(_prestart, spec) for _ in range(workers)]}
            assert len(pids) == workers, pids
            with SweepWriter(path, spec) as sink:
                run = run_sweep(spec, sink, map=executor_map(pool), workers=workers, cell_seconds=cell_seconds)
    n = run.n_todo
    return {"workers": workers or 1, "mode": "serial" if workers is None else f"pool({workers})", "cells": n,
            "chunk": run.chunk_size, "validate_s": run.validate_seconds, "compute_s": run.compute_seconds,
            "cells_per_s": n / run.compute_seconds, "cell_ms": 1e3 * run.cell_seconds / n,
            "overhead": run.overhead}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=400, help="cells of the 1-vs-2-worker comparison (a square grid)")
    ap.add_argument("--big", type=int, default=10_000, help="cells of the end-to-end CLI run")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved repeats of the comparison (best kept)")
    ap.add_argument("--skip-big", action="store_true")
    args = ap.parse_args()
    side = max(2, round(math.sqrt(args.cells)))
    spec = spec_from_dict(law2_spec(side, side), "<bench>")
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}; {os.cpu_count()} CPUs")
    cell_seconds = warm(spec)
    print(f"law-2 poincare sweep, {spec.n_cells} cells ({side} K_vs x {side} cop.start); one cell ~"
          f"{1e3 * cell_seconds:.1f} ms")
    best: dict = {}
    for rep in range(args.repeat):  # interleaved repeats, best of each: other load on the machine only slows
        for workers in (None, 1, 2):
            with tempfile.TemporaryDirectory() as tmp:
                r = timed(spec, workers, Path(tmp), cell_seconds)
            if r["mode"] not in best or r["cells_per_s"] > best[r["mode"]]["cells_per_s"]:
                best[r["mode"]] = r
    rows = [best["serial"], best["pool(1)"], best["pool(2)"]]
    print(f"best of {args.repeat} interleaved runs each:")
    print(f"{'mode':10s} {'cells':>6s} {'chunk':>6s} {'validate s':>10s} {'compute s':>10s} {'cells/s':>8s} "
          f"{'cell ms':>8s} {'overhead':>9s}")
    for r in rows:
        print(f"{r['mode']:10s} {r['cells']:6d} {r['chunk']:6d} {r['validate_s']:10.2f} {r['compute_s']:10.2f} "
              f"{r['cells_per_s']:8.1f} {r['cell_ms']:8.2f} {100 * r['overhead']:8.1f}%")
    ratio = rows[2]["cells_per_s"] / rows[1]["cells_per_s"]
    print(f"2 workers / 1 worker: {ratio:.2f}x (compute phase); serial / pool(1): "
          f"{rows[0]['cells_per_s'] / rows[1]['cells_per_s']:.2f}")
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")
    if args.skip_big:
        return
    side = max(2, round(math.sqrt(args.big)))
    with tempfile.TemporaryDirectory() as tmp:
        spec_path = Path(tmp) / "big.yaml"
        spec_path.write_text(yaml.safe_dump(law2_spec(side, side), sort_keys=False))
        out = Path(tmp) / "big.h5"
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "copwalk", "sweep", str(spec_path), "-o", str(out),
                               "--workers", "2", "--json", "--quiet"], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            sys.exit(proc.stderr)
        info = json.loads(proc.stdout)
    print(f"copwalk sweep, {info['cells']} cells (law 2 poincare), 2 workers: {wall:.1f} s wall end to end "
          f"(validation {info['validate_seconds']:.1f} s, computation {info['compute_seconds']:.1f} s, "
          f"{info['cells'] / info['compute_seconds']:.1f} cells/s, chunk {info['chunk_size']}, overhead "
          f"{100 * info['overhead']:.1f}%); counts {info['counts']}")
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")


if __name__ == "__main__":
    main()
