"""Figures of a parameter sweep (:class:`copwalk.sweep.SweepResult`): heat maps, outcome maps, multipliers.

Every function takes the sweep result (as read back by :func:`copwalk.storage.read_result`), draws on
``ax`` (a new figure when None) and returns the axes. Two product axes give maps (first axis along x);
one axis, or zipped axes, gives curves against the first axis; with more than two product axes the
others are held at their first value (said in the title).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np


from copwalk.config import unit_of
from copwalk.plots.registry import figure_kind
from copwalk.plots.style import LABEL_COLORS, SINGLE, axes_or_new, family_cmap, legend, styled

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from copwalk.sweep import SweepResult


def heatmap_fields(analysis: str) -> tuple[str, ...]:
    """The quantities of the heat maps of a sweep's cell type, in order of preference
    (:attr:`copwalk.sweep.CellType.heatmap`; none for a cell type this copwalk does not know)."""
    from copwalk.sweep import CELLS

    return CELLS[analysis].heatmap if analysis in CELLS else ()


_FIELD_NAMES = {
    "fixed_point": r"fixed point $\dot s_c(1)$",
    "slope": r"slope $\Delta$",
    "mean_speed": "mean speed",
    "sdot_final": r"last $\dot s_k(1)$",
    "cycle_sdot1": r"reduced $\dot s_c(1)$",
    "cycle_slope": r"reduced slope $\Delta$",
    "steps_to_converge": "steps to converge",
    "steps_completed": "steps completed",
    "basin_min": "basin min", "basin_max": "basin max",
}

_DISPLAY = (("^2", "²"), ("^3", "³"))


def key_unit(key: str) -> str:
    """The unit of a dotted config key for a label, from the config schema (``cop.end`` -> ``m``; a
    dimensionless number -> ``–``; a name or an unknown key -> ``''``)."""
    try:
        unit = unit_of(key)
    except KeyError:
        return ""
    for plain, shown in _DISPLAY:
        unit = unit.replace(plain, shown)
    return "–" if unit == "1" else unit


def axis_label(axis) -> str:
    unit = key_unit(axis.keys[0])
    return f"{axis.name} ({unit})" if unit else axis.name


def field_label(result, name: str) -> str:
    units = {f.name: f.units for f in result.fields}
    unit = units.get(name, "") or "–"
    return f"{_FIELD_NAMES.get(name, name.replace('_', ' '))} ({unit})"


def _axis_coords(axis) -> tuple[np.ndarray, list[str] | None]:
    """Numeric positions of an axis's values, and tick labels if they are not numbers."""
    num = axis.numeric()
    if num is not None:
        return num, None
    return np.arange(len(axis), dtype=float), [str(v) for v in axis.values]


def _geometric(x: np.ndarray) -> bool:
    """A positive, geometrically spaced axis (e.g. a ``logspace`` sweep axis): drawn on a log scale."""
    x = np.asarray(x, dtype=float)
    if len(x) < 3 or not np.all(x > 0):
        return False
    steps = np.diff(x)
    if np.allclose(steps, steps[0], rtol=1e-6):
        return False
    ratios = np.diff(np.log(x))
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6))


def _edges(x: np.ndarray) -> np.ndarray:
    if _geometric(x):
        return np.exp(_edges(np.log(x)))
    if len(x) == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5]) if x[0] == 0 else np.array([x[0] * 0.95, x[0] * 1.05])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[x[0] - (mid[0] - x[0])], mid, [x[-1] + (x[-1] - mid[-1])]])


def _layout(result) -> tuple[str, str]:
    """('map' | 'line', note on the axes held fixed)."""
    if result.combine == "product" and len(result.axes) >= 2:
        note = ""
        if len(result.axes) > 2:
            held = ", ".join(f"{a.name} = {a.values[0]}" for a in result.axes[2:])
            note = f" ({held})"
        return "map", note
    return "line", ""


def _values(result, name: str) -> np.ndarray:
    """The per-cell values of ``name`` shaped (n0, n1) for a map or (n0,) for a line."""
    arr = np.asarray(result.status if name == "status" else result.data[name])
    if arr.ndim > 1:  # per-step datasets: not drawn as maps
        raise ValueError(f"{name} is per step; heat maps need one value per cell")
    arr = arr.astype(float) if name != "status" else arr
    if name != "status" and arr.dtype.kind == "f":
        fill = {f.name: f.fill for f in result.fields}.get(name)
        if fill == -1:
            arr = np.where(arr == -1, np.nan, arr)
    kind, _ = _layout(result)
    if kind == "map":
        full = arr.reshape(result.shape)
        index = (slice(None), slice(None)) + (0,) * (len(result.shape) - 2)
        return full[index]
    if result.combine == "zip" or len(result.axes) <= 1:
        return arr.reshape(-1)
    return arr


