"""One matplotlib look for every copwalk figure; imports no backend, so it is safe under Agg (and not
matplotlib itself until a figure is styled, so that listing the figure kinds stays instant).

>>> from copwalk.plots.style import apply_style, style
>>> apply_style()                 # once, for a script
>>> with style():                 # or scoped, for a library call
...     fig, ax = plt.subplots()
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import numpy as np
from cycler import cycler

# Colours of the biped's parts (colour-blind safe, Okabe-Ito).
STANCE_COLOR = "#0072B2"  # stance leg: blue
SWING_COLOR = "#D55E00"  # swing leg: vermilion
TORSO_COLOR = "#404040"  # torso: dark grey
GROUND_COLOR = "#8C8C8C"
ANNOTATION_COLOR = "#009E73"  # angle arcs, reference lines: green

LINK_WIDTH = 3.0  # stick-figure links, points
FOOT_WIDTH = 2.0

RC: dict[str, object] = {
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.fontsize": 9,
    "lines.linewidth": 1.5,
    "lines.markersize": 4,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": cycler(
        color=["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#404040"]
    ),
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "savefig.bbox": "tight",
}


def apply_style() -> None:
    """Set copwalk's rc parameters globally (for scripts)."""
    import matplotlib as mpl

    mpl.rcParams.update(RC)


@contextmanager
def style() -> Iterator[None]:
    """copwalk's rc parameters inside a ``with`` block only (for library code)."""
    import matplotlib as mpl

    with mpl.rc_context(RC):
        yield


# ---- outcomes: one colour and line style per copwalk.outcomes.Outcome code ------------------------
# (label, colour, line style); the order is the Outcome codes 0..8
OUTCOME_STYLES: dict[int, tuple[str, str, str]] = {
    0: ("completed", "#0072B2", "-"),
    1: ("fell back", "#D55E00", "--"),
    2: ("took off", "#CC79A7", ":"),
    3: ("CoP left the foot", "#E69F00", "-."),
    4: ("singular", "#56B4E9", (0, (3, 1, 1, 1, 1, 1))),
    5: ("swing foot scuffed", "#009E73", (0, (5, 2))),
    6: ("time limit", "#F0E442", (0, (1, 2))),
    7: ("guard missed", "#999999", (0, (2, 2))),
    8: ("numerical failure", "#000000", (0, (4, 1, 1, 1))),
    9: ("no cycle to start from", "#999999", (0, (1, 1))),
}

CYCLE_COLOR = "#000000"  # the cyclic gait, drawn bold
CYCLE_WIDTH = 2.6
FAMILY_CMAP = "viridis"  # a family of curves coloured by sdot(0)
REGION_COLOR = "#009E73"  # admissible region of the (s, sdot) plane, shaded
REGION_ALPHA = 0.12
INADMISSIBLE_COLOR = "#7F7F7F"  # the rest of the (s, sdot) plane
LIMIT_COLOR = "#7F7F7F"  # foot limits, actuator limits, basin limits
LIMIT_STYLE = "--"
IDENTITY_COLOR = "#7F7F7F"
# several results on one plot (e.g. Fig. 10): solid, dotted, dashed, dash-dotted
SERIES_STYLES = ("-", ":", "--", "-.")

# legend placements (keyword arguments of Axes.legend)
OUTSIDE_RIGHT = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0, "fontsize": 8}
BELOW = {"loc": "upper center", "bbox_to_anchor": (0.5, -0.16), "ncol": 4, "fontsize": 8}

# figure sizes in inches
SINGLE = (5.0, 3.8)  # one panel
SINGLE_LEGEND = (7.2, 3.8)  # one panel with its legend outside on the right
WIDE = (7.0, 3.6)
PANELS_3 = (12.0, 3.6)  # paper-style a/b/c row
STICK = (7.0, 4.4)


def family_cmap():
    """The colour map of a family of curves (viridis without its palest yellows)."""
    import matplotlib as mpl
    from matplotlib.colors import ListedColormap

    base = mpl.colormaps[FAMILY_CMAP]
    return ListedColormap(base(np.linspace(0.0, 0.85, 256)), name="copwalk_family")


def outcome_style(code: int) -> tuple[str, str, str]:
    """(label, colour, line style) of an Outcome code (unknown codes get a grey dashed line)."""
    return OUTCOME_STYLES.get(int(code), (f"outcome {int(code)}", "#999999", "--"))


def styled(func):
    """Run a plot function inside :func:`style`, so it looks the same from a notebook or the CLI."""
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with style():
            return func(*args, **kwargs)

    return wrapper


def axes_or_new(ax=None, figsize: tuple[float, float] = SINGLE):
    """``ax`` itself, or the axes of a new pyplot figure of ``figsize`` when ``ax`` is None."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


def legend(ax, **kwargs):
    """A legend only when the axes has more than one labelled artist (or handles are given)."""
    handles, labels = ax.get_legend_handles_labels()
    if "handles" in kwargs or len(labels) > 1:
        kwargs.setdefault("frameon", True)
        kwargs.setdefault("framealpha", 0.85)
        return ax.legend(**kwargs)
    return None

# ---- sweep cell labels (copwalk.sweep.LABELS): one colour each -----------------------------------
LABEL_COLORS: dict[str, str] = {
    "cycle": "#0072B2", "completed": "#0072B2", "converged": "#0072B2",
    "walking": "#56B4E9",
    "no_cycle": "#E69F00",
    "no_step": "#999999",
    "fell_back": "#D55E00",
    "took_off": "#CC79A7",
    "cop_outside": "#F0E442",
    "singular": "#009E73",
    "scuff": "#8C564B",
    "max_time": "#BCBD22",
    "guard_missed": "#7F7F7F",
    "not_finite": "#000000",
    "invalid": "#DDDDDD",
    "error": "#FF0000",
    "pending": "#FFFFFF",
}
