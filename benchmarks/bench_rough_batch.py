"""The reduced map's batch (RoughMap.transitions) on the MFPT chain's own requests, replayed in lockstep.

    python benchmarks/bench_rough_batch.py [--bins 200] [--samples 8] [--sigma 0.006] [--law 1 [--kvs 20]]
                                           [--friction MU]

The chain of benchmarks/bench_mfpt_reduced.py is run once (warm) with its transition recorded: each bin's
requests (sdot, h) in order (a bin is its centre sdot). They are then replayed on a fresh map (every
height new, as the chain runs): one by one through ``transition`` (today's chain), and in lockstep
batches through ``transitions``: every bin's strata at once, then every bin's k-th request after its
strata for k = 1, 2, ... (the edge bisections advance one level per batch: what a chain that asks the
map in batches does). The replays' answers are checked equal to the recorded ones. Prints CPU times
(process_time) and an estimate of the merged chain: the batched replay plus the chain's bookkeeping
(the recorded answers replayed through the chain for nothing). No asserts.
"""

from __future__ import annotations

import argparse
import os
import time
from collections import OrderedDict

import numpy as np

CLK = time.process_time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bins", type=int, default=200)
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--sigma", type=float, default=0.006)
    ap.add_argument("--law", type=int, default=1)
    ap.add_argument("--kvs", type=float, default=20.0)
    ap.add_argument("--friction", type=float, default=None)
    ap.add_argument("--richardson", action="store_true",
                    help="replay on RoughMap(richardson=True): the answers compared to the fine table's, not asserted")
    a = ap.parse_args()
    from copwalk.analysis import mfpt as M
    from copwalk.config import config_hash, load_config
    from copwalk.problem import Problem
    from copwalk.problem.rough import RoughMap

    sets = ["terrain.distribution=normal", f"terrain.sigma={a.sigma!r}", f"control.law={a.law}",
            f"control.kvs={a.kvs!r}", f"mfpt.samples={a.samples}", "mfpt.model=reduced", "control.correction=bezier"]
    if a.friction is not None:
        sets.append(f"terrain.friction={a.friction!r}")
    M.build_chain(load_config(None, sets + ["mfpt.bins=10"]))  # compiled, cached
    cfg = load_config(None, sets + [f"mfpt.bins={a.bins}"])
    pb = Problem.from_config(cfg)

    # ---- the chain's requests, per bin in order
    M._ROUGH.clear()
    M.build_chain(cfg)
    rm = M._ROUGH[config_hash(cfg)]
    bins: OrderedDict[float, list] = OrderedDict()
    answers = {}
    real = rm.transition

    def recording(sd, h):
        bins.setdefault(sd, []).append(h)
        answers[sd, h] = out = real(sd, h)
        return out
    rm.transition = recording
    M.build_chain(cfg)
    rm.transition = lambda sd, h: answers[sd, h]
    c0 = CLK()
    M.build_chain(cfg)
    null = CLK() - c0
    M._ROUGH.clear()
    n_tr = sum(len(v) for v in bins.values())
    n_h = len({h for v in bins.values() for h in v})
    S = a.samples

    # ---- one by one (today's chain)
    R = RoughMap(pb)
    R.cache_size = 10**9
    c0 = CLK()
    one = [R.transition(sd, h) for sd, hs in bins.items() for h in hs]
    t_one = CLK() - c0
    assert np.array_equal(np.array(one), np.array([answers[sd, h] for sd, hs in bins.items() for h in hs]),
                          equal_nan=True)

    # ---- lockstep batches: the strata, then level by level
    R = RoughMap(pb, richardson=a.richardson)
    R.cache_size = 10**9
    batches = [[(sd, h) for sd, hs in bins.items() for h in hs[:S]]]
    depth = max(len(hs) for hs in bins.values())
    for k in range(S, depth):
        batches.append([(sd, hs[k]) for sd, hs in bins.items() if len(hs) > k])
    arrays = [(np.array([p[0] for p in b]), np.array([p[1] for p in b])) for b in batches]
    c0 = CLK()
    outs = [R.transitions(sd, h) for sd, h in arrays]
    t_batch = CLK() - c0
    differ, worst = 0, 0.0
    for (sd, h), (c, x, e) in zip(arrays, outs):
        want = np.array([answers[p] for p in zip(sd.tolist(), h.tolist())])
        if a.richardson:
            differ += int(np.count_nonzero(c != want[:, 0]))
            ok = (c == 0) & (want[:, 0] == 0)
            worst = max(worst, float(np.max(np.abs(x[ok] - want[ok, 1]) / want[ok, 1], initial=0.0)))
            continue
        assert np.array_equal(c, want[:, 0].astype(np.int64))
        assert np.array_equal(x, want[:, 1], equal_nan=True) and np.array_equal(e, want[:, 2], equal_nan=True)
    fallbacks = R.fallbacks
    # the same batches with every landing cached: the transitions alone
    c0 = CLK()
    for sd, h in arrays:
        R.transitions(sd, h)
    t_cached = CLK() - c0
    sizes = [len(b) for b in batches]
    print(f"chain: {a.bins} bins x {S} strata, sigma {a.sigma * 1e3:g} mm, law {a.law}"
          f"{'' if a.law == 1 else f' K_vs {a.kvs:g}'}{'' if a.friction is None else f', mu {a.friction:g}'}: "
          f"{n_tr} transitions, {n_h} distinct heights, {len(batches)} lockstep batches (sizes {sizes[0]}, then "
          f"{sizes[1] if len(sizes) > 1 else 0} .. {sizes[-1]}); load {os.getloadavg()[0]:.1f}")
    print(f"  one by one (transition): {t_one:.3f} s CPU ({t_one / n_tr * 1e6:.1f} us a transition)")
    print(f"  lockstep (transitions): {t_batch:.3f} s CPU ({t_batch / n_tr * 1e6:.1f} us a transition); every "
          f"landing cached {t_cached:.3f} s ({t_cached / n_tr * 1e6:.1f} us a transition), so the landings "
          f"{(t_batch - t_cached) / n_h * 1e6:.0f} us a height; corrected stretch "
          f"{'by Richardson, ' + str(fallbacks) + ' transitions on the fine table' if R.richardson else 'on the fine table'}")
    if a.richardson:
        print(f"  Richardson against the fine table: {differ} codes differ, next sdot within {worst:.1e} relative")
    print(f"  the chain's bookkeeping {null:.3f} s CPU: a merged chain ~ {t_batch + null:.3f} s CPU")


if __name__ == "__main__":
    main()
