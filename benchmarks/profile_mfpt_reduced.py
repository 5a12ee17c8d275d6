"""Where the reduced MFPT chain's time goes, by function: cProfile of one chain (the config of
benchmarks/bench_mfpt_reduced.py), after a warm-up chain (kernels compiled).

    python benchmarks/profile_mfpt_reduced.py [--law 1] [--bins 200] [--sort tottime] [--rows 25]

Prints pstats' table (the profiler's own overhead inflates the small Python calls); no asserts.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--law", type=int, default=1)
    ap.add_argument("--kvs", type=float, default=20.0)
    ap.add_argument("--bins", type=int, default=200)
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--sigma", type=float, default=0.006)
    ap.add_argument("--sort", default="tottime")
    ap.add_argument("--rows", type=int, default=25)
    a = ap.parse_args()
    from copwalk.analysis import mfpt as M
    from copwalk.config import load_config

    sets = ["terrain.distribution=normal", f"terrain.sigma={a.sigma!r}", f"control.law={a.law}",
            f"control.kvs={a.kvs!r}", f"mfpt.samples={a.samples}", "mfpt.model=reduced", "control.correction=bezier"]
    M.build_chain(load_config(None, sets + ["mfpt.bins=10"]))  # compiled
    cfg = load_config(None, sets + [f"mfpt.bins={a.bins}"])
    M._ROUGH.clear()  # every height new, as the chain runs
    prof = cProfile.Profile()
    prof.enable()
    M.build_chain(cfg)
    prof.disable()
    pstats.Stats(prof).sort_stats(a.sort).print_stats(a.rows)


if __name__ == "__main__":
    main()
