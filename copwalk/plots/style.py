"""One matplotlib look for every copwalk figure; imports no backend, so it is safe under Agg.

>>> from copwalk.plots.style import apply_style, style
>>> apply_style()                 # once, for a script
>>> with style():                 # or scoped, for a library call
...     fig, ax = plt.subplots()
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import matplotlib as mpl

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
    "axes.prop_cycle": mpl.cycler(
        color=["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#404040"]
    ),
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "savefig.bbox": "tight",
}


def apply_style() -> None:
    """Set copwalk's rc parameters globally (for scripts)."""
    mpl.rcParams.update(RC)


@contextmanager
def style() -> Iterator[None]:
    """copwalk's rc parameters inside a ``with`` block only (for library code)."""
    with mpl.rc_context(RC):
        yield
