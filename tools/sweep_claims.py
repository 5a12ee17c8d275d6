"""Print the numbers of docs/sweeps.md's "What the shipped sweeps say" claims 1-3 from a cop-profile
sweep file (the 27 x 27 linear l^d grid of configs/sweeps/cop-profile.yaml).

    copwalk sweep configs/sweeps/cop-profile.yaml -o results/cop-profile.h5    # about 30 s on one core
    python tools/sweep_claims.py results/cop-profile.h5

Claims 4 (K_vs) and 5 (model error) read results/kvs-basin.h5 and results/model-error.h5; they have
no script yet (docs/README.md).
"""

from __future__ import annotations

import json
import sys

import numpy as np

import copwalk



def main(path: str) -> None:
    g = copwalk.open_result(path)
    start = np.round(g["cop.start"].values, 6)
    end = np.round(g["cop.end"].values, 6)
    labels = g.attrs["labels"]
    labels = json.loads(labels) if isinstance(labels, str) else list(labels)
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


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tools/sweep_claims.py results/cop-profile.h5")
    main(sys.argv[1])
