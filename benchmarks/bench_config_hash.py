"""The cost of a config's canonical YAML (copwalk.config.to_yaml, hashed for every result and the Problem cache):
PyYAML's C emitter, which copwalk uses where it is built, against its Python emitter, the same text.

    python benchmarks/bench_config_hash.py [--rounds 15] [--calls 50]

On the packaged config and the reduced chain's (law 2, the correction, rough ground): each emitter ``--calls``
times a round, the rounds alternating; the fastest and median time per config. No asserts.
"""

from __future__ import annotations

import argparse
import time

import yaml


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--calls", type=int, default=50)
    a = ap.parse_args()
    from copwalk.config import load_config, loader

    configs = {"paper": load_config(None, []),
               "the reduced chain's": load_config(None, ["terrain.distribution=normal", "terrain.sigma=0.006",
                                                         "control.law=2", "control.kvs=20", "mfpt.model=reduced",
                                                         "control.correction=bezier"])}
    emitters = {"C (copwalk's)": loader._DUMPER, "Python": yaml.SafeDumper}

    def emit(cfg, dumper):
        return yaml.dump(cfg.to_dict(), Dumper=dumper, sort_keys=False, default_flow_style=None, width=1000,
                         allow_unicode=True)

    for name, cfg in configs.items():
        times = {k: [] for k in emitters}
        for _ in range(a.rounds):
            for k, dumper in emitters.items():
                t0 = time.perf_counter()
                for _ in range(a.calls):
                    emit(cfg, dumper)
                times[k].append((time.perf_counter() - t0) / a.calls * 1e3)
        for k, v in times.items():
            v.sort()
            print(f"{name:20s} {k:14s} fastest {v[0]:.3f} ms, median {v[len(v) // 2]:.3f} ms a config")


if __name__ == "__main__":
    main()
