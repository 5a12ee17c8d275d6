"""The plot kinds of ``copwalk plot --kind``: names, the result files they read and one line each.

Plain data only (no numpy, no matplotlib), so that ``copwalk plot --help`` lists them instantly.
"""

from __future__ import annotations

# kind -> (result kinds it reads, description)
KINDS: dict[str, tuple[tuple[str, ...], str]] = {
    # poincare files
    "phase": (("poincare",), "phase plane sdot(s) of the stored family, cycle bold, admissible region shaded (Figs. 5, 8)"),
    "return-map": (("poincare",), "return map vs identity, fixed point and basin limits; all poincare files on one plot (Figs. 6, 10)"),
    "cop": (("poincare",), "CoP l(s) along each curve with the foot limits (Fig. 9, law 2)"),
    "region": (("poincare",), "admissible region of the (s, sdot) plane (CoP on the foot, R_z > 0) with the cycle"),
    # simulate files
    "walk": (("simulate",), "three panels as in the paper: (a) trunk phase plane, (b) l(t), (c) sdot(t) (Figs. 7, 11-13)"),
    "trunk": (("simulate",), "trunk absolute angle against its velocity (Figs. 7a, 11a, 12a, 13a)"),
    "cop-time": (("simulate",), "CoP l(t) with the foot limits (Figs. 7b, 11b, 12b, 13b)"),
    "sdot": (("simulate",), "sdot(t) with the impacts (Figs. 7c, 11c, 12c, 13c)"),
    "tracking": (("simulate",), "joint tracking errors q^d(s) - q against time"),
    "torque": (("simulate",), "joint torques against the 150 N m actuator limit"),
    "reaction": (("simulate",), "normal reaction R_z and friction ratio |R_x/R_z| against time"),
    "animation": (("simulate",), "animated walk (GIF; MP4 with --animation-format mp4 where ffmpeg exists)"),
    "stick": (("simulate", "poincare", "sweep"), "stick diagram of the reference path q^d(s), s = 0, 0.05, ..., 1 (Fig. 4)"),
    # sweep files
    "heatmap": (("sweep",), "heat maps of fixed point, mean speed and slope over the sweep axes"),
    "outcomes": (("sweep",), "categorical map of the outcome labels, one colour per outcome"),
    "floquet": (("sweep", "poincare"), "Floquet multipliers in the unit circle (sweep cells; a poincare file's full-order multipliers and Delta)"),
}

# kinds drawn when --kind is not given, per result kind ("cop" only for law 2 poincare files)
DEFAULT_KINDS: dict[str, tuple[str, ...]] = {
    "poincare": ("phase", "return-map", "cop", "region"),
    "simulate": ("walk", "trunk", "cop-time", "sdot", "tracking", "torque", "reaction", "stick", "animation"),
    "sweep": ("heatmap", "outcomes", "floquet"),
}

FIGURE_FORMATS = ("png", "pdf", "svg")
ANIMATION_FORMATS = ("gif", "mp4")


def kinds_help() -> str:
    """One line per kind, for ``copwalk plot --help``."""
    return "\n".join(f"{name}: {desc}" for name, (_, desc) in KINDS.items())
