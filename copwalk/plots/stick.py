"""The biped as a stick figure in the stance-ankle frame (x forward, z up, ground at z = -h_p)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np


from copwalk.plots.registry import figure_kind
from copwalk.plots.style import FOOT_WIDTH, LINK_WIDTH, STANCE_COLOR, SWING_COLOR, TORSO_COLOR

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.lines import Line2D

    from copwalk.problem.model import Biped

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
    foot_angle: float = 0.0,
) -> list["Line2D"]:
    """Draw the five links and both feet of ``biped`` at configuration ``q``, the stance foot turned
    about its toe by ``foot_angle`` (q_f, rad, heel up; 0: flat, both feet horizontal).

    Parameters
    ----------
    ax : matplotlib Axes to draw on (required; no figure is created).
    biped : :class:`copwalk.problem.model.Biped` whose link lengths and foot size are used.
    q : configuration [q1, ..., q5] in rad.
    color : one colour for the whole robot; ``None`` colours stance leg, swing leg and torso apart.
    alpha : opacity of every artist.
    x_offset : horizontal shift in m (the flat stance ankle is drawn at (x_offset, 0)).
    foot_angle : q_f; the stance toe stays at (x_offset + l_max, -h_p) and the robot rides on the
        ankle, R(q_f)(-l_max, h_p) from it (docs/toe-rotation.md; q5 is the shank's absolute angle).

    Returns
    -------
    list of Line2D: the five links, then per foot the sole (heel at -l_min to toe at +l_max, h_p
    below the ankle) and the ankle-to-sole post; stance foot first.
    """
    joints = biped.joint_positions(np.asarray(q, dtype=np.float64)) + np.array([x_offset, 0.0])
    h_p, l_min, l_max = biped.foot
    if foot_angle != 0.0:
        return _draw_turned(ax, biped, joints, float(foot_angle), color, alpha)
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


def _links(ax, joints, color, alpha) -> list:
    out = []
    for start, end, part in _LINKS:
        (line,) = ax.plot(joints[[start, end], 0], joints[[start, end], 1], color=color or _PART_COLORS[part],
                          alpha=alpha, linewidth=LINK_WIDTH, solid_capstyle="round", marker="o",
                          markersize=LINK_WIDTH + 1.0)
        out.append(line)
    return out


def turned_foot(biped: "Biped", foot_angle: float, x_offset: float = 0.0) -> dict:
    """The stance foot turned about its toe by q_f (heel up): world points ``toe``, ``heel``, ``ankle``
    and ``sole_below_ankle`` (the flat ankle at (x_offset, 0)); along the sole heel to toe is
    (cos q_f, -sin q_f), its normal (sin q_f, cos q_f)."""
    h_p, l_min, l_max = biped.foot
    c, s = np.cos(foot_angle), np.sin(foot_angle)
    along, normal = np.array([c, -s]), np.array([s, c])
    toe = np.array([x_offset + l_max, -h_p])
    ankle = toe - l_max * along + h_p * normal  # A - T = R(q_f)(-l_max, h_p), core.toe.foot_vector
    return {"toe": toe, "heel": toe - (l_min + l_max) * along, "ankle": ankle, "sole_below_ankle": ankle - h_p * normal}


def _draw_turned(ax, biped, joints, foot_angle, color, alpha) -> list:
    """draw_stick with the stance foot on its toe: every joint moved with the stance ankle."""
    h_p, l_min, l_max = biped.foot
    foot = turned_foot(biped, foot_angle, float(joints[0, 0]))
    joints = joints + (foot["ankle"] - joints[0])
    artists = _links(ax, joints, color, alpha)
    stance = color or _PART_COLORS["stance"]
    (sole,) = ax.plot([foot["heel"][0], foot["toe"][0]], [foot["heel"][1], foot["toe"][1]], color=stance,
                      alpha=alpha, linewidth=FOOT_WIDTH, gid="stance-sole")
    (post,) = ax.plot([foot["ankle"][0], foot["sole_below_ankle"][0]], [foot["ankle"][1], foot["sole_below_ankle"][1]],
                      color=stance, alpha=alpha, linewidth=FOOT_WIDTH)
    artists.extend([sole, post])
    x, z = joints[5]
    swing = color or _PART_COLORS["swing"]
    (sole,) = ax.plot([x - l_min, x + l_max], [z - h_p, z - h_p], color=swing, alpha=alpha, linewidth=FOOT_WIDTH)
    (post,) = ax.plot([x, x], [z, z - h_p], color=swing, alpha=alpha, linewidth=FOOT_WIDTH)
    artists.extend([sole, post])
    return artists


def _config_of(source):
    """A Config from a Config or from any result object carrying ``config_yaml``."""
    if hasattr(source, "robot") and hasattr(source, "path"):
        return source
    from copwalk.plots.common import result_config

    return result_config(source)


def reference_foot_angles(config, problem, s_values) -> np.ndarray | None:
    """q_f^d(s) of the config's toe roll at ``s_values`` (rad), None with the foot flat throughout."""
    if getattr(config.path, "toe_roll", None) is None:
        return None
    from copwalk.problem.phases import TOE, phase_of

    return np.real(phase_of(TOE).foot_angle(np.real(problem.pc), config.path, np.asarray(s_values, float))[:, 0])


@figure_kind("stick", reads=("simulate", "poincare", "sweep", "toe-simulate"),
             default=lambda item: item.kind in ("simulate", "toe-simulate"),
             help="stick diagram of the reference path q^d(s), s = 0, 0.05, ..., 1 (Fig. 4); with a toe roll the "
                  "stance foot at q_f^d(s)")
def plot_stick_diagram(source, ax: "Axes | None" = None, *, s_values=None, title: str | None = None):
    """Paper Fig. 4: the reference path q^d(s) drawn as stick figures at s = 0, 0.05, ..., 1.

    ``source`` is a result object (its stored configuration is used) or a
    :class:`copwalk.config.Config`. The figures overlap in the stance-ankle frame, from faint (s = 0)
    to solid (s = 1); the hip and swing-ankle paths are drawn dotted. This evaluates the reference
    polynomial and the kinematics only (no simulation). Returns the axes.
    """
    from copwalk.plots.style import GROUND_COLOR, STICK, axes_or_new, style
    from copwalk.problem import Problem
    from copwalk.problem.model import Biped

    config = _config_of(source)
    problem = Problem.from_config(config)
    biped = Biped(problem.pc)
    ref = problem.reference
    s_values = np.linspace(0.0, 1.0, 21) if s_values is None else np.asarray(s_values, float)
    with style():
        ax = axes_or_new(ax, STICK)
        h_p, l_min, l_max = biped.foot
        qs = ref.q(s_values)
        n = len(s_values)
        qf = reference_foot_angles(config, problem, s_values)
        for i, q in enumerate(qs):
            ends = i in (0, n - 1)
            turned = qf is not None and qf[i] != 0.0
            artists = draw_stick(ax, biped, q, alpha=1.0 if ends else 0.55, **({"foot_angle": qf[i]} if turned else {}))
            if not ends:  # thin, unmarked intermediate figures; the swing foot only as a thin sole
                for line in artists:
                    line.set_linewidth(1.1)
                    line.set_marker("")
                for line in artists[5:7]:  # the stance foot is the same in every figure while it is flat
                    line.set_visible(turned)
            for line in artists:
                line.set_zorder(3 if ends else 2)
        s_fine = np.linspace(0.0, 1.0, 201)
        fine = ref.q(s_fine)
        joints = np.array([biped.joint_positions(q) for q in fine])
        qf_fine = reference_foot_angles(config, problem, s_fine)
        if qf_fine is not None:  # the robot rides on the turned foot's ankle
            from copwalk.plots.stick import turned_foot

            joints = joints + np.array([turned_foot(biped, a)["ankle"] for a in qf_fine])[:, None, :]
        ax.plot(joints[:, 2, 0], joints[:, 2, 1], ls=":", color=TORSO_COLOR, lw=1.0, label="hip path")
        ax.plot(joints[:, 5, 0], joints[:, 5, 1], ls=":", color=SWING_COLOR, lw=1.0, label="swing ankle path")
        xs = joints[:, :, 0]
        lo, hi = xs.min() - l_min - 0.05, xs.max() + l_max + 0.05
        ax.axhline(-h_p, color=GROUND_COLOR, lw=1.0)
        ax.set_xlim(lo, hi)
        ax.set_ylim(-h_p - 0.05, joints[:, :, 1].max() + 0.05)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (m), forward from the stance ankle" if qf is None else
                      "x (m), forward from the flat stance ankle")
        ax.set_ylabel("z (m)")
        from matplotlib.lines import Line2D

        handles = [
            Line2D([], [], color=STANCE_COLOR, lw=LINK_WIDTH, label="stance leg"),
            Line2D([], [], color=SWING_COLOR, lw=LINK_WIDTH, label="swing leg"),
            Line2D([], [], color=TORSO_COLOR, lw=LINK_WIDTH, label="torso"),
            *ax.get_legend_handles_labels()[0],
        ]
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                  fontsize=8)
        step = f"{s_values[1] - s_values[0]:.2g}" if n > 2 else ""
        roll = "" if qf is None else f", foot turning from $s_r$ = {config.path.toe_roll.start:g}"
        ax.set_title(title if title is not None else
                     f"reference path $q^d(s)$: s = 0 to 1 every {step} (bold: s = 0 and s = 1){roll}")
    return ax
