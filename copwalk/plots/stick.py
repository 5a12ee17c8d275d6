"""The biped as a stick figure in the stance-ankle frame (x forward, z up, ground at z = -h_p)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from copwalk.plots.style import FOOT_WIDTH, LINK_WIDTH, STANCE_COLOR, SWING_COLOR, TORSO_COLOR

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.lines import Line2D

    from copwalk.model import Biped

# (first joint, second joint, part) in the rows of Biped.joint_positions:
# 0 stance ankle, 1 stance knee, 2 hip, 3 head, 4 swing knee, 5 swing ankle
_LINKS = ((0, 1, "stance"), (1, 2, "stance"), (2, 3, "torso"), (2, 4, "swing"), (4, 5, "swing"))
_PART_COLORS = {"stance": STANCE_COLOR, "swing": SWING_COLOR, "torso": TORSO_COLOR}


def draw_stick(
    ax: "Axes",
    biped: "Biped",
    q,
    *,
    color: str | None = None,
    alpha: float = 1.0,
    x_offset: float = 0.0,
) -> list["Line2D"]:
    """Draw the five links and both (horizontal, flat) feet of ``biped`` at configuration ``q``.

    Parameters
    ----------
    ax : matplotlib Axes to draw on (required; no figure is created).
    biped : :class:`copwalk.model.Biped` whose link lengths and foot size are used.
    q : configuration [q1, ..., q5] in rad.
    color : one colour for the whole robot; ``None`` colours stance leg, swing leg and torso apart.
    alpha : opacity of every artist.
    x_offset : horizontal shift in m (the stance ankle is drawn at (x_offset, 0)).

    Returns
    -------
    list of Line2D: the five links, then per foot the sole (heel at -l_min to toe at +l_max, h_p
    below the ankle) and the ankle-to-sole post; stance foot first.
    """
    joints = biped.joint_positions(np.asarray(q, dtype=np.float64)) + np.array([x_offset, 0.0])
    h_p, l_min, l_max = biped.foot
    artists = []
    for start, end, part in _LINKS:
        (line,) = ax.plot(
            joints[[start, end], 0],
            joints[[start, end], 1],
            color=color or _PART_COLORS[part],
            alpha=alpha,
            linewidth=LINK_WIDTH,
            solid_capstyle="round",
            marker="o",
            markersize=LINK_WIDTH + 1.0,
        )
        artists.append(line)
    for ankle, part in ((joints[0], "stance"), (joints[5], "swing")):
        x, z = ankle
        foot_color = color or _PART_COLORS[part]
        (sole,) = ax.plot(
            [x - l_min, x + l_max], [z - h_p, z - h_p], color=foot_color, alpha=alpha, linewidth=FOOT_WIDTH
        )
        (post,) = ax.plot([x, x], [z, z - h_p], color=foot_color, alpha=alpha, linewidth=FOOT_WIDTH)
        artists.extend([sole, post])
    return artists
