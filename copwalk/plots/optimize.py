"""Figures of a stored gait design (`copwalk optimize`): convergence, stick diagrams and torques and CoP
before and after. Drawn from the file alone (the stored path coefficients and cyclic steps)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from copwalk.plots.registry import figure_kind

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

_LABELS = ("before", "after")


@figure_kind("convergence", reads=("optimize",), help="objective and largest constraint violation per iteration, each start")
def plot_convergence(result, ax: "Axes | None" = None):
    """The scaled objective of every start against the iteration (solid) and its largest constraint
    violation (dotted, right axis, log). Returns the axes."""
    from copwalk.plots.style import axes_or_new, style

    with style():
        ax = axes_or_new(ax)
        right = ax.twinx()
        for i, h in enumerate(result.histories):
            it = np.arange(len(h["objective"]))
            (line,) = ax.plot(it, h["objective"], label=f"start {i}" + ("" if h["feasible"] else " (infeasible)"))
            worst = np.max(np.array(list(h["violation"].values())), axis=0)
            right.semilogy(it, np.maximum(worst, 1e-16), ls=":", color=line.get_color())
        ax.set_xlabel("SLSQP iteration")
        ax.set_ylabel(f"objective ({result.objective}, scaled to 1 at the start)")
        right.set_ylabel("largest scaled violation (dotted)")
        ax.legend(fontsize=8)
    return ax


def _biped(result):
    from copwalk.plots.common import _config_from_yaml
    from copwalk.problem.model import Biped, pack_robot

    return Biped(pack_robot(_config_from_yaml(result.config_yaml).robot))


@figure_kind("stick-compare", reads=("optimize",), help="stick diagrams of the path before and after the optimisation (Fig. 4 style)")
def plot_stick_compare(result, ax=None):
    """Two panels, the reference path before and after, as stick figures at s = 0, 0.1, ..., 1."""
    import matplotlib.pyplot as plt

    from copwalk.plots.stick import draw_stick
    from copwalk.plots.style import GROUND_COLOR, style

    biped = _biped(result)
    names = [n for n in _LABELS if n in result.gaits]
    with style():
        fig, axes = plt.subplots(1, len(names), figsize=(5.0 * len(names), 4.0), layout="constrained", squeeze=False)
        for a, name in zip(axes[0], names):
            coeffs = result.gaits[name]["coeffs"]
            for i, s in enumerate(np.linspace(0.0, 1.0, 11)):
                q = (s ** np.arange(coeffs.shape[1])) @ coeffs.T
                draw_stick(a, biped, q, alpha=1.0 if i in (0, 10) else 0.4)
            a.axhline(-biped.foot[0], color=GROUND_COLOR, lw=1.0)
            a.set_aspect("equal", adjustable="datalim")
            summary = result.gaits[name]["summary"]
            a.set_title(f"{name}: J = {summary['J']:.4g}, {summary['mean_speed']:.3g} m/s")
            a.set_xlabel("x (m)")
        axes[0][0].set_ylabel("z (m)")
    return axes[0][0]


@figure_kind("torque-compare", reads=("optimize",), help="joint torques and CoP along the cyclic step, before and after")
def plot_torque_compare(result, ax=None):
    """Left: Gamma_1..5 against s before (dashed) and after (solid); right: l^d(s) before and after."""
    import matplotlib.pyplot as plt

    from copwalk.plots.style import style

    with style():
        fig, (left, right) = plt.subplots(1, 2, figsize=(10.0, 4.0), layout="constrained")
        for name, ls in (("before", "--"), ("after", "-")):
            if name not in result.gaits:
                continue
            g = result.gaits[name]
            for j in range(g["torque"].shape[1]):
                left.plot(g["s"], g["torque"][:, j], ls=ls, color=f"C{j}", label=f"$\\Gamma_{j + 1}$" if ls == "-" else None)
            right.plot(g["s"], g["cop"], ls=ls, color="k", label=name)
        left.set_xlabel("s")
        left.set_ylabel("torque (N m); dashed: before")
        left.legend(fontsize=8, ncol=5)
        right.set_xlabel("s")
        right.set_ylabel("$l^d(s)$ (m)")
        right.legend(fontsize=8)
    return left