def _set_axis(ax, axis, which: str):
    coords, ticks = _axis_coords(axis)
    if ticks is None and _geometric(coords):
        getattr(ax, f"set_{which}scale")("log")
    if ticks is None and len(coords) <= 10:  # a tick at each value of a short axis
        ticks = [f"{v:g}" for v in coords]
    if ticks is not None:
        getattr(ax, f"set_{which}ticks")(coords)
        getattr(ax, f"set_{which}ticklabels")(ticks)
    getattr(ax, f"set_{which}label")(axis_label(axis))


@styled
def plot_heatmap(result: "SweepResult", name: str, ax: "Axes | None" = None, *, annotate: bool | None = None,
                 title: str | None = None) -> "Axes":
    """One per-cell quantity (``name``, e.g. ``"fixed_point"``) over the sweep axes.

    Two product axes: a colour map (first axis along x), cells without a value left grey; values
    written in the cells when there are at most 100 (``annotate``). One axis: a curve. Returns the axes.
    """
    import matplotlib as mpl

    ax = axes_or_new(ax, SINGLE)
    kind, note = _layout(result)
    z = _values(result, name)
    if not result.axes:
        ax.text(0.5, 0.5, f"{name} = {z.ravel()[0]:.4g}", ha="center", va="center", transform=ax.transAxes)
        return ax
    if kind == "map":
        ax0, ax1 = result.axes[0], result.axes[1]
        x, _ = _axis_coords(ax0)
        y, _ = _axis_coords(ax1)
        masked = np.ma.masked_invalid(z.T)
        cmap = mpl.colormaps["viridis"].copy()
        mesh = ax.pcolormesh(_edges(x), _edges(y), masked, cmap=cmap, shading="flat")
        ax.set_facecolor("#E0E0E0")
        ax.grid(False)
        cb = ax.figure.colorbar(mesh, ax=ax, pad=0.02)
        cb.set_label(field_label(result, name))
        if annotate is None:
            annotate = z.size <= 100
        if annotate:
            finite = z[np.isfinite(z)]
            mid = 0.5 * (finite.min() + finite.max()) if finite.size else 0.0
            for i, xv in enumerate(x):
                for j, yv in enumerate(y):
                    v = z[i, j]
                    if math.isfinite(v):
                        ax.text(xv, yv, f"{v:.3g}", ha="center", va="center", fontsize=7,
                                color="white" if v < mid else "black")
        _set_axis(ax, ax0, "x")
        _set_axis(ax, ax1, "y")
        if np.isnan(z).any():
            ax.text(1.0, -0.16, "grey: no value (see the outcome map)", transform=ax.transAxes, ha="right",
                    va="top", fontsize=7, color="#606060")
    else:
        axis = result.axes[0]
        x, _ = _axis_coords(axis)
        ax.plot(x, z, marker="o", color="#0072B2")
        _set_axis(ax, axis, "x")
        ax.set_ylabel(field_label(result, name))
    base = _FIELD_NAMES.get(name, name.replace("_", " "))
    ax.set_title(title if title is not None else f"{base}{note}")
    return ax


def heat_fields(result: "SweepResult") -> tuple[str, ...]:
    """The quantities :func:`plot_heatmaps` draws for this sweep's analysis."""
    present = set(result.data)
    return tuple(n for n in heatmap_fields(result.analysis) if n in present)


