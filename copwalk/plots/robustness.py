"""Figures of the robustness results: push-recovery curves and the MFPT against sigma."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from copwalk.plots.registry import figure_kind
from copwalk.plots.style import SINGLE_LEGEND, axes_or_new, legend, styled

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes


def _name(law: int, kvs: float) -> str:
    """The law's name with K_vs, the one parameter a push or MFPT file keeps."""
    from copwalk.problem.laws import law_of

    return law_of(law).name(_Kvs(float(kvs)), tex=True)


def _shows_kvs(law: int) -> bool:
    from copwalk.problem.laws import law_of

    return any(p.key == "kvs" for p in law_of(law).shown)


class _Kvs:
    def __init__(self, kvs: float):
        self.kvs = kvs


@figure_kind("push", reads=("push",),
             help="largest survived impulse against the phase s of the push, forward and backward, every curve")
@styled
def plot_push(curves, ax: "Axes | None" = None) -> "Axes":
    """Survivable impulse (N s) against s: forward above the axis, backward below (as -I), one colour
    per curve (law 1, law 2 at each K_vs). A point at the bracket's top is censored (open marker).
    Returns the axes."""
    ax = axes_or_new(ax, SINGLE_LEGEND)
    for i, c in enumerate(curves):
        color = f"C{i}"
        ax.plot(c.phases, c.forward, "-", color=color, label=_name(c.law, c.kvs))
        ax.plot(c.phases, -c.backward, "--", color=color)
        for b, sign in ((c.forward, 1), (c.backward, -1)):
            cens = b >= c.max_impulse
            if cens.any():
                ax.plot(c.phases[cens], sign * b[cens], "o", mfc="none", color=color)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("phase s of the push")
    ax.set_ylabel("survived impulse [N s] (forward +, backward -)")
    if curves:
        ax.set_title(f"push on the {curves[0].point}, survived = {curves[0].recovery_steps} more steps")
    legend(ax, loc="center left", bbox_to_anchor=(1.02, 0.5))
    return ax


@figure_kind("push-durations", reads=("push",), combine=True, default=False,
             help="survived impulse against the phase s of every push file on one figure: forward and backward "
                  "panels, a colour per law, a line style per push.duration (impulse, finite pushes)")
@styled
def plot_push_durations(files, axes=None):
    """Survivable impulse (N s) against s, forward (left) and backward (right), for the curves of every
    file given (a file is a list of curves, e.g. one ``copwalk push`` run per push.duration): a colour
    per (law, K_vs), a line style per duration. Censored points (the bracket survived) are open
    markers. Returns the two axes."""
    import matplotlib.pyplot as plt

    curves = [c for f in files for c in (f if isinstance(f, (list, tuple)) else [f])]
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10.0, 3.9), sharey=True, layout="constrained")
    laws = list(dict.fromkeys((c.law, c.kvs) for c in curves))
    durations = sorted({c.duration for c in curves})
    styles = ("-", "--", ":", "-.")
    for c in curves:
        color = f"C{laws.index((c.law, c.kvs))}"
        ls = styles[durations.index(c.duration) % len(styles)]
        what = "impulse" if c.duration == 0.0 else f"{c.duration:g} s"
        for ax, b in zip(axes, (c.forward, c.backward)):
            ax.plot(c.phases, b, ls=ls, color=color, label=f"{_name(c.law, c.kvs)}, {what}")
            cens = b >= c.max_impulse
            if cens.any():
                ax.plot(c.phases[cens], b[cens], "o", mfc="none", color=color)
    for ax, d in zip(axes, ("forward", "backward")):
        ax.set_xlabel("phase s of the push")
        ax.set_title(f"{d} push" + (f" on the {curves[0].point}" if curves else ""))
    axes[0].set_ylabel("survived impulse [N s]")
    legend(axes[1], loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize="small")
    return axes


@figure_kind("mfpt", reads=("mfpt",), help="mean first-passage time against the terrain's sigma, log scale, "
                                           "per law and K_vs, with the Monte Carlo estimates")
@styled
def plot_mfpt(chains, ax: "Axes | None" = None) -> "Axes":
    """MFPT (steps, log scale) against sigma (mm), one line per (law, K_vs); Monte Carlo means with
    their 95 % intervals where the file has them; MFPTs above the chain's bound are drawn at it (open
    triangles, not joined to the line). Returns the axes."""
    ax = axes_or_new(ax, SINGLE_LEGEND)
    groups: dict = {}
    for r in chains:
        groups.setdefault((r.law, r.kvs if _shows_kvs(r.law) else 0.0), []).append(r)
    for i, ((law, kvs), rs) in enumerate(sorted(groups.items())):
        rs = sorted(rs, key=lambda r: r.sigma)
        color = f"C{i}"
        sig = np.array([r.sigma * 1000 for r in rs])
        val = np.array([min(r.mfpt, r.resolvable_bound) for r in rs])
        above = np.array([r.above_bound for r in rs])
        ax.plot(sig[~above], val[~above], "-o", color=color, label=_name(law, kvs))  # the bound is not a value
        if above.any():
            ax.plot(sig[above], val[above], "^", mfc="none", ms=9, color=color)
        for r in rs:
            if len(r.mc_steps):
                mean, se, _ = r.monte_carlo_estimate()
                ax.errorbar([r.sigma * 1000], [mean], yerr=[[1.96 * se], [1.96 * se]], fmt="s", mfc="none",
                            color=color, capsize=3)
    ax.set_yscale("log")
    ax.set_xlabel(r"terrain $\sigma$ [mm]")
    ax.set_ylabel("mean first-passage time [steps]")
    legend(ax, loc="center left", bbox_to_anchor=(1.02, 0.5))
    return ax
