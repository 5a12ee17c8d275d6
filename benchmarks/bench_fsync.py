"""Cost of the fsync at sweep checkpoints (issue 14). Plain script:

    python benchmarks/bench_fsync.py [--cells 2000] [--chunks 1,10,100] [--repeat 3] [--dir PATH]

Writes the chunks of a ``--cells``-cell poincare sweep file (synthetic results: no analysis runs, so
only the writing is timed) with ``SweepWriter(fsync=True)`` and ``fsync=False``, for each chunk size,
in ``--dir`` (default: a temporary folder; the disk under test). Prints, best of ``--repeat``, the
time per checkpoint (one chunk: data, flush, fsync, done flags, flush, fsync) with and without fsync,
and the cost relative to a 0.5 s chunk of computation (the runner's default chunk length).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from copwalk.storage.sweep import SweepWriter
from copwalk.sweep import ChunkResult, spec_from_dict


def _spec(cells: int):
    return spec_from_dict({"analysis": "poincare", "axes": [{"key": "cop.start",
                                                             "linspace": [-0.06, 0.0, cells]}]})


def _chunks(spec, size: int):
    n = spec.n_cells
    for lo in range(0, n, size):
        idx = np.arange(lo, min(n, lo + size), dtype=np.int64)
        values = {fld.name: np.full(idx.size, 1.5) if fld.dtype == "f8" else np.zeros(idx.size, np.int64)
                  for fld in spec.fields}
        yield ChunkResult(idx, np.zeros(idx.size, np.int8), ["0123456789abcdef"] * idx.size, [""] * idx.size,
                          values)


def _time(spec, folder: Path, size: int, fsync: bool) -> float:
    path = folder / f"bench-{size}-{int(fsync)}.h5"
    if path.exists():
        path.unlink()
    chunks = list(_chunks(spec, size))
    with SweepWriter(path, spec, fsync=fsync) as w:
        w.begin()
        t0 = time.perf_counter()
        for c in chunks:
            w.write(c)
        elapsed = time.perf_counter() - t0
    path.unlink()
    return elapsed / len(chunks)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=2000)
    ap.add_argument("--chunks", default="1,10,100")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--dir", type=Path, default=None)
    args = ap.parse_args()
    spec = _spec(args.cells)
    with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
        folder = Path(tmp)
        print(f"sweep file of {args.cells} cells in {folder} (load average {os.getloadavg()[0]:.2f})")
        print(f"{'chunk':>6} {'fsync ms':>9} {'no fsync ms':>12} {'cost ms':>8} {'of 0.5 s':>9}")
        for size in (int(s) for s in args.chunks.split(",")):
            on = min(_time(spec, folder, size, True) for _ in range(args.repeat))
            off = min(_time(spec, folder, size, False) for _ in range(args.repeat))
            print(f"{size:>6} {on * 1e3:>9.3f} {off * 1e3:>12.3f} {(on - off) * 1e3:>8.3f} "
                  f"{(on - off) / 0.5:>9.2%}")


if __name__ == "__main__":
    main()