@figure_kind("heatmap", reads=("sweep",), help="heat maps of fixed point, mean speed and slope over the sweep axes")
@styled
def plot_heatmaps(result: "SweepResult", ax: "Sequence[Axes] | None" = None, *,
                  fields: Sequence[str] | None = None) -> np.ndarray:
    """Heat maps (or curves) of the fixed point, mean speed and slope (per analysis: :func:`heatmap_fields`).

    ``ax``: one axes per field, or None for a new row of panels. Returns the axes.
    """
    axes = ax
    names = tuple(fields) if fields is not None else heat_fields(result)
    if not names:
        raise ValueError(f"the {result.analysis} sweep has none of the fields {heatmap_fields(result.analysis)}")
    if axes is None:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, len(names), figsize=(4.6 * len(names), 3.9), layout="constrained",
                                 squeeze=False)
        missing = [n for n in heatmap_fields(result.analysis) if n not in result.data] if fields is None else []
        note = f"; not in the file: {', '.join(missing)}" if missing else ""
        fig.suptitle(f"sweep {result.name} ({result.analysis}, {result.n_cells} cells){note}")
    axes = np.asarray(axes, dtype=object).ravel()
    for ax, name in zip(axes, names):
        plot_heatmap(result, name, ax)
    return axes


@figure_kind("outcomes", reads=("sweep",), help="categorical map of the outcome labels, one colour per outcome")
@styled
def plot_outcome_map(result: "SweepResult", ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """The outcome label of every cell (cycle, no_cycle, fell_back, ...), one colour per label, legend.

    Returns the axes.
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    ax = axes_or_new(ax, (6.6, 3.9))
    labels = list(result.label_array())
    kind, note = _layout(result)
    present = [lab for lab in [*result.labels, "pending"] if lab in set(labels)]
    index = {lab: i for i, lab in enumerate(present)}
    codes = np.array([index[lab] for lab in labels], dtype=float)
    colors = [LABEL_COLORS.get(lab, "#999999") for lab in present]
    cmap = ListedColormap(colors)
    norm = BoundaryNorm(np.arange(len(present) + 1) - 0.5, len(present))
    if kind == "map":
        z = codes.reshape(result.shape)[(slice(None), slice(None)) + (0,) * (len(result.shape) - 2)]
        x, _ = _axis_coords(result.axes[0])
        y, _ = _axis_coords(result.axes[1])
        ax.pcolormesh(_edges(x), _edges(y), z.T, cmap=cmap, norm=norm, shading="flat", edgecolors="white",
                      linewidth=0.3)
        _set_axis(ax, result.axes[0], "x")
        _set_axis(ax, result.axes[1], "y")
        ax.grid(False)
    elif result.axes:
        x, _ = _axis_coords(result.axes[0])
        z = codes.reshape(-1) if codes.size == len(x) else codes[: len(x)]
        e = _edges(x)
        ax.pcolormesh(e, [0.0, 1.0], z[None, :], cmap=cmap, norm=norm, shading="flat", edgecolors="white",
                      linewidth=0.3)
        ax.set_yticks([])
        _set_axis(ax, result.axes[0], "x")
        ax.grid(False)
    handles = [Patch(facecolor=LABEL_COLORS.get(lab, "#999999"), edgecolor="#606060", linewidth=0.5,
                     label=f"{lab.replace('_', ' ')} ({labels.count(lab)})") for lab in present]
    legend(ax, handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8,
           title="outcome (cells)", title_fontsize=8)
    ax.set_title(title if title is not None else f"outcomes of sweep {result.name}{note}")
    return ax


def multipliers(result: "SweepResult") -> tuple[np.ndarray, str]:
    """(complex multipliers per cell, what they are): stored Floquet multipliers if the sweep has
    them, else the slope of the reduced return map (the multiplier of the 1-D Poincaré map)."""
    data = result.data
    for re_name, im_name in (("floquet_re", "floquet_im"), ("multiplier_re", "multiplier_im")):
        if re_name in data:
            im = data.get(im_name, np.zeros_like(data[re_name]))
            return np.asarray(data[re_name], float) + 1j * np.asarray(im, float), "Floquet multipliers"
    for name in ("floquet", "multipliers"):
        if name in data:
            return np.asarray(data[name]).astype(complex), "Floquet multipliers"
    for name in ("slope", "cycle_slope"):
        if name in data:
            return np.asarray(data[name], float).astype(complex), r"multiplier $\Delta$ of the return map"
    raise ValueError(f"the {result.analysis} sweep stores no multipliers (no floquet_* or slope field)")


def _floquet_of_poincare(result) -> np.ndarray:
    """The full-order Floquet multipliers a poincare result carries (``floquet``), empty if none."""
    mu = getattr(result, "floquet", None)
    if mu is None:
        return np.zeros(0, complex)
    mu = np.asarray(mu)
    if mu.dtype.names:  # a structured (re, im) array
        names = mu.dtype.names
        mu = mu[names[0]] + 1j * mu[names[1]]
    elif mu.ndim >= 1 and mu.shape[-1] == 2 and mu.dtype.kind == "f":
        mu = mu[..., 0] + 1j * mu[..., 1]
    return np.asarray(mu, complex).ravel()


@styled
def _plot_poincare_multipliers(result, ax, title):
    ax = axes_or_new(ax, (5.0, 4.6))
    th = np.linspace(0.0, 2.0 * math.pi, 361)
    ax.plot(np.cos(th), np.sin(th), color="#7F7F7F", lw=1.0, ls="--", label="unit circle")
    ax.axhline(0.0, color="#BBBBBB", lw=0.6)
    ax.axvline(0.0, color="#BBBBBB", lw=0.6)
    mu = _floquet_of_poincare(result)
    r = 1.15
    if mu.size:
        ax.plot(mu.real, mu.imag, "o", color="#0072B2", mec="black", mew=0.5, label="full-order Floquet multipliers")
        r = max(r, 1.1 * float(np.max(np.abs(mu))))
    if math.isfinite(float(result.slope)):
        # hollow and larger, so that the dominant multiplier (on top of it when they agree) stays visible
        ax.plot([result.slope], [0.0], "D", mfc="none", mec="#D55E00", ms=11, mew=1.5,
                label=rf"reduced map $\Delta$ = {result.slope:.3g}")
        r = max(r, 1.1 * abs(float(result.slope)))
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(r"Re $\mu$ (–)")
    ax.set_ylabel(r"Im $\mu$ (–)")
    ax.set_title(title if title is not None else "multipliers of the cycle (inside the circle: stable)")
    legend(ax, loc="upper left", fontsize=8)
    return ax


@figure_kind("floquet", reads=("sweep", "poincare"),
             default=lambda item: item.kind == "sweep" or len(getattr(item.result, "floquet", ())) > 0,
             help="Floquet multipliers in the unit circle (sweep cells; a poincare file's full-order multipliers "
                  "and Delta)")
@styled
def plot_floquet(result: "SweepResult", ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """Multipliers in the complex plane with the unit circle (inside: stable).

    A sweep: every cell's multipliers (stored Floquet multipliers, else the reduced return map's
    slope Delta), coloured by the first axis's value. A poincare result: its full-order Floquet
    multipliers (``floquet``, if stored) and Delta. Returns the axes.
    """
    import matplotlib as mpl

    if not hasattr(result, "data"):
        return _plot_poincare_multipliers(result, ax, title)
    ax = axes_or_new(ax, (5.6, 4.6))
    mu, what = multipliers(result)
    mu = mu.reshape(result.n_cells, -1)
    ok = np.isfinite(mu.real) & np.isfinite(mu.imag)
    th = np.linspace(0.0, 2.0 * math.pi, 361)
    ax.plot(np.cos(th), np.sin(th), color="#7F7F7F", lw=1.0, ls="--", label="unit circle")
    ax.axhline(0.0, color="#BBBBBB", lw=0.6)
    ax.axvline(0.0, color="#BBBBBB", lw=0.6)
    if result.axes:
        num = result.axes[0].numeric()
        c = (num[result.coords[:, 0]] if num is not None else result.coords[:, 0].astype(float))
    else:
        c = np.zeros(result.n_cells)
    cc = np.repeat(c[:, None], mu.shape[1], axis=1)
    norm = mpl.colors.Normalize(vmin=float(np.min(c)), vmax=float(np.max(c)) if np.ptp(c) > 0 else float(np.min(c)) + 1)
    cmap = family_cmap()
    sc = ax.scatter(mu.real[ok], mu.imag[ok], c=cc[ok], cmap=cmap, norm=norm, s=22, edgecolors="black",
                    linewidths=0.4, zorder=3, label=f"{what} ({int(ok.sum())} of {mu.size})")
    if result.axes:
        cb = ax.figure.colorbar(sc, ax=ax, pad=0.02)
        cb.set_label(axis_label(result.axes[0]))
    r = max(1.15, float(np.max(np.abs(mu[ok]))) * 1.1) if ok.any() else 1.15
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(r"Re $\mu$ (–)")
    ax.set_ylabel(r"Im $\mu$ (–)")
    ax.set_title(title if title is not None else f"multipliers, sweep {result.name} (inside the circle: stable)")
    legend(ax, loc="upper left", fontsize=8)
    return ax
