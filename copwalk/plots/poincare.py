"""Figures of a Poincaré analysis (:class:`copwalk.analysis.poincare.PoincareResult`): paper Figs. 5, 6, 8, 9, 10.

Every function takes the result (read back by :func:`copwalk.storage.read_result`), draws on ``ax``
(a new figure when None) and returns the axes; nothing is recomputed.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np

from copwalk.plots.common import (
    COP_LABEL,
    S_LABEL,
    SDOT_LABEL,
    finite_rows,
    foot_limits,
    law_label,
    lazy_module,
    toe_roll_start,
)
from copwalk.plots.registry import figure_kind
from copwalk.plots.style import (
    CYCLE_COLOR,
    CYCLE_WIDTH,
    BELOW,
    IDENTITY_COLOR,
    INADMISSIBLE_COLOR,
    LIMIT_COLOR,
    LIMIT_STYLE,
    OUTSIDE_RIGHT,
    REGION_ALPHA,
    REGION_COLOR,
    SERIES_STYLES,
    SINGLE,
    SINGLE_LEGEND,
    axes_or_new,
    family_cmap,
    legend,
    outcome_style,
    styled,
)

zd = lazy_module("copwalk.core.zero_dynamics")  # the curves' columns RC_*, imported when first drawn

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from copwalk.analysis.poincare import PoincareResult

REGION_LABEL = "admissible: CoP on the foot, $R_z>0$"
INADMISSIBLE_LABEL = "inadmissible: $R_z \\leq 0$ or CoP off the foot"


def _end_marker(ax, curve, color):
    """An x where a failing curve stops."""
    ax.plot(curve[-1, zd.RC_S], curve[-1, zd.RC_SDOT], "x", color=color, markersize=6, mew=1.5)


@styled
def plot_region(result: "PoincareResult", ax: "Axes | None" = None, *, outline: bool = True) -> "Axes":
    """Shade the region of the (s, sdot) plane where the CoP can stay on the foot with R_z > 0.

    Law 1: with the CoP at l^d(s); law 2: for some l in ]-l_min, l_max[ (``result.region``).
    Returns the axes. Draws nothing if the result has no region mask.
    """
    ax = axes_or_new(ax, SINGLE)
    mask = np.asarray(result.region, bool)
    if mask.size == 0:
        return ax
    s, sdot = np.asarray(result.region_s), np.asarray(result.region_sdot)
    z = mask.T.astype(float)  # (n_sdot, n_s)
    ax.contourf(s, sdot, z, levels=[-0.5, 0.5, 1.5], colors=[INADMISSIBLE_COLOR, REGION_COLOR],
                alpha=REGION_ALPHA, zorder=0)
    if outline and 0 < mask.sum() < mask.size:
        ax.contour(s, sdot, z, levels=[0.5], colors=[REGION_COLOR], linewidths=1.0, alpha=0.9, zorder=0.5)
    return ax


def region_handle(label: str = REGION_LABEL):
    """A legend proxy for the shaded admissible region."""
    from matplotlib.patches import Patch

    return Patch(facecolor=REGION_COLOR, alpha=REGION_ALPHA * 2, edgecolor=REGION_COLOR, label=label)


def inadmissible_handle(label: str = INADMISSIBLE_LABEL):
    """A legend proxy for the inadmissible part of the (s, sdot) plane."""
    from matplotlib.patches import Patch

    return Patch(facecolor=INADMISSIBLE_COLOR, alpha=REGION_ALPHA * 2, label=label)


@figure_kind("phase", reads=("poincare",),
             help="phase plane sdot(s) of the stored family, cycle bold, admissible region shaded (Figs. 5, 8)")
@styled
def plot_phase_plane(result: "PoincareResult", ax: "Axes | None" = None, *, region: bool = True,
                     show_legend: bool = True, title: str | None = None) -> "Axes":
    """Paper Figs. 5 and 8: sdot against s for the stored family of sdot(0), the cycle in bold.

    Curves are coloured and dashed by their outcome (completed, fell back, took off, ...); a failing
    curve ends with an x. With ``region`` the admissible region (:func:`plot_region`) is shaded behind.
    Returns the axes.
    """
    from matplotlib.lines import Line2D

    ax = axes_or_new(ax, SINGLE_LEGEND if show_legend else SINGLE)
    if region:
        plot_region(result, ax)
    seen = []
    for curve, code in zip(result.phase_curves, result.phase_outcomes):
        rows = finite_rows(curve)
        if len(rows) == 0:
            continue
        _, color, ls = outcome_style(code)
        ax.plot(rows[:, zd.RC_S], rows[:, zd.RC_SDOT], color=color, ls=ls, lw=1.1)
        if int(code) != 0:
            _end_marker(ax, rows, color)
        if int(code) not in seen:
            seen.append(int(code))
    cycle = finite_rows(result.cycle)
    if len(cycle):
        ax.plot(cycle[:, zd.RC_S], cycle[:, zd.RC_SDOT], color=CYCLE_COLOR, lw=CYCLE_WIDTH, zorder=5)
    handles = []
    if len(cycle):
        handles.append(Line2D([], [], color=CYCLE_COLOR, lw=CYCLE_WIDTH,
                              label=rf"cycle, $\dot s_c(1)$ = {result.fixed_point:.3g} 1/s"))
    for code in sorted(seen):
        name, color, ls = outcome_style(code)
        handles.append(Line2D([], [], color=color, ls=ls, lw=1.1, marker=None if code == 0 else "x",
                              label=name))
    if region and np.asarray(result.region).size:
        handles += [region_handle(), inadmissible_handle()]
    handles += _sub_phase(ax, result)
    ax.set_xlim(0.0, 1.0)
    top = _top_sdot(result)
    ax.set_ylim(0.0, top)
    ax.set_xlabel(S_LABEL)
    ax.set_ylabel(SDOT_LABEL)
    ax.set_title(title if title is not None else f"phase plane of the zero dynamics, {law_label(result)}")
    if show_legend and len(handles) > 1:
        legend(ax, handles=handles, **OUTSIDE_RIGHT)
    return ax


def _sub_phase(ax, result) -> list:
    """With a toe roll, the sub-phase boundary s_r marked (copwalk.plots.toe.mark_s_r); its legend handle."""
    s_r = toe_roll_start(result)
    if s_r is None:
        return []
    from copwalk.plots.toe import mark_s_r

    return [mark_s_r(ax, s_r)]


def _top_sdot(result) -> float:
    values = [np.nanmax(finite_rows(c)[:, zd.RC_SDOT]) for c in result.phase_curves if len(finite_rows(c))]
    top = max(values) if values else 1.0
    return 1.05 * top


def _map_label(result, name: str | None) -> str:
    head = name or law_label(result)
    basin = ""
    if math.isfinite(result.basin_min) and math.isfinite(result.basin_max):
        basin = f", basin [{result.basin_min:.3g}, {result.basin_max:.3g}] 1/s"
    if result.status == "cycle":
        return rf"{head}: $\dot s_c(1)$ = {result.fixed_point:.3g} 1/s, $\Delta$ = {result.slope:.2g}{basin}"
    return f"{head}: no fixed point{basin}"


@figure_kind("return-map", reads=("poincare",), combine=True,
             help="return map vs identity, fixed point and basin limits; all poincare files on one plot (Figs. 6, "
                  "10)")
@styled
def plot_return_map(results: "PoincareResult | Sequence[PoincareResult]", ax: "Axes | None" = None, *,
                    labels: Sequence[str] | None = None, title: str | None = None) -> "Axes":
    """Paper Figs. 6 and 10: sdot_{k+1}(1) = phi(sdot_k(1)) against the identity.

    ``results`` is one result or several (e.g. K_vs = 2 and 20), one line style each (solid, dotted,
    dashed, ...). The fixed point is a filled circle, the basin limits (the smallest and largest
    sdot_k(1) whose next step completes) are vertical lines with triangles on the map's ends.
    ``labels`` replace the default legend names ("law 2, K_vs = 20"). Returns the axes.
    """
    from matplotlib.lines import Line2D

    if not isinstance(results, (list, tuple)):
        results = [results]
    ax = axes_or_new(ax, (5.0, 6.2))
    colors = [c["color"] for c in _color_cycle()]
    hi = 0.0
    basin_drawn = False
    for i, res in enumerate(results):
        color = colors[i % len(colors)] if len(results) > 1 else "#0072B2"
        ls = SERIES_STYLES[i % len(SERIES_STYLES)]
        x, y = np.asarray(res.map_x, float), np.asarray(res.map_y, float)
        ok = np.isfinite(y)
        name = labels[i] if labels is not None else None
        ax.plot(x[ok], y[ok], color=color, ls=ls, lw=1.8 if ls == ":" else 1.5, label=_map_label(res, name))
        if ok.any():
            hi = max(hi, float(np.nanmax(x[ok])), float(np.nanmax(y[ok])))
        if math.isfinite(res.basin_min) and math.isfinite(res.basin_max):
            for edge in (res.basin_min, res.basin_max):
                ax.axvline(edge, color=color, ls=(0, (1, 3)), lw=1.0, alpha=0.8)
            ends = np.flatnonzero(ok)
            if len(ends):
                ax.plot(x[ends[[0, -1]]], y[ends[[0, -1]]], ls="none", marker="v", color=color, markersize=6)
            basin_drawn = True
        if res.status == "cycle":
            ax.plot([res.fixed_point], [res.fixed_point], "o", color=color, markersize=7, mec="black",
                    mew=0.8, zorder=6)
            if i == 0 or not np.isclose(res.fixed_point, results[0].fixed_point, rtol=1e-3):
                ax.annotate(rf"$\dot s_c(1)$ = {res.fixed_point:.3g} 1/s", (res.fixed_point, res.fixed_point),
                            xytext=(-10, 12), textcoords="offset points", ha="right", fontsize=8.5)
    hi = 1.08 * hi if hi > 0 else 1.0
    ax.plot([0.0, hi], [0.0, hi], color=IDENTITY_COLOR, ls="--", lw=1.0, label="identity")
    handles, _ = ax.get_legend_handles_labels()
    extra = [Line2D([], [], ls="none", marker="o", color="#7F7F7F", mec="black", label="fixed point")]
    if basin_drawn:
        extra.append(Line2D([], [], color="#7F7F7F", ls=(0, (1, 3)), marker="v", label="basin limits"))
    ax.set_xlim(0.0, hi)
    ax.set_ylim(0.0, hi)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(r"$\dot s_k(1)$ (1/s)")
    ax.set_ylabel(r"$\dot s_{k+1}(1)=\varphi(\dot s_k(1))$ (1/s)")
    ax.set_title(title if title is not None else "Poincaré return map")
    legend(ax, handles=handles + extra, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1, fontsize=8)
    return ax


def _color_cycle():
    import matplotlib as mpl

    return list(mpl.rcParams["axes.prop_cycle"])


@figure_kind("cop", reads=("poincare",), default=lambda item: int(item.result.law) == 2,
             help="CoP l(s) along each curve with the foot limits (Fig. 9, law 2)")
@styled
def plot_cop_family(result: "PoincareResult", ax: "Axes | None" = None, *, colorbar: bool = True,
                    title: str | None = None) -> "Axes":
    """Paper Fig. 9: the CoP l(s) along each stored curve, coloured by sdot(0), with the foot limits.

    The cycle is drawn bold; failing curves keep their outcome's line style and end with an x.
    Returns the axes.
    """
    import matplotlib as mpl
    from matplotlib.lines import Line2D

    ax = axes_or_new(ax, (5.4, 4.2))
    sdot0 = np.asarray(result.phase_sdot0, float)
    norm = mpl.colors.Normalize(vmin=float(sdot0.min()), vmax=float(sdot0.max())) if len(sdot0) else None
    cmap = family_cmap()
    seen = set()
    for v, curve, code in zip(sdot0, result.phase_curves, result.phase_outcomes):
        rows = finite_rows(curve)
        if len(rows) == 0:
            continue
        color = cmap(norm(v)) if norm is not None else "C0"
        ls = outcome_style(code)[2]
        ax.plot(rows[:, zd.RC_S], rows[:, zd.RC_COP], color=color, ls=ls, lw=1.1)
        if int(code) != 0:
            ax.plot(rows[-1, zd.RC_S], rows[-1, zd.RC_COP], "x", color=color, markersize=6, mew=1.5)
        seen.add(int(code))
    cycle = finite_rows(result.cycle)
    handles = []
    if len(cycle):
        (line,) = ax.plot(cycle[:, zd.RC_S], cycle[:, zd.RC_COP], color=CYCLE_COLOR, lw=CYCLE_WIDTH, zorder=5,
                          label="cycle")
        handles.append(line)
    heel, toe = foot_limits(result)
    for value, name in ((heel, r"heel $-l_{min}$"), (toe, r"toe $l_{max}$")):
        ax.axhline(value, color=LIMIT_COLOR, ls=LIMIT_STYLE, lw=1.0)
        ax.annotate(f"{name} = {value:g} m", (1.0, value), xytext=(-4, 3 if value > 0 else -11),
                    textcoords="offset points", ha="right", fontsize=8, color=LIMIT_COLOR)
    for code in sorted(seen):
        name, _, ls = outcome_style(code)
        handles.append(Line2D([], [], color="#404040", ls=ls, lw=1.1, marker=None if code == 0 else "x",
                              label=name))
    if norm is not None and colorbar:
        sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
        cb = ax.figure.colorbar(sm, ax=ax, pad=0.02)
        cb.set_label(r"initial $\dot s(0)$ (1/s)")
    handles += _sub_phase(ax, result)
    span = max(toe - heel, 0.01)  # a point foot (heel = toe = 0) still gets a visible band
    ax.set_ylim(heel - 0.12 * span, toe + 0.12 * span)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel(S_LABEL)
    ax.set_ylabel(COP_LABEL)
    ax.set_title(title if title is not None else f"CoP along the step, {law_label(result)}")
    if len(handles) > 1:
        legend(ax, handles=handles, **BELOW)
    return ax


@figure_kind("region", reads=("poincare",),
             help="admissible region of the (s, sdot) plane (CoP on the foot, R_z > 0) with the cycle")
@styled
def plot_admissible_region(result: "PoincareResult", ax: "Axes | None" = None, *,
                           title: str | None = None) -> "Axes":
    """The admissible region of the (s, sdot) plane alone, with the cycle on top. Returns the axes."""
    ax = axes_or_new(ax, SINGLE_LEGEND)
    plot_region(result, ax)
    handles = [region_handle(), inadmissible_handle()]
    cycle = finite_rows(result.cycle)
    if len(cycle):
        (line,) = ax.plot(cycle[:, zd.RC_S], cycle[:, zd.RC_SDOT], color=CYCLE_COLOR, lw=CYCLE_WIDTH, label="cycle")
        handles.append(line)
    if np.asarray(result.region).size:
        ax.set_ylim(0.0, float(np.max(result.region_sdot)))
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel(S_LABEL)
    ax.set_ylabel(SDOT_LABEL)
    what = "CoP at $l^d(s)$" if int(result.law) == 1 else "some CoP on the foot"
    ax.set_title(title if title is not None else f"admissible region ({what}), {law_label(result)}")
    legend(ax, handles=handles, **OUTSIDE_RIGHT)
    return ax
