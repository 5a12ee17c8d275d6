"""The numbers of docs/toe-contact.md's "Pushes and rough ground": the survivable push at a few phases
and the MFPT at one sigma, the paper's gait against configs/toe-roll.yaml (same speed factor, law 1),
through the commands' own functions (copwalk.analysis.push.push_curve, copwalk.analysis.mfpt.mfpt).

    PYTHONPATH=. python tools/toe_commands_numbers.py [--push] [--mfpt] [--workers N]

Small on purpose (the toe roll's simulator is SciPy-driven): the push at 5 phases, 3 recovery steps,
tolerance 0.5 N s; the chain with 20 bins x 4 strata at sigma = 4 mm.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

from copwalk.analysis.mfpt import mfpt
from copwalk.analysis.push import push_curve
from copwalk.config import load_config

PUSH = ["push.phases=5", "push.margin=0.1", "push.recovery_steps=3", "push.tolerance=0.5", "push.max_impulse=40"]
MFPT = ["terrain.distribution=normal", "terrain.sigma=0.004", "mfpt.bins=20", "mfpt.samples=4"]
GAITS = (("flat foot", None), ("toe roll", "configs/toe-roll.yaml"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--push", action="store_true")
    ap.add_argument("--mfpt", action="store_true")
    ap.add_argument("--duration", type=float, default=0.0, help="push.duration (s)")
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args()
    pool = ProcessPoolExecutor(a.workers) if a.workers > 1 else None
    run = pool.map if pool else map
    for name, path in GAITS:
        if a.push or not a.mfpt:
            t0 = time.perf_counter()
            c = push_curve(load_config(path, [*PUSH, f"push.duration={a.duration}"]), map=run)
            print(f"push, {name}, duration {a.duration:g} s ({time.perf_counter() - t0:.0f} s):")
            for s, f, b, fo, bo in zip(c.phases, c.forward, c.backward, c.summary()["forward_outcomes"],
                                       c.summary()["backward_outcomes"]):
                print(f"  s = {s:.2f}: forward {f:6.2f} N s ({fo}), backward {b:6.2f} N s ({bo})")
        if a.mfpt or not a.push:
            t0 = time.perf_counter()
            r = mfpt(load_config(path, MFPT), map=run)
            modes = ", ".join(f"{k} {v:.3f}" for k, v in r.failure_modes().items())
            print(f"mfpt, {name}, sigma 4 mm, 20 bins x 4 strata ({time.perf_counter() - t0:.0f} s): MFPT "
                  f"{r.mfpt:.6g} steps, from the cycle {r.start_expected_steps:.6g}; failures: {modes}")


if __name__ == "__main__":
    main()
