"""The reduced MFPT chain (mfpt.model=reduced) against the full-order chain on the same grid.

    python benchmarks/bench_mfpt_reduced.py [--bins 200] [--samples 8] [--sigma 0.006] [--law 1 [--kvs 20]]
                                            [--reduced-only REPS] [--python-groups] [--repeat N]

Both chains serial in this process, with control.correction=bezier (the full-order chain needs a
closed loop that applies the correction; without it, it runs the uncorrected loop, whose cost per
transition is the same: one simulation from the section through the impact to the next section).
Each chain is run once after a warm-up chain of 10 bins (the kernels compiled, the problem cached),
so the figures are the chains' own. Prints both times (wall and this process's CPU: on a loaded machine
the CPU time is the steadier), their ratios and the machine's load average. BLAS on one thread, as
copwalk's command line runs it (copwalk.threads), unless a thread count is set.
No asserts (issue 27's target: the reduced chain >= 100x faster). ``--reduced-only REPS``: the reduced chain
alone, REPS times, each on a new map (every height new), its fastest and median CPU time (the steady figure
on a machine shared with other runs; any tree's copwalk by PYTHONPATH). ``--python-groups``: the map's groups by
its Python path, without the compiled batch (what the batch alone brings). ``--repeat N``: both chains N times,
alternating (a slow spell of the machine falls on both), each run on a new config; their fastest and median CPU
times, and the ratio by run.
"""

from __future__ import annotations

import argparse
import os
import time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bins", type=int, default=200)
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--sigma", type=float, default=0.006)
    ap.add_argument("--law", type=int, default=1)
    ap.add_argument("--kvs", type=float, default=20.0)
    ap.add_argument("--reduced-only", type=int, default=0, metavar="REPS")
    ap.add_argument("--python-groups", action="store_true",
                    help="the map's height groups by its Python path (RoughMap._group), not the compiled batch")
    ap.add_argument("--repeat", type=int, default=0, metavar="N",
                    help="both chains N times, alternating, each on a new map and a new config: their fastest and "
                         "median CPU times and the ratios of those")
    ap.add_argument("--correction-full", default="bezier",
                    help="control.correction of the full-order chain (none until the closed loop applies it)")
    a = ap.parse_args()
    from copwalk.threads import one_blas_thread

    one_blas_thread()  # as copwalk's command line runs (copwalk.threads): BLAS's threads slowed law 2's setup 1.3x
    from copwalk.analysis.mfpt import build_chain
    from copwalk.config import load_config

    base = ["terrain.distribution=normal", f"terrain.sigma={a.sigma!r}", f"control.law={a.law}",
            f"control.kvs={a.kvs!r}", f"mfpt.samples={a.samples}"]
    if a.python_groups:
        from copwalk.problem import rough

        init = rough.RoughMap.__init__

        def no_batch(self, *args, **kw):
            init(self, *args, **kw)
            self._ctx = None

        rough.RoughMap.__init__ = no_batch
    if a.reduced_only:
        from copwalk.analysis import mfpt as M

        sets = base + ["mfpt.model=reduced", "control.correction=bezier"]
        build_chain(load_config(None, sets + ["mfpt.bins=10"]))  # warm-up
        cfg = load_config(None, sets + [f"mfpt.bins={a.bins}"])
        cpu = []
        for _ in range(a.reduced_only):
            M._ROUGH.clear()  # a new map, as a new config gets
            c0 = time.process_time()
            res = build_chain(cfg)
            cpu.append(time.process_time() - c0)
        cpu.sort()
        print(f"reduced  chain: law {a.law}, {a.reduced_only} runs: fastest {cpu[0]:.4f} s CPU, median "
              f"{cpu[len(cpu) // 2]:.4f} s, MFPT {res.mfpt!r}, load {os.getloadavg()[0]:.1f}")
        return
    if a.repeat:
        _repeated(a, base)
        return
    times, cpus = {}, {}
    for model, corr in (("reduced", "bezier"), ("full", a.correction_full)):
        sets = base + [f"mfpt.model={model}", f"control.correction={corr}"]
        build_chain(load_config(None, sets + ["mfpt.bins=10"]))  # warm-up
        cfg = load_config(None, sets + [f"mfpt.bins={a.bins}"])
        t0, c0 = time.perf_counter(), time.process_time()
        res = build_chain(cfg)
        times[model] = time.perf_counter() - t0
        cpus[model] = time.process_time() - c0
        print(f"{model:8s} chain: {a.bins} bins x {a.samples} strata, sigma {a.sigma * 1e3:g} mm, law {a.law}"
              f"{'' if a.law == 1 else f' K_vs {a.kvs:g}'}, correction {corr}: {times[model]:.3f} s "
              f"({cpus[model]:.3f} s CPU), "
              f"MFPT {res.mfpt:.6g}, load {os.getloadavg()[0]:.1f}", flush=True)
    print(f"ratio full / reduced: {times['full'] / times['reduced']:.1f} "
          f"(CPU {cpus['full'] / cpus['reduced']:.1f})")


def _repeated(a, base) -> None:
    """``--repeat``: the chains alternating, so that a slow spell of the machine falls on both; each run a new
    config (its own Problem, map and section steps, as a command's one run builds them)."""
    from copwalk.analysis import mfpt as M
    from copwalk.analysis.mfpt import build_chain
    from copwalk.config import load_config

    models = (("reduced", "bezier"), ("full", a.correction_full))
    # warm-up: the kernels compiled, and loaded from numba's cache: the reduced chain's at full size (a chain of
    # 10 bins left some of them to the first timed run, 0.116 s against 0.066-0.075 s after it, law 1)
    for model, corr in models:
        bins = a.bins - 1 if model == "reduced" else 10
        build_chain(load_config(None, base + [f"mfpt.model={model}", f"control.correction={corr}", f"mfpt.bins={bins}"]))
    cpu = {m: [] for m, _ in models}
    mfpts = {}
    for k in range(a.repeat):
        for model, corr in models:
            # a new config each run: one bin more each time (the chain's work grows by 1/200 a run)
            cfg = load_config(None, base + [f"mfpt.model={model}", f"control.correction={corr}",
                                            f"mfpt.bins={a.bins + k}"])
            M._ROUGH.clear()
            c0 = time.process_time()
            mfpts[model] = build_chain(cfg).mfpt
            cpu[model].append(time.process_time() - c0)
            print(f"  run {k + 1}: {model:8s} {cpu[model][-1]:.3f} s CPU, load {os.getloadavg()[0]:.1f}", flush=True)
    stat = {m: (min(v), sorted(v)[len(v) // 2]) for m, v in cpu.items()}
    for m, (lo, med) in stat.items():
        print(f"{m:8s} chain: {a.bins}..{a.bins + a.repeat - 1} bins x {a.samples} strata, sigma {a.sigma * 1e3:g} mm, "
              f"law {a.law}: fastest {lo:.3f} s CPU, median {med:.3f} s (MFPT {mfpts[m]:.6g})")
    print(f"ratio full / reduced: fastest {stat['full'][0] / stat['reduced'][0]:.1f}, median "
          f"{stat['full'][1] / stat['reduced'][1]:.1f}, by run "
          + ", ".join(f"{f / r:.1f}" for f, r in zip(cpu["full"], cpu["reduced"])))


if __name__ == "__main__":
    main()
