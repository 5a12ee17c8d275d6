"""Draw the biped at q^d(1) (double support) with its coordinates: docs/figures/model-qd1.png.

The paper's Fig. 1 is missing; this figure states copwalk's reading of the coordinates (docs/model.md).

    python tools/make_model_figure.py [--config my.yaml] [--out docs/figures/model-qd1.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Arc  # noqa: E402

from copwalk import load_config  # noqa: E402
from copwalk.model import Biped  # noqa: E402
from copwalk.plots.stick import draw_stick  # noqa: E402
from copwalk.plots.style import ANNOTATION_COLOR, GROUND_COLOR, style  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "model-qd1.png"


def _u(b):
    return np.array([np.sin(b), np.cos(b)])


def _angle_arc(ax, centre, b_from, b_to, radius, label, label_radius=None, reference=None, label_at=None):
    """Arc from direction b_from to b_to (absolute angles, clockwise positive), an arrow at b_to.

    ``reference``: length of a dashed line drawn from ``centre`` along b_from (a vertical or the
    extension of the previous link).
    """
    if reference:
        end = centre + reference * _u(b_from)
        ax.plot([centre[0], end[0]], [centre[1], end[1]], ls="--", lw=0.9, color=ANNOTATION_COLOR)
    lo, hi = sorted((b_from, b_to))
    # matplotlib measures counter-clockwise from +x: theta = 90 deg - b
    ax.add_patch(
        Arc(centre, 2 * radius, 2 * radius, theta1=90 - np.degrees(hi), theta2=90 - np.degrees(lo),
            color=ANNOTATION_COLOR, lw=1.2)
    )
    tip = centre + radius * _u(b_to)
    tangent = np.sign(b_to - b_from) * np.array([np.cos(b_to), -np.sin(b_to)])
    ax.annotate("", xy=tip, xytext=tip - 0.012 * tangent,
                arrowprops=dict(arrowstyle="-|>", color=ANNOTATION_COLOR, lw=1.0, mutation_scale=9))
    b_label = 0.5 * (b_from + b_to) if label_at is None else label_at
    mid = centre + (label_radius or radius + 0.035) * _u(b_label)
    ax.text(*mid, label, color=ANNOTATION_COLOR, ha="center", va="center", fontsize=10, fontweight="bold")


def draw_model_figure(biped: Biped, q: np.ndarray):
    """Figure of ``biped`` at ``q`` with joint names, the five q_i as arcs and the convention."""
    b = np.array([q[4], q[4] - q[0], q[4] - q[0] - q[1] + np.pi, 0.0, 0.0])
    b[3] = b[2] + q[3]
    b[4] = b[3] + q[2]
    ankle, knee, hip, head, knee2, ankle2 = biped.joint_positions(q)
    h_p, l_min, l_max = biped.foot

    with style():
        fig, ax = plt.subplots(figsize=(7.0, 6.6))
        ax.axhline(-h_p, color=GROUND_COLOR, lw=1.0)
        draw_stick(ax, biped, q)

        _angle_arc(ax, ankle, 0.0, b[0], 0.09, "$q_5$", reference=0.2, label_radius=0.14)
        _angle_arc(ax, knee, b[0], b[1], 0.12, "$q_1$", reference=0.18, label_radius=0.12,
                   label_at=b[0] + 0.35)
        _angle_arc(ax, hip, b[2], b[1] + np.pi, 0.06, "$q_2$", label_radius=0.1)
        _angle_arc(ax, hip, b[2], b[3], 0.13, "$q_4$", label_radius=0.165)
        _angle_arc(ax, knee2, b[3], b[4], 0.09, "$q_3$", reference=0.16, label_radius=0.13)

        names = [
            (ankle, "stance ankle A\n(origin)", (-0.42, 0.04)),
            (knee, "stance knee", (-0.3, 0.0)),
            (hip, "hip", (-0.14, 0.03)),
            (head, "torso end", (0.05, 0.0)),
            (knee2, "swing knee", (0.07, 0.0)),
            (ankle2, "swing ankle", (0.05, 0.06)),
        ]
        for point, text, shift in names:
            ax.annotate(text, point, point + np.array(shift), fontsize=9, va="center",
                        arrowprops=dict(arrowstyle="-", lw=0.5, color="0.5"))
        ax.text(-l_min, -h_p - 0.05, "heel $-l_{min}$", fontsize=8, ha="center")
        ax.text(l_max, -h_p - 0.05, "toe $+l_{max}$", fontsize=8, ha="center")
        ax.annotate("", (ankle[0] + 0.01, -h_p), (ankle[0] + 0.01, 0.0),
                    arrowprops=dict(arrowstyle="<->", lw=0.6, color="0.3"))
        ax.text(ankle[0] + 0.02, -0.5 * h_p, "$h_p$", fontsize=8, va="center")

        ax.text(
            0.02, 0.98,
            "absolute link angle $b$: from the upward vertical towards $+x$,\n"
            "forward (clockwise) positive; $u(b) = (\\sin b, \\cos b)$\n"
            "$b_0 = q_5$ (stance shank), $b_1 = b_0 - q_1$ (stance thigh)\n"
            "$b_2 = b_1 - q_2 + \\pi$ (torso), $b_3 = b_2 + q_4$ (swing thigh)\n"
            "$b_4 = b_3 + q_3$ (swing shank)\n"
            "$q^d(1)$ = [5.73, 185.08, 40.43, 133.33, 25.81] deg",
            transform=ax.transAxes, va="top", fontsize=8,
            bbox=dict(boxstyle="round", fc="white", ec="0.7"),
        )
        ax.set_aspect("equal")
        ax.set_xlim(-0.85, 0.8)
        ax.set_ylim(-0.2, 1.55)
        ax.set_xlabel("x (m), forward")
        ax.set_ylabel("z (m)")
        ax.set_title("copwalk biped at $q^d(1)$ (double support)")
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=None, help="YAML config (default: the paper's)")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    config = load_config(args.config) if args.config else load_config()
    biped = Biped.from_config(config)
    q = np.radians(config.path.q_end)
    fig = draw_model_figure(biped, q)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
