"""Figures of the stability numbers stored in a poincare file: the derivatives of the gait by config key
(``copwalk poincare --sensitivity``, :class:`copwalk.analysis.sensitivity.Sensitivity`).

Takes the stored result and an ``ax``; nothing is recomputed.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from copwalk.plots.common import law_label
from copwalk.plots.registry import figure_kind
from copwalk.plots.style import OUTSIDE_RIGHT, axes_or_new, legend, styled

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from copwalk.analysis.poincare import PoincareResult

ROW_HEIGHT = 0.32  # inches per key


def elasticities(sens) -> tuple[list[str], list[str], np.ndarray]:
    """(keys, quantities, E) with E[i, j] = (key_i / q_j) d q_j / d key_i, the relative change of each
    quantity per relative change of each key: the normalisation that puts keys of different units on
    one axis. NaN where the key or the quantity is zero."""
    keys = list(sens.keys)
    quantities = list(sens.values)
    e = np.array([[sens.elasticity(k, q) for q in quantities] for k in keys], float).reshape(len(keys),
                                                                                              len(quantities))
    return keys, quantities, e


@figure_kind("sensitivity", reads=("poincare",), default=lambda item: item.result.sensitivity is not None,
             help="normalised derivatives (key / q) dq/dkey of the gait by config key (poincare --sensitivity)")
@styled
def plot_sensitivity(result: "PoincareResult", ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """Horizontal grouped bars: for each key, the elasticity of the fixed point, slope, mean speed, step
    duration and basin edges. Returns the axes."""
    sens = result.sensitivity
    if sens is None:
        raise ValueError("this poincare file holds no sensitivities: run copwalk poincare --sensitivity KEY")
    keys, quantities, e = elasticities(sens)
    ax = axes_or_new(ax, (7.5, max(2.5, 0.8 + ROW_HEIGHT * len(quantities) * len(keys) / 3.0)))
    height = 0.8 / len(quantities)
    y = np.arange(len(keys))
    for j, q in enumerate(quantities):
        ax.barh(y - 0.4 + (j + 0.5) * height, np.nan_to_num(e[:, j]), height=height, label=q.replace("_", " "))
    ax.set_yticks(y, keys)
    ax.invert_yaxis()
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.set_xlabel(r"elasticity $(k / q)\,\partial q / \partial k$")
    finite = e[np.isfinite(e)]
    if finite.size and math.isfinite(float(np.max(np.abs(finite)))) and np.max(np.abs(finite)) > 0:
        lim = 1.05 * float(np.max(np.abs(finite)))
        ax.set_xlim(-lim, lim)
    ax.set_title(title if title is not None else f"sensitivity of the gait, {law_label(result)}")
    legend(ax, **OUTSIDE_RIGHT)
    return ax
