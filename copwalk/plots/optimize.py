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
    """The solver's objective of every start against the iteration (solid; its scaling is the
    objective's, copwalk.optimize.design.OBJECTIVE_SCALED) and its largest constraint violation
    (dotted, right axis, log) with the feasibility threshold FEAS_TOL. Returns the axes."""
    from copwalk.optimize.design import OBJECTIVE_SCALED
    from copwalk.optimize.solve import FEAS_TOL
    from copwalk.plots.style import LIMIT_COLOR, LIMIT_STYLE, axes_or_new, style

    with style():
        ax = axes_or_new(ax)
        right = ax.twinx()
        for i, h in enumerate(result.histories):
            it = np.arange(len(h["objective"]))
            (line,) = ax.plot(it, h["objective"], label=f"start {i}" + ("" if h["feasible"] else " (infeasible)"))
            worst = np.max(np.array(list(h["violation"].values())), axis=0)
            right.semilogy(it, np.maximum(worst, 1e-16), ls=":", color=line.get_color())
        right.axhline(FEAS_TOL, color=LIMIT_COLOR, ls=LIMIT_STYLE, lw=1.0)
        right.annotate(f"feasible below {FEAS_TOL:g}", (1.0, FEAS_TOL), xycoords=("axes fraction", "data"),
                       xytext=(-4, 3), textcoords="offset points", ha="right", fontsize=8, color=LIMIT_COLOR)
        ax.set_xlabel("SLSQP iteration")
        ax.set_ylabel(f"objective {result.objective}: {OBJECTIVE_SCALED.get(result.objective, 'as the solver sees it')}")
        right.set_ylabel("largest scaled violation (dotted)")
        ax.legend(fontsize=8)
    return ax


def _config(result):
    from copwalk.plots.common import _config_from_yaml

    return _config_from_yaml(result.config_yaml)


def _speed(v) -> str:
    """A mean speed to 0.1 mm/s: the speed constraint's tolerance is 5 mm/s."""
    return f"{float(v):.4f} m/s"


def _swing_ankle(biped, coeffs, s):
    """(x, z) of the swing ankle along q^d(s), and the line from take-off to landing under it, from
    which the clearance constraint measures optimize.clearance x sin(pi s) (copwalk.optimize.design)."""
    q = (s[:, None] ** np.arange(coeffs.shape[1])) @ coeffs.T
    ankle = np.array([biped.joint_positions(qi)[5] for qi in q])
    landing = biped.swing_foot_height(q[-1])  # the swing sole's height above the ground is its ankle's z
    return ankle, (2.0 * s - 1.0) * landing


@figure_kind("stick-compare", reads=("optimize",), help="stick diagrams of the path before and after the optimisation (Fig. 4 style)")
def plot_stick_compare(result, ax=None):
    """Two panels with shared axes, the reference path before and after, as stick figures at s = 0,
    0.1, ..., 1, with the swing ankle's path and the clearance it must keep (optimize.clearance x
    sin(pi s) above the line from take-off to landing)."""
    import matplotlib.pyplot as plt

    from copwalk.plots.stick import draw_stick
    from copwalk.plots.style import ANNOTATION_COLOR, GROUND_COLOR, LIMIT_COLOR, LIMIT_STYLE, SWING_COLOR, style
    from copwalk.problem.model import Biped, pack_robot

    cfg = _config(result)
    biped = Biped(pack_robot(cfg.robot))
    names = [n for n in _LABELS if n in result.gaits]
    s = np.linspace(0.0, 1.0, 201)
    with style():
        fig, axes = plt.subplots(1, len(names), figsize=(3.6 * len(names), 4.6), layout="constrained", squeeze=False,
                                 sharex=True, sharey=True)
        for a, name in zip(axes[0], names):
            coeffs = result.gaits[name]["coeffs"]
            for i, si in enumerate(np.linspace(0.0, 1.0, 11)):
                q = (si ** np.arange(coeffs.shape[1])) @ coeffs.T
                draw_stick(a, biped, q, alpha=1.0 if i in (0, 10) else 0.4)
            ankle, line = _swing_ankle(biped, coeffs, s)
            a.plot(ankle[:, 0], ankle[:, 1], color=SWING_COLOR, lw=1.2, label="swing ankle")
            a.plot(ankle[:, 0], line + cfg.optimize.clearance * np.sin(np.pi * s), color=LIMIT_COLOR, ls=LIMIT_STYLE,
                   lw=1.0, label=f"clearance {cfg.optimize.clearance:g} m x sin($\\pi s$)")
            a.plot(ankle[:, 0], line, color=ANNOTATION_COLOR, ls=":", lw=0.8)
            a.axhline(-biped.foot[0], color=GROUND_COLOR, lw=1.0)
            a.set_aspect("equal", adjustable="box")  # shared axes: the same scale before and after
            summary = result.gaits[name]["summary"]
            a.set_title(f"{name}: J = {summary['J']:.6g}, {_speed(summary['mean_speed'])}")
            a.set_xlabel("x (m)")
        axes[0][0].set_ylabel("z (m)")
        fig.legend(*axes[0][0].get_legend_handles_labels(), fontsize=8, loc="outside lower center", ncol=2)
    return axes[0][0]


@figure_kind("torque-compare", reads=("optimize",), help="joint torques and CoP along the cyclic step, before and after")
def plot_torque_compare(result, ax=None):
    """Left: Gamma_1..5 (named by joint) against s before (dashed) and after (solid); right: the CoP
    along the cyclic step (law 1: l^d(s); law 2: the CoP reached) with the heel and the toe."""
    import matplotlib.pyplot as plt

    from copwalk.optimize.design import JOINT_NAMES
    from copwalk.plots.style import LIMIT_COLOR, LIMIT_STYLE, style

    foot = _config(result).robot.foot
    with style():
        fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.2), layout="constrained")
        drawn = [n for n in _LABELS if n in result.gaits]
        for name, ls in (("before", "--"), ("after", "-")):
            if name not in result.gaits:
                continue
            g = result.gaits[name]
            for j in range(g["torque"].shape[1]):  # the joints named once, on the last gait drawn
                left.plot(g["s"], g["torque"][:, j], ls=ls, color=f"C{j}",
                          label=f"$\\Gamma_{j + 1}$ {JOINT_NAMES[j]}" if name == drawn[-1] else None)
            right.plot(g["s"], g["cop"], ls=ls, color="k",
                       label=f"{name}: {_speed(g['summary']['mean_speed'])}, J = {g['summary']['J']:.6g}")
        for value, label in ((-float(foot.heel), r"heel $-l_{min}$"), (float(foot.toe), r"toe $l_{max}$")):
            right.axhline(value, color=LIMIT_COLOR, ls=LIMIT_STYLE, lw=1.0)
            right.annotate(f"{label} = {value:g} m", (1.0, value), xycoords=("axes fraction", "data"),
                           xytext=(-4, 3 if value > 0 else -11), textcoords="offset points", ha="right", fontsize=8,
                           color=LIMIT_COLOR)
        left.set_xlabel("s")
        left.set_ylabel("torque (N m); dashed: before" if "after" in result.gaits else "torque (N m), before")
        left.legend(fontsize=7, ncol=3)
        right.set_xlabel("s")
        right.set_ylabel("CoP $l(s)$ (m) (law 1: $l^d(s)$; law 2: the CoP reached)")
        right.legend(fontsize=8)
    return left
