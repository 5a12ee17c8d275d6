"""Figures of a full-order walking simulation (:class:`copwalk.analysis.simulate.Simulation`): Figs. 7, 11-13.

Every function takes the simulation (as read back by :func:`copwalk.storage.read_result`), draws on
``ax`` (a new figure when None) and returns the axes; only the stored time series are used (the
tracking errors also evaluate the reference polynomial q^d(s) of the stored configuration).

The trunk's absolute angle is b_2 = q5 - q1 - q2 + pi (from the upward vertical, forward positive;
:func:`copwalk.core.biped.link_angles`); with the legs relabelled at each impact it is continuous
across impacts while its velocity jumps.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np


from copwalk.plots.common import (
    COP_LABEL,
    ERROR_LABEL,
    FRICTION_LABEL,
    RZ_LABEL,
    S_LABEL,
    SDOT_LABEL,
    TIME_LABEL,
    TORQUE_LABEL,
    TRUNK_ANGLE_LABEL,
    TRUNK_RATE_LABEL,
    foot_limits,
    law_label,
    result_config,
)
from copwalk.plots.registry import figure_kind
from copwalk.plots.style import (
    BELOW,
    CYCLE_COLOR,
    LIMIT_COLOR,
    LIMIT_STYLE,
    PANELS_3,
    SINGLE,
    WIDE,
    axes_or_new,
    family_cmap,
    legend,
    styled,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from copwalk.analysis.simulate import Simulation

TORQUE_LIMIT = 150.0  # N m, the actuators' limit (paper Sect. 5.1)
# joint names in the order of q (docs/model.md)
JOINTS = ("$q_1$ stance knee", "$q_2$ stance hip", "$q_3$ swing knee", "$q_4$ swing hip", "$q_5$ stance ankle")


def trunk_angle(sim: "Simulation") -> tuple[np.ndarray, np.ndarray]:
    """(angle, velocity) of the trunk in rad and rad/s: b_2 = q5 - q1 - q2 + pi and its rate."""
    q, dq = np.asarray(sim.q), np.asarray(sim.dq)
    return q[:, 4] - q[:, 0] - q[:, 1] + math.pi, dq[:, 4] - dq[:, 0] - dq[:, 1]


def _steps(sim):
    """[(step number, row slice)] in order; an impact's two rows go to their own steps."""
    step = np.asarray(sim.step)
    if step.size == 0:
        return []
    cut = np.flatnonzero(np.diff(step) != 0) + 1
    starts = np.concatenate([[0], cut])
    ends = np.concatenate([cut, [len(step)]])
    return [(int(step[a]), slice(int(a), int(b))) for a, b in zip(starts, ends)]


def _step_colors(sim):
    import matplotlib as mpl

    numbers = [k for k, _ in _steps(sim)]
    lo, hi = (min(numbers), max(numbers)) if numbers else (1, 1)
    norm = mpl.colors.Normalize(vmin=lo, vmax=max(hi, lo + 1))
    return norm, family_cmap()


def _step_colorbar(ax, norm, cmap):
    import matplotlib as mpl

    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = ax.figure.colorbar(sm, ax=ax, pad=0.02, fraction=0.05)
    cb.set_label("step number (–)")
    cb.locator = mpl.ticker.MaxNLocator(integer=True)
    cb.update_ticks()
    return cb


def _outcome_note(sim) -> str:
    n = int(sim.steps_completed)
    text = f"{n} step{'s' if n != 1 else ''}"
    if sim.outcome.label != "completed":
        text += f", then {sim.outcome.message}"
    return text


def _title(sim, what: str) -> str:
    head = law_label(sim)
    if _has_model_error(sim):
        head += ", model error"
    return f"{what} — {head}"


def _has_model_error(sim) -> bool:
    try:
        pe = result_config(sim).plant_error
    except ValueError:
        return False
    return any(getattr(getattr(pe, k), a) != 0.0 for k in ("torso", "thigh", "shank") for a in ("mass", "inertia"))


