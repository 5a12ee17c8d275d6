"""Figures of a toe-roll run (:class:`copwalk.analysis.toe_run.ToeSimulation`, a simulate file with a
/toe_roll group): the phase plane with the sub-phase boundary, the CoP up to the toe, the foot angle,
the stick figures with the stance foot turning about its toe.

Only the stored series are drawn (q_f^d(s) and the stick figures' kinematics are evaluated from the
stored configuration). Samples are coloured by the plant's contact (``series["contact"]``: flat or
pivoting about the toe); s_r, the path's sub-phase boundary, is a dashed vertical line whose artist
has the gid ``s_r``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from copwalk.plots.common import COP_LABEL, S_LABEL, SDOT_LABEL, foot_limits, law_label, result_config
from copwalk.plots.registry import figure_kind
from copwalk.plots.style import (ANNOTATION_COLOR, LIMIT_COLOR, LIMIT_STYLE, OUTSIDE_RIGHT, SINGLE_LEGEND, STICK,
                                 axes_or_new, legend, styled)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

CONTACT_COLORS = ("#0072B2", "#D55E00")  # flat, pivot
CONTACT_NAMES = ("foot flat", "pivoting about the toe")
STICK_S = np.linspace(0.0, 1.0, 11)  # the frames of toe-stick: the recorded points nearest these s


def _series(sim) -> dict:
    if not sim.series or len(sim.series["t"]) == 0:
        raise ValueError("the toe-roll run has no recorded time series")
    return sim.series


def _pieces(series):
    """[(step, contact, row slice)]: the runs of one step with one contact, in order."""
    key = series["step"].astype(np.int64) * 2 + series["contact"].astype(np.int64)
    cut = np.flatnonzero(np.diff(key) != 0) + 1
    starts, ends = np.concatenate([[0], cut]), np.concatenate([cut, [len(key)]])
    return [(int(series["step"][a]), int(series["contact"][a]), slice(int(a), int(b))) for a, b in zip(starts, ends)]


def mark_s_r(ax, s_r: float, label: bool = True):
    """The sub-phase boundary s = s_r: a dashed vertical line (gid ``s_r``)."""
    return ax.axvline(s_r, color=ANNOTATION_COLOR, ls="--", lw=1.1, gid="s_r", zorder=4,
                      label=rf"sub-phase boundary $s_r$ = {s_r:g}" if label else None)


def _title(sim, what: str) -> str:
    n = sim.steps_completed
    tail = f"{n} step{'s' if n != 1 else ''}" + ("" if sim.outcome == "completed" else f", then {sim.outcome}")
    return f"{what} — {law_label(sim)}, toe roll, {tail}"


def _contact_handles():
    from matplotlib.lines import Line2D

    return [Line2D([], [], color=c, lw=1.3, label=n) for c, n in zip(CONTACT_COLORS, CONTACT_NAMES)]


def _rotation_rows(sim, series) -> list[int]:
    """The first pivoting row of each step that pivoted."""
    rows = []
    for step, contact, sl in _pieces(series):
        if contact == 1 and (not rows or series["step"][rows[-1]] != step):
            rows.append(sl.start)
    return rows


@figure_kind("toe-phase", reads=("toe-simulate",),
             help="phase plane sdot(s) of a toe-roll run by contact mode, the sub-phase boundary s_r and where the "
                  "rotation started")
@styled
def plot_toe_phase(sim, ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """sdot against s, each step's flat and pivoting runs in their colours, s_r dashed, the rotation's
    start of each step a triangle (at the recorded rotation_s). Returns the axes."""
    from matplotlib.lines import Line2D

    series = _series(sim)
    ax = axes_or_new(ax, SINGLE_LEGEND)
    for _, contact, sl in _pieces(series):
        ax.plot(series["s"][sl], series["ds"][sl], color=CONTACT_COLORS[contact], lw=1.1)
    mark_s_r(ax, sim.s_r)
    rows = _rotation_rows(sim, series)
    handles = _contact_handles() + [ax.get_lines()[-1]]
    if rows:
        ax.plot(series["s"][rows], series["ds"][rows], ls="none", marker="^", color=CONTACT_COLORS[1], mec="black",
                mew=0.6, markersize=6, zorder=6, gid="rotation-start")
        handles.append(Line2D([], [], ls="none", marker="^", color=CONTACT_COLORS[1], mec="black",
                              label="rotation started (" + ", ".join(sorted(set(sim.start_mode) - {"none"})) + ")"))
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(0.0, 1.05 * float(np.max(series["ds"])))
    ax.set_xlabel(S_LABEL)
    ax.set_ylabel(SDOT_LABEL)
    ax.set_title(title if title is not None else _title(sim, "phase plane"))
    legend(ax, handles=handles, **OUTSIDE_RIGHT)
    return ax


@figure_kind("toe-cop", reads=("toe-simulate",),
             help="CoP l(s) of a toe-roll run up to the toe, with the foot's limits and s_r")
@styled
def plot_toe_cop(sim, ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """The plant's CoP against s, flat and pivoting samples in their colours (pivoting: at the toe,
    from the foot's balance), the heel -l_min and the toe l_max dashed, s_r marked. Returns the axes."""
    series = _series(sim)
    ax = axes_or_new(ax, SINGLE_LEGEND)
    for _, contact, sl in _pieces(series):
        ax.plot(series["s"][sl], series["cop"][sl], color=CONTACT_COLORS[contact], lw=1.1,
                gid="cop-pivot" if contact else "cop-flat")
    heel, toe = foot_limits(sim)
    for value, name in ((heel, r"heel $-l_{min}$"), (toe, r"toe $l_{max}$")):
        ax.axhline(value, color=LIMIT_COLOR, ls=LIMIT_STYLE, lw=1.0, gid="heel" if value == heel else "toe")
        ax.annotate(f"{name} = {value:g} m", (0.0, value), xycoords=("axes fraction", "data"),
                    xytext=(4, 3 if value > 0 else -11), textcoords="offset points", ha="left", fontsize=8,
                    color=LIMIT_COLOR)
    mark_s_r(ax, sim.s_r)
    span = toe - heel
    ax.set_ylim(heel - 0.12 * span, toe + 0.12 * span)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel(S_LABEL)
    ax.set_ylabel(COP_LABEL)
    ax.set_title(title if title is not None else _title(sim, "CoP along the step"))
    legend(ax, handles=_contact_handles() + [ax.get_lines()[-1]], **OUTSIDE_RIGHT)
    return ax


