"""The reduced MFPT chain bin by bin (analysis.mfpt._bin_row, one call of the map per transition) against in
lockstep (analysis.mfpt_batch.lockstep_rows, one batch per stage and bisection level over a chunk's bins).

    python benchmarks/bench_mfpt_lockstep.py [--bins 200] [--samples 8] [--sigma 0.006] [--law 1 [--kvs 20]]
                                             [--chunks 25,50,100,200] [--repeat 3]

The config of benchmarks/bench_mfpt_reduced.py. The batch form is RoughMap.transitions where the map has one,
else looped(transition) (the definition: the map still one transition at a time). Each figure is the best
CPU time (process_time) of --repeat chains, each on a fresh RoughMap (every landing new, as the chain
runs); lockstep at each chunk size (bins per task, mfpt.CHUNK). Then the chains' bookkeeping, with maps that
cost nothing: bin by bin, every answer replayed from a dict; in lockstep, every batch's answers replayed in
the order asked. Prints figures; no asserts.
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
    ap.add_argument("--chunks", default="25,50,100,200")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    from copwalk.analysis import mfpt as M
    from copwalk.config import config_hash, load_config

    sets = ["terrain.distribution=normal", f"terrain.sigma={a.sigma!r}", f"control.law={a.law}", f"control.kvs={a.kvs!r}",
            f"mfpt.samples={a.samples}", "mfpt.model=reduced", "control.correction=bezier"]
    M.build_chain(load_config(None, sets + ["mfpt.bins=10"]))  # compiled, cached
    cfg = load_config(None, sets + [f"mfpt.bins={a.bins}"])
    real, chunk = M.one_step_map, M.CHUNK

    def batch(c, p):
        s = real(c, p)
        return s if isinstance(s, M.BatchStep) else M.BatchStep(s, M.looped(s))

    def scalar(c, p):
        s = real(c, p)
        return s.one if isinstance(s, M.BatchStep) else s

    def best(fresh=True):
        out = []
        for _ in range(a.repeat):
            if fresh:
                M._ROUGH.clear()
            c0 = time.process_time()
            res = M.build_chain(cfg)
            out.append(time.process_time() - c0)
        return min(out), res

    from copwalk.problem.rough import RoughMap

    form = "RoughMap.transitions" if hasattr(RoughMap, "transitions") else "looped(RoughMap.transition)"
    print(f"chain: {a.bins} bins x {a.samples} strata, sigma {a.sigma * 1e3:g} mm, law {a.law}"
          f"{'' if a.law == 1 else f' K_vs {a.kvs:g}'}; batch form {form}; load {os.getloadavg()[0]:.1f}")
    M.one_step_map = scalar
    t, ref = best()
    print(f"  bin by bin (CHUNK {chunk}): {t:.3f} s CPU, MFPT {ref.mfpt:.9g}", flush=True)
    M.one_step_map = batch
    for k in (int(x) for x in a.chunks.split(",")):
        M.CHUNK = k
        t, res = best()
        print(f"  lockstep, {k} bins a task: {t:.3f} s CPU, MFPT {res.mfpt:.9g}"
              f"{'' if res.mfpt == ref.mfpt else ' (DIFFERS)'}", flush=True)
    M.CHUNK = chunk

    # ---- the bookkeeping: maps that cost nothing
    M.one_step_map = scalar
    M._ROUGH.clear()
    M.build_chain(cfg)
    rm = M._ROUGH[config_hash(cfg)]
    seen, one = {}, rm.transition

    def recording(sd, h):
        seen[sd, h] = out = one(sd, h)
        return out
    rm.transition = recording
    M.build_chain(cfg)
    rm.transition = lambda sd, h: seen[sd, h]
    t_scalar, _ = best(fresh=False)
    tapes, pos = [], [0]
    looped = M.looped(rm.transition)

    def taping(sds, hs):
        tapes.append(looped(sds, hs))
        return tapes[-1]

    def replay(sds, hs):
        pos[0] += 1
        return tapes[pos[0] - 1]
    M.one_step_map = lambda c, p: M.BatchStep(rm.transition, taping)
    M.build_chain(cfg)
    M.one_step_map = lambda c, p: M.BatchStep(rm.transition, replay)
    out = []
    for _ in range(a.repeat):
        pos[0] = 0
        c0 = time.process_time()
        M.build_chain(cfg)
        out.append(time.process_time() - c0)
    M.one_step_map = real
    print(f"  bookkeeping (the whole chain, its map free): bin by bin {t_scalar * 1e3:.1f} ms CPU ({len(seen)} "
          f"transitions), lockstep {min(out) * 1e3:.1f} ms CPU ({len(tapes)} batches)")


if __name__ == "__main__":
    main()