def _empty(ax, sim=None):
    """Say why there is nothing to draw (no time series recorded, or the run never started)."""
    import textwrap

    message = "no recorded time series"
    if sim is not None and sim.outcome.label != "completed":
        message += ": " + sim.outcome.message
    ax.text(0.5, 0.5, textwrap.fill(message, 34), transform=ax.transAxes, ha="center", va="center",
            color=LIMIT_COLOR, fontsize=8)


@figure_kind("walk", reads=("simulate",),
             help="three panels as in the paper: (a) trunk phase plane, (b) l(t), (c) sdot(t) (Figs. 7, 11-13)")
@styled
def plot_walk(sim: "Simulation", ax: "Sequence[Axes] | None" = None, *, sdot_versus: str = "t",
              suptitle: str | None = None) -> np.ndarray:
    """The paper's three panels: (a) trunk phase plane, (b) l(t), (c) sdot(t) or sdot(s).

    ``ax``: three axes, or None for a new figure. Returns the three axes.
    """
    axes = ax
    if axes is None:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 3, figsize=PANELS_3, layout="constrained",
                                 gridspec_kw={"width_ratios": [1.0, 1.25, 1.0 if sdot_versus == "s" else 1.25]})
        fig.suptitle(suptitle if suptitle is not None else _title(sim, f"walking simulation, {_outcome_note(sim)}"))
    axes = np.asarray(axes, dtype=object).ravel()
    plot_trunk_phase(sim, axes[0], title="(a) trunk phase plane")
    plot_cop_time(sim, axes[1], title="(b) CoP position $l(t)$")
    plot_sdot_time(sim, axes[2], versus=sdot_versus,
                   title=r"(c) $\dot s(t)$" if sdot_versus == "t" else r"(c) $\dot s(s)$")
    return axes


@figure_kind("trunk", reads=("simulate",),
             help="trunk absolute angle against its velocity (Figs. 7a, 11a, 12a, 13a)")
@styled
def plot_trunk_phase(sim: "Simulation", ax: "Axes | None" = None, *, colorbar: bool = True,
                     title: str | None = None) -> "Axes":
    """Figs. 7a, 11a, 12a, 13a: the trunk's absolute velocity against its absolute angle.

    Each step is coloured by its number (early steps dark, the limit cycle bright); the velocity jumps
    at the impacts are thin dotted lines (the angle does not change). Returns the axes.
    """
    ax = axes_or_new(ax, SINGLE)
    if len(sim.t) == 0:
        _empty(ax, sim)
    else:
        angle, rate = (np.degrees(v) for v in trunk_angle(sim))
        norm, cmap = _step_colors(sim)
        pieces = _steps(sim)
        for k, sl in pieces:
            ax.plot(angle[sl], rate[sl], color=cmap(norm(k)), lw=1.1)
        for (_, a), (_, b) in zip(pieces[:-1], pieces[1:]):
            i, j = a.stop - 1, b.start
            ax.plot([angle[i], angle[j]], [rate[i], rate[j]], color=LIMIT_COLOR, lw=0.6, ls=":")
        ax.plot(angle[0], rate[0], "o", color=CYCLE_COLOR, markersize=5, label="start")
        ax.annotate("start", (angle[0], rate[0]), xytext=(6, 4), textcoords="offset points", fontsize=8)
        if colorbar:
            _step_colorbar(ax, norm, cmap)
    ax.set_xlabel(TRUNK_ANGLE_LABEL)
    ax.set_ylabel(TRUNK_RATE_LABEL)
    ax.set_title(title if title is not None else _title(sim, "trunk phase plane"))
    return ax


