"""Print the numbers of docs/sweeps.md's "What the shipped sweeps say" from the shipped sweeps' files:
claims 1-3 from configs/sweeps/cop-profile.yaml's, 4 from kvs-basin.yaml's, 5 from model-error.yaml's.

    copwalk sweep configs/sweeps/cop-profile.yaml -o results/cop-profile.h5    # about 30 s on one core
    copwalk sweep configs/sweeps/kvs-basin.yaml -o results/kvs-basin.h5        # about 75 s
    copwalk sweep configs/sweeps/model-error.yaml -o results/model-error.h5    # about 30 s
    python tools/sweep_claims.py results/cop-profile.h5 [results/kvs-basin.h5 results/model-error.h5]

Each file is recognised by its sweep's name.
"""

from __future__ import annotations

import json
import sys

import numpy as np

import copwalk



def _labels(g):
    labels = g.attrs["labels"]
    return json.loads(labels) if isinstance(labels, str) else list(labels)


def cop_profile(g) -> None:
    start = np.round(g["cop.start"].values, 6)
    end = np.round(g["cop.end"].values, 6)
    labels = _labels(g)
    cyc = g.status.values == labels.index("cycle")
    v = np.where(cyc, g.mean_speed.values, np.nan)
    dstart = (v[1:, :] < v[:-1, :])[cyc[1:, :] & cyc[:-1, :]]
    dend = (v[:, 1:] < v[:, :-1])[cyc[:, 1:] & cyc[:, :-1]]
    print("1. moving one end of l^d forward by 1 cm lowers the mean speed in "
          f"{dstart.sum()} of {dstart.size} (start) and {dend.sum()} of {dend.size} (end) neighbouring pairs with cycles")
    i = {round(x, 2): k for k, x in enumerate(start)}
    j = {round(x, 2): k for k, x in enumerate(end)}
    fast = np.unravel_index(np.nanargmax(v), v.shape)
    print(f"   fastest cell: start {start[fast[0]]:g}, end {end[fast[1]]:g}, {np.nanmax(v):.2f} m/s; constant l^d "
          + ", ".join(f"{c:g} m {v[i[c], j[c]]:.2f} m/s" for c in (-0.06, 0.0, 0.06)))
    p = (i[-0.06], j[0.18])
    print(f"   the paper's profile -0.06 -> 0.18 m: sdot_c(1) {g.fixed_point.values[p]:.2f} 1/s, Delta "
          f"{g.slope.values[p]:.3f}, {v[p]:.2f} m/s; shifted forward by 1 and 2 cm: "
          f"{v[i[-0.05], j[0.19]]:.2f} and {v[i[-0.04], j[0.20]]:.2f} m/s")
    counts = {lab: int((g.status.values == k).sum()) for k, lab in enumerate(labels)}
    mean = (start[:, None] + end[None, :]) / 2
    print(f"2. {counts}; every start >= 0.16 m without a cycle: {bool((~cyc[start >= 0.16 - 1e-9, :]).all())}; "
          f"a cell with mean < 0.05 m without a cycle: {bool((~cyc & (mean < 0.05 - 1e-9)).any())}; "
          f"largest mean with a cycle {mean[cyc].max():.3f} m")
    last = []
    for r in range(len(start)):
        ks = np.flatnonzero(cyc[r])
        if len(ks) and ks[-1] + 1 < len(end) and not cyc[r, ks[-1] + 1:].any():
            last.append(v[r, ks[-1]])
    print(f"   last cycle of each row before the boundary: {min(last):.2f} to {max(last):.2f} m/s ({len(last)} rows)")
    c, q = (i[0.06], j[0.06]), p
    bmin, bmax, sl = g.basin_min.values, g.basin_max.values, g.slope.values
    w = bmax - bmin
    print(f"3. mean 0.06 m: constant l^d basin [{bmin[c]:.2f}, {bmax[c]:.2f}], width {w[c]:.2f}, Delta {sl[c]:.3f}, "
          f"{v[c]:.2f} m/s; the paper's [{bmin[q]:.2f}, {bmax[q]:.2f}], width {w[q]:.2f} "
          f"({w[q] / w[c] - 1:+.0%}), Delta {sl[q]:.3f}, {v[q]:.2f} m/s")
    # one cm of start traded for one cm of end: (start - 0.01, end + 0.01) against (start, end)
    a, b = cyc[1:, :-1], cyc[:-1, 1:]  # (r, k + 1 from r - 1) pairs: cell (r - 1, k + 1) vs (r, k)
    both = a & b
    wider = (w[:-1, 1:] > w[1:, :-1])[both]
    steeper = (sl[:-1, 1:] > sl[1:, :-1])[both]
    print(f"   trading 1 cm of start for 1 cm of end: basin wider in {wider.sum()} of {both.sum()} pairs with cycles, "
          f"slope higher in {steeper.sum()}")


