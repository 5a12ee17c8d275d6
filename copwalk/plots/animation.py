"""An animated walk from a stored simulation: stick figure, feet, CoP marker, camera on the hip.

>>> from copwalk.plots.animation import animate_walk
>>> animate_walk(sim, "walk.gif")          # GIF through matplotlib's PillowWriter
>>> animate_walk(sim, "walk.mp4")          # MP4 where ffmpeg is installed

Frames are taken every ``speed / fps`` seconds of simulated time (:func:`frame_times`). The stance
ankle is placed in the world by the simulation's per-step table (``steps.ankle_x``, ``ankle_z``); if
that is absent it advances by the step vector (the swing ankle just before each impact).
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from copwalk.plots.registry import figure_kind


if TYPE_CHECKING:  # pragma: no cover
    from copwalk.analysis.simulate import Simulation

FPS = 20
VIEW_HALF_WIDTH = 1.1  # m either side of the hip


def frame_times(sim: "Simulation", fps: float = FPS, speed: float = 1.0, max_frames: int | None = None) -> np.ndarray:
    """Simulated times of the frames: from t[0] to t[-1] every ``speed / fps`` s (the last time included).

    ``max_frames`` caps the count by spreading the frames evenly instead.
    """
    t = np.asarray(sim.t, float)
    if t.size == 0:
        return np.zeros(0)
    t0, t1 = float(t[0]), float(t[-1])
    n = int(math.floor((t1 - t0) * fps / speed + 1e-9)) + 1
    if max_frames is not None and n > max_frames:
        return np.linspace(t0, t1, max(int(max_frames), 1))
    return t0 + np.arange(n) * (speed / fps)


def _stance_ankles(sim, biped) -> dict[int, np.ndarray]:
    """World (x, z) of the stance ankle for each step number."""
    numbers = np.unique(np.asarray(sim.step))
    table = sim.steps
    have = len(table) > 0 and hasattr(table, "ankle_x")
    out: dict[int, np.ndarray] = {}
    if have:
        ax_, az_ = np.asarray(table.ankle_x, float), np.asarray(table.ankle_z, float)
        nums = np.asarray(table.number, int)
        for k, x, z in zip(nums, ax_, az_):
            if math.isfinite(x) and math.isfinite(z):
                out[int(k)] = np.array([x, z])
    if all(int(k) in out for k in numbers):
        return out
    # fall back: accumulate the step vector (swing ankle relative to the stance ankle before each impact)
    step = np.asarray(sim.step)
    pos = np.zeros(2)
    out = {}
    for k in numbers:
        rows = np.flatnonzero(step == k)
        out[int(k)] = pos.copy()
        pos = pos + biped.joint_positions(np.asarray(sim.q)[rows[-1]])[5]
    return out


@figure_kind("animation", reads=("simulate",), animated=True, default=lambda item: len(item.result.t) > 0,
             help="animated walk (GIF; MP4 with --animation-format mp4 where ffmpeg exists)")
def animate_walk(sim: "Simulation", path: str | os.PathLike, *, fps: float = FPS, speed: float = 1.0,
                 max_frames: int | None = None, dpi: int = 72, figsize: tuple[float, float] = (5.6, 4.4),
                 progress=None) -> int:
    """Write an animation of ``sim`` to ``path`` (``.gif``: Pillow; ``.mp4``: ffmpeg); return the frame count.

    Stance leg, swing leg and torso in the style's colours, both feet as segments (heel -l_min to toe
    l_max, h_p below the ankle), the CoP as a marker on the stance sole, footprints of the past steps,
    and a camera that follows the hip. ``speed`` > 1 plays faster than real time. ``progress(i, n)``
    is called as frame ``i`` of ``n`` is written (the CLI draws a bar on a terminal).
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    from copwalk.problem.model import Biped
    from copwalk.plots.common import result_config
    from copwalk.plots.stick import draw_stick
    from copwalk.plots.style import GROUND_COLOR, style

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{path}: the animation is written as .gif or .mp4")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise RuntimeError("MP4 needs ffmpeg, which is not installed; write a .gif instead")
    times = frame_times(sim, fps, speed, max_frames)
    if times.size == 0:
        raise ValueError("the simulation has no recorded time series to animate")
    cfg = result_config(sim)
    biped = Biped.from_config(cfg, plant=True)
    h_p, l_min, l_max = biped.foot
    t = np.asarray(sim.t, float)
    q = np.asarray(sim.q, float)
    cop = np.asarray(sim.cop, float)
    step = np.asarray(sim.step)
    ds = np.asarray(sim.ds, float)
    ankles = _stance_ankles(sim, biped)
    # the row shown at each frame: the last recorded row at or before the frame time
    rows = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    hips = np.array([biped.joint_positions(q[r])[2] + ankles[int(step[r])] for r in rows])
    ground_z = min(float(a[1]) for a in ankles.values()) - h_p
    x_lo = min(float(a[0]) for a in ankles.values()) - 2.0
    x_hi = max(float(a[0]) for a in ankles.values()) + 2.0
    with style():
        fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
        fig.subplots_adjust(left=0.12, right=0.98, bottom=0.12, top=0.92)
        ax.plot([x_lo, x_hi], [ground_z, ground_z], color=GROUND_COLOR, lw=1.2)
        for x in np.arange(math.floor(x_lo * 10) / 10, x_hi, 0.1):  # ground ticks: the camera moves
            ax.plot([x, x - 0.04], [ground_z, ground_z - 0.04], color=GROUND_COLOR, lw=0.6)
        for k, a in ankles.items():  # footprints of every stance foot
            ax.plot([a[0] - l_min, a[0] + l_max], [a[1] - h_p - 0.012] * 2, color=GROUND_COLOR, lw=3,
                    alpha=0.35, solid_capstyle="butt")
        ax.set_aspect("equal", adjustable="box")
        ax.set_ylim(ground_z - 0.08, ground_z + 1.55)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.grid(False)
        title = ax.set_title("")
        artists: list = []

        def draw(i):
            for a in artists:
                a.remove()
            artists.clear()
            r = int(rows[i])
            k = int(step[r])
            origin = ankles[k]
            artists.extend(draw_stick(ax, biped, q[r], x_offset=float(origin[0])))
            if origin[1] != 0.0:
                for a in artists:
                    a.set_ydata(np.asarray(a.get_ydata(), float) + origin[1])
            (mark,) = ax.plot([origin[0] + cop[r]], [origin[1] - h_p], marker="^", color="#B22222",
                              markersize=9, mec="white", zorder=6, ls="none")
            artists.append(mark)
            hx = float(hips[i][0])
            ax.set_xlim(hx - VIEW_HALF_WIDTH, hx + VIEW_HALF_WIDTH)
            title.set_text(f"t = {t[r]:5.2f} s   step {k}   " + r"$\dot s$" + f" = {ds[r]:4.2f} 1/s   (red ▲: CoP)")
            return artists

        anim = FuncAnimation(fig, draw, frames=len(times), blit=False, repeat=False)
        path.parent.mkdir(parents=True, exist_ok=True)
        writer = PillowWriter(fps=fps) if suffix == ".gif" else FFMpegWriter(fps=fps)
        anim.save(str(path), writer=writer, dpi=dpi, progress_callback=progress)
        plt.close(fig)
    return int(len(times))