@figure_kind("cop-time", reads=("simulate",), help="CoP l(t) with the foot limits (Figs. 7b, 11b, 12b, 13b)")
@styled
def plot_cop_time(sim: "Simulation", ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """Figs. 7b, 11b, 12b, 13b: the plant's horizontal CoP position l(t) with the foot limits.

    Impacts are thin vertical lines. Returns the axes.
    """
    ax = axes_or_new(ax, WIDE)
    heel, toe = foot_limits(sim)
    if len(sim.t) == 0:
        _empty(ax, sim)
    else:
        ax.plot(sim.t, sim.cop, color="#0072B2", lw=1.1)
    _impact_lines(ax, sim)
    for value, name in ((heel, r"heel $-l_{min}$"), (toe, r"toe $l_{max}$")):
        ax.axhline(value, color=LIMIT_COLOR, ls=LIMIT_STYLE, lw=1.0)
        ax.annotate(f"{name} = {value:g} m", (1.0, value), xycoords=("axes fraction", "data"),
                    xytext=(-4, 3 if value > 0 else -11), textcoords="offset points", ha="right",
                    fontsize=8, color=LIMIT_COLOR)
    span = max(toe - heel, 0.01)  # a point foot (heel = toe = 0) still gets a visible band
    ax.set_ylim(heel - 0.1 * span, toe + 0.1 * span)
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(COP_LABEL)
    ax.set_title(title if title is not None else _title(sim, "CoP position"))
    return ax


def _impact_lines(ax, sim):
    t_imp = np.asarray(sim.steps.t_impact, float)
    for t in t_imp[np.isfinite(t_imp)]:
        ax.axvline(t, color=LIMIT_COLOR, lw=0.4, alpha=0.4, zorder=0)


@figure_kind("sdot", reads=("simulate",), help="sdot(t) with the impacts (Figs. 7c, 11c, 12c, 13c)")
@styled
def plot_sdot_time(sim: "Simulation", ax: "Axes | None" = None, *, versus: str = "t",
                   colorbar: bool = True, title: str | None = None) -> "Axes":
    """Figs. 7c, 11c-13c: sdot against time (``versus="t"``) or against s (``versus="s"``).

    Against t the reduced model's cyclic sdot_c(1) (the fixed point of the return map) is a dotted
    line: the values just before the impacts converge to it. Against s each step is coloured by its
    number, and sdot_c(1) and sdot_c(1)/alpha are marked at s = 1 and s = 0. Returns the axes.
    """
    if versus not in ("t", "s"):
        raise ValueError(f"versus must be 't' or 's', got {versus!r}")
    ax = axes_or_new(ax, WIDE if versus == "t" else SINGLE)
    cyc = float(sim.cycle_sdot_end)
    ax.set_xlabel(TIME_LABEL if versus == "t" else S_LABEL)
    if len(sim.t) == 0:
        _empty(ax, sim)
    elif versus == "t":
        ax.plot(sim.t, sim.ds, color="#0072B2", lw=1.1, label=r"$\dot s(t)$")
        _impact_lines(ax, sim)
        if math.isfinite(cyc):
            ax.axhline(cyc, color=CYCLE_COLOR, ls=":", lw=1.0,
                       label=rf"cyclic $\dot s_c(1)$ = {cyc:.3g} 1/s (reduced model)")
        ax.set_xlabel(TIME_LABEL)
        legend(ax, **{**BELOW, "ncol": 2, "bbox_to_anchor": (0.5, -0.17)})
    else:
        norm, cmap = _step_colors(sim)
        for k, sl in _steps(sim):
            ax.plot(np.asarray(sim.s)[sl], np.asarray(sim.ds)[sl], color=cmap(norm(k)), lw=1.1)
        if math.isfinite(cyc):
            ax.plot([1.0, 0.0], [cyc, cyc / float(sim.alpha)], ls="none", marker="D", color=CYCLE_COLOR,
                    markersize=5, clip_on=False, zorder=5,
                    label=r"cyclic $\dot s_c(1)$ and $\dot s_c(1)/\alpha$")
        if colorbar:
            _step_colorbar(ax, norm, cmap)
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel(S_LABEL)
        legend(ax, handles=ax.get_legend_handles_labels()[0], loc="upper left", fontsize=8)
    ax.set_ylabel(SDOT_LABEL)
    ax.set_title(title if title is not None else _title(sim, r"$\dot s$"))
    return ax


def tracking_errors(sim: "Simulation") -> np.ndarray:
    """(n, 5) q^d(s) - q in rad along the run (eq. 17), q^d from the stored configuration."""
    from copwalk.plots.common import result_problem

    ref = result_problem(sim).reference
    if len(sim.t) == 0:
        return np.zeros((0, 5))
    return ref.q(np.asarray(sim.s)) - np.asarray(sim.q)


@figure_kind("tracking", reads=("simulate",), help="joint tracking errors q^d(s) - q against time")
@styled
def plot_tracking_errors(sim: "Simulation", ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """The joint tracking errors e_q = q^d(s) - q (eq. 17) of the five joints against time, in deg.

    Returns the axes.
    """
    ax = axes_or_new(ax, WIDE)
    err = np.degrees(tracking_errors(sim))
    if len(err) == 0:
        _empty(ax, sim)
    for i in range(err.shape[1]):
        ax.plot(sim.t, err[:, i], lw=1.0, label=JOINTS[i])
    _impact_lines(ax, sim)
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(ERROR_LABEL)
    ax.set_title(title if title is not None else _title(sim, "joint tracking errors"))
    legend(ax, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)
    return ax


@figure_kind("torque", reads=("simulate",), help="joint torques against the 150 N m actuator limit")
@styled
def plot_torques(sim: "Simulation", ax: "Axes | None" = None, *, limit: float = TORQUE_LIMIT,
                 title: str | None = None) -> "Axes":
    """The five joint torques Gamma (eq. 23) against time with the +-``limit`` actuator bounds.

    Returns the axes.
    """
    ax = axes_or_new(ax, WIDE)
    tq = np.asarray(sim.torque)
    if len(tq) == 0:
        _empty(ax, sim)
    for i in range(tq.shape[1] if tq.ndim == 2 else 0):
        ax.plot(sim.t, tq[:, i], lw=1.0, label=JOINTS[i].replace("$q_", r"$\Gamma_"))
    for sign in (-1.0, 1.0):
        ax.axhline(sign * limit, color="#B22222", ls=LIMIT_STYLE, lw=1.0,
                   label=rf"actuator limit $\pm${limit:g} N m" if sign > 0 else None)
    peak = float(np.nanmax(np.abs(tq))) if tq.size else 0.0
    top = max(limit, peak) * 1.1
    ax.set_ylim(-top, top)
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(TORQUE_LABEL)
    ax.set_title(title if title is not None else _title(sim, f"joint torques, max |Γ| = {peak:.0f} N m"))
    legend(ax, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)
    return ax


@figure_kind("reaction", reads=("simulate",), help="normal reaction R_z and friction ratio |R_x/R_z| against time")
@styled
def plot_reactions(sim: "Simulation", ax: "Sequence[Axes] | None" = None, *,
                   title: str | None = None) -> np.ndarray:
    """The normal reaction R_z and the friction ratio |R_x/R_z| (the friction coefficient needed).

    ``ax``: two axes (R_z, then the ratio), or None for a new figure of two stacked panels.
    Returns the two axes.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(2, 1, figsize=(7.0, 4.8), sharex=True, layout="constrained")
    else:
        axes = np.asarray(ax, dtype=object).ravel()
        if axes.size != 2:
            raise ValueError("plot_reactions needs two axes (R_z, friction ratio)")
    rx, rz = np.asarray(sim.reaction).T if len(sim.t) else (np.zeros(0), np.zeros(0))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.abs(rx / rz)
    axes[0].plot(sim.t, rz, color="#0072B2", lw=1.0, label="$R_z$")
    axes[0].axhline(0.0, color="#B22222", ls=LIMIT_STYLE, lw=1.0, label="take-off: $R_z$ = 0")
    axes[0].set_ylabel(RZ_LABEL)
    axes[0].set_title(title if title is not None else _title(sim, "ground reaction"))
    legend(axes[0], loc="lower right", fontsize=8)
    axes[1].plot(sim.t, ratio, color="#D55E00", lw=1.0)
    if ratio.size and np.isfinite(ratio).any():
        axes[1].set_ylim(0.0, min(float(np.nanmax(ratio[np.isfinite(ratio)])) * 1.1 + 1e-3, 2.0))
    axes[1].set_ylabel(FRICTION_LABEL)
    axes[1].set_xlabel(TIME_LABEL)
    for a in axes:
        _impact_lines(a, sim)
    return axes