def kvs_basin(g) -> None:
    labels = _labels(g)
    kvs, f = g["control.kvs"].values, np.round(g["sim.speed_factor"].values, 2)
    st = g.status.values
    col = {round(x, 1): k for k, x in enumerate(f)}
    conv = st == labels.index("converged")
    print("4. K_vs | reduced slope | steps to 0.1 % from 0.5x, 1.2x, 1.6x, 1.9x | CoP on a limit from 0.5x "
          "| sdot_1(1) from 1.6x, 1.9x | converges from (x cyclic sdot(0), 1/s)")
    for i, k in enumerate(kvs):
        ok = np.flatnonzero(conv[i])
        steps = ", ".join(f"{g.steps_to_converge.values[i, col[c]]:g}" for c in (0.5, 1.2, 1.6, 1.9))
        sd1 = ", ".join(f"{g.sdot_end.values[i, col[c], 0]:.5g}" for c in (1.6, 1.9))
        print(f"   {k:.3g} | {g.cycle_slope.values[i, 0]:.2g} | {steps} | {g.cop_saturation.values[i, col[0.5]]:.2%} | {sd1} "
              f"| {f[ok[0]]:g}x-{f[ok[-1]]:g}x ({g.sdot0.values[i, ok[0]]:.2f}-{g.sdot0.values[i, ok[-1]]:.2f})")
    beyond = st[:, f > 2.05]
    print(f"   below 0.3x: {sorted({labels[x] for x in st[:, f < 0.25].ravel()})}; from 2.1x: "
          + ", ".join(f"{labels[x]} {int((beyond == x).sum())}" for x in np.unique(beyond)) + f" of {beyond.size}")


def model_error(g) -> None:
    labels = _labels(g)
    law, torso = g["control.law"].values, np.round(g["plant_error.torso.mass"].values, 2)
    shank_key = [d for d in g.sdot_final.dims if d.startswith("plant_error.shank")][0]
    shank = np.round(g[shank_key].values, 2)
    it, js = list(torso).index(0.5), list(shank).index(0.3)
    done = labels.index("completed")
    for a, name in enumerate(law):
        st = g.status.values[a]
        ok = st == done
        sd, v = g.sdot_final.values[a], g.mean_speed.values[a]
        fail = st != done
        worst = {float(shank[j]): float(torso[fail[:, j]].max()) for j in range(len(shank)) if fail[:, j].any()}
        print(f"5. law {name}: " + ", ".join(f"{lab} {int((st == k).sum())}" for k, lab in enumerate(labels) if (st == k).any())
              + f" of {st.size}; the paper's errors (trunk +50 %, shank +30 %): sdot_20(1) {sd[it, js]:.4g} 1/s, "
              f"{v[it, js]:.3g} m/s, CoP [{g.cop_min.values[a, it, js]:.3f}, {g.cop_max.values[a, it, js]:.3f}] m; "
              f"completed runs: sdot_final [{sd[ok].min():.5g}, {sd[ok].max():.5g}] 1/s, mean speed "
              f"[{v[ok].min():.3g}, {v[ok].max():.3g}] m/s; largest trunk error that fails, by shank error: {worst}")
        print(f"   steps completed by the failing runs: {sorted(set(g.steps_completed.values[a][fail].tolist()))}")


def main(paths) -> None:
    for path in paths:
        g = copwalk.open_result(path)
        kinds = {"cop-profile": cop_profile, "kvs-basin": kvs_basin, "model-error": model_error}
        if g.attrs.get("name") not in kinds:
            sys.exit(f"sweep_claims: {path} is sweep {g.attrs.get('name')!r}, not one of {', '.join(kinds)}")
        kinds[g.attrs["name"]](g)


if __name__ == "__main__":
    if not sys.argv[1:]:
        sys.exit("usage: python tools/sweep_claims.py results/cop-profile.h5 [results/kvs-basin.h5 results/model-error.h5]")
    main(sys.argv[1:])
