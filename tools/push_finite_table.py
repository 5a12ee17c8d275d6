"""The tables of docs/robustness.md's "Finite pushes": the survived impulse against s for each law and
push duration, forward and backward, with the outcome just above the bound, from `copwalk push` files
(one file per push.duration, each with the same curves and phases).

    python tools/push_finite_table.py results/push.h5 results/push-d0.05.h5 results/push-d0.2.h5
"""

from __future__ import annotations

import sys

from copwalk.outcomes import Outcome
from copwalk.storage.robustness import read_push


def _name(law, kvs):
    return "law 1" if law == 1 else f"law 2, K_vs = {kvs:g}"


def _what(d: float) -> str:
    return "impulse" if d == 0.0 else f"{d:g} s"


def tables(files: list[list]) -> None:
    curves = [c for f in files for c in f]
    laws = list(dict.fromkeys((c.law, c.kvs) for c in curves))
    durations = sorted({c.duration for c in curves})
    by = {(c.law, c.kvs, c.duration): c for c in curves}
    cols = [(law, d) for law in laws for d in durations if (*law, d) in by]
    phases = by[(*cols[0][0], cols[0][1])].phases
    for direction in ("forward", "backward"):
        print(f"\n{direction} [N s] (outcome just above the bound)\n")
        print("| s | " + " | ".join(f"{_name(*law)}, {_what(d)}" for law, d in cols) + " |")
        print("|---|" + "---|" * len(cols))
        for i, s in enumerate(phases):
            cells = []
            for law, d in cols:
                c = by[(*law, d)]
                code = getattr(c, f"{direction}_outcome")[i]
                cells.append(f"{c.bound(direction)[i]:.1f} ({Outcome(int(code)).label})")
            print(f"| {s:.3f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    tables([read_push(p) for p in sys.argv[1:]])