@figure_kind("toe-foot", reads=("toe-simulate",),
             help="foot angle q_f(s) of a toe-roll run against the path's q_f^d(s), with s_r")
@styled
def plot_toe_foot(sim, ax: "Axes | None" = None, *, title: str | None = None) -> "Axes":
    """The stance foot's recorded angle q_f against s (deg) and the path's q_f^d(s). Returns the axes."""
    from copwalk.plots.common import result_problem
    from copwalk.plots.stick import reference_foot_angles

    series = _series(sim)
    ax = axes_or_new(ax, SINGLE_LEGEND)
    for _, contact, sl in _pieces(series):
        ax.plot(series["s"][sl], np.degrees(series["qf"][sl]), color=CONTACT_COLORS[contact], lw=1.3)
    s = np.linspace(0.0, 1.0, 201)
    ref = reference_foot_angles(result_config(sim), result_problem(sim), s)
    (line,) = ax.plot(s, np.degrees(ref), color="black", ls=":", lw=1.2, label=r"path $q_f^d(s)$")
    mark_s_r(ax, sim.s_r)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel(S_LABEL)
    ax.set_ylabel(r"foot angle $q_f$ (deg, heel up)")
    ax.set_title(title if title is not None else _title(sim, "stance foot angle"))
    legend(ax, handles=_contact_handles() + [line, ax.get_lines()[-1]], **OUTSIDE_RIGHT)
    return ax


def stick_rows(series, step: int, s_values=STICK_S) -> list[int]:
    """The recorded rows of ``step`` nearest each s of ``s_values`` (each once, in order)."""
    rows = np.flatnonzero(series["step"] == step)
    picked = [int(rows[np.argmin(np.abs(series["s"][rows] - v))]) for v in s_values]
    return list(dict.fromkeys(picked))


@figure_kind("toe-stick", reads=("toe-simulate",),
             help="stick figures of one recorded step of a toe-roll run, the stance foot drawn at q_f about its toe")
def plot_toe_stick(sim, ax: "Axes | None" = None, *, step: int | None = None, title: str | None = None) -> "Axes":
    """The robot at the recorded points of one step (default: the last completed, else the first)
    nearest s = 0, 0.1, ..., 1, in the stance toe's frame: the stance foot at the recorded q_f (its sole's
    artist has the gid ``stance-sole row <row>``), bold where it pivots. Returns the axes."""
    from matplotlib.lines import Line2D

    from copwalk.plots.stick import _LINKS, draw_stick
    from copwalk.plots.style import GROUND_COLOR, LINK_WIDTH, STANCE_COLOR, SWING_COLOR, TORSO_COLOR, style
    from copwalk.problem.model import Biped

    series = _series(sim)
    k = step if step is not None else (sim.steps_completed if sim.steps_completed else int(series["step"][0]))
    rows = stick_rows(series, k)
    biped = Biped.from_config(result_config(sim), plant=True)
    h_p, l_min, l_max = biped.foot
    with style():
        ax = axes_or_new(ax, STICK)
        top = 0.0
        for i, r in enumerate(rows):
            pivot = bool(series["contact"][r])
            artists = draw_stick(ax, biped, series["q"][r], foot_angle=float(series["qf"][r]),
                                 alpha=1.0 if pivot else 0.45)
            for line in artists:
                line.set_linewidth(1.6 if pivot else 1.0)
                line.set_marker("")
            artists[len(_LINKS)].set_gid(f"stance-sole row {r}")
            top = max(top, max(float(np.max(a.get_ydata())) for a in artists))
        ax.axhline(-h_p, color=GROUND_COLOR, lw=1.0)
        ax.plot([l_max], [-h_p], marker="o", color="black", markersize=4, ls="none", zorder=6)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_ylim(-h_p - 0.05, top + 0.05)
        ax.set_xlabel("x (m), forward from the flat stance ankle")
        ax.set_ylabel("z (m)")
        handles = [Line2D([], [], color=STANCE_COLOR, lw=LINK_WIDTH, label="stance leg"),
                   Line2D([], [], color=SWING_COLOR, lw=LINK_WIDTH, label="swing leg"),
                   Line2D([], [], color=TORSO_COLOR, lw=LINK_WIDTH, label="torso"),
                   Line2D([], [], color="#404040", lw=1.6, label="pivoting (bold)"),
                   Line2D([], [], color="black", marker="o", ls="none", markersize=4, label="stance toe")]
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)
        ax.set_title(title if title is not None else
                     f"step {k}: the recorded robot near s = 0, 0.1, ..., 1 (q_f in the last frame "
                     f"{np.degrees(series['qf'][rows[-1]]):.3g} deg)")
    return ax
