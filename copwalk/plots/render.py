"""Render plot kinds of stored result files into image files (the engine of ``copwalk plot``).

>>> from copwalk.plots.render import render_files
>>> render_files(["results/poincare-law1.h5"], out_dir="results/figures")   # every default kind
[PosixPath('results/figures/poincare-law1-phase.png'), ...]

Only stored results are drawn; nothing is simulated (the stick diagram evaluates the stored
configuration's reference polynomial and kinematics).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from copwalk.plots.kinds import ANIMATION_FORMATS, DEFAULT_KINDS, FIGURE_FORMATS, KINDS


class PlotError(ValueError):
    """A plot request that cannot be met (a kind that needs another result kind, a bad format, ...)."""


@dataclass(frozen=True)
class Loaded:
    path: Path
    kind: str  # "poincare", "simulate" or "sweep"
    result: object

    @property
    def stem(self) -> str:
        return self.path.stem


def load_results(paths: Sequence[str | os.PathLike]) -> list[Loaded]:
    """Read every file (``ResultFileError`` naming the file and the missing dataset on failure)."""
    from copwalk.storage import read_result, result_kind

    from copwalk.storage import ResultFileError

    out = []
    for p in paths:
        path = Path(p)
        kind = result_kind(path)
        try:
            result = read_result(path)
        except KeyError as exc:  # h5py's "object 'x' doesn't exist" from a reader that does not check
            text = str(exc).strip("\"'")
            raise ResultFileError(f"{path}: {kind} file is missing a dataset or group: {text}") from None
        out.append(Loaded(path, kind, result))
    return out


def default_kinds(item: Loaded) -> tuple[str, ...]:
    kinds = DEFAULT_KINDS.get(item.kind, ())
    if item.kind == "poincare":
        if int(getattr(item.result, "law", 1)) != 2:
            kinds = tuple(k for k in kinds if k != "cop")
        if getattr(item.result, "floquet", None) is not None and len(item.result.floquet):
            kinds = kinds + ("floquet",)
    if item.kind == "simulate" and len(getattr(item.result, "t", ())) == 0:
        kinds = tuple(k for k in kinds if k != "animation")  # nothing to animate (e.g. no cycle to start)
    return kinds


def _figure_of(drawn):
    """The Figure of what a plot function returned (an Axes, or an array of them)."""
    if hasattr(drawn, "savefig"):
        return drawn
    if hasattr(drawn, "figure"):
        return drawn.figure
    return _figure_of(list(getattr(drawn, "flat", drawn))[0])


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    from copwalk.plots.style import style

    path.parent.mkdir(parents=True, exist_ok=True)
    with style():
        fig.savefig(path, format=path.suffix.lstrip("."))
    plt.close(fig)
    return path


def _draw_one(kind: str, item: Loaded):
    """The figure of one kind for one result (matplotlib Figure)."""
    r = item.result
    if kind in ("phase", "return-map", "cop", "region"):
        from copwalk.plots import poincare as pp

        fn: Callable = {"phase": pp.plot_phase_plane, "return-map": pp.plot_return_map,
                        "cop": pp.plot_cop_family, "region": pp.plot_admissible_region}[kind]
        return _figure_of(fn(r))
    if kind == "stick":
        from copwalk.plots.stick import plot_stick_diagram

        return _figure_of(plot_stick_diagram(r))
    if kind in ("walk", "trunk", "cop-time", "sdot", "tracking", "torque", "reaction"):
        from copwalk.plots import simulate as ps

        fn = {"walk": ps.plot_walk, "trunk": ps.plot_trunk_phase, "cop-time": ps.plot_cop_time,
              "sdot": ps.plot_sdot_time, "tracking": ps.plot_tracking_errors, "torque": ps.plot_torques,
              "reaction": ps.plot_reactions}[kind]
        return _figure_of(fn(r))
    if kind in ("heatmap", "outcomes", "floquet"):
        from copwalk.plots import sweep as psw

        fn = {"heatmap": psw.plot_heatmaps, "outcomes": psw.plot_outcome_map, "floquet": psw.plot_floquet}[kind]
        return _figure_of(fn(r))
    raise PlotError(f"unknown plot kind {kind!r} (known: {', '.join(KINDS)})")


def render(items: Sequence[Loaded], kinds: Sequence[str] | None = None, out_dir: str | os.PathLike | None = None,
           fmt: str = "png", animation_format: str = "gif",
           echo: Callable[[str], None] | None = None, animation: dict | None = None) -> list[Path]:
    """Draw ``kinds`` (default: every kind each file supports) of the loaded results; return the paths.

    Several poincare files give one return map with a line each; every other kind is one file per
    result, ``<out_dir>/<result stem>-<kind>.<fmt>`` (default ``out_dir``: beside the first result).
    ``animation``: keyword arguments of :func:`copwalk.plots.animation.animate_walk` (fps, speed, dpi).
    """
    if fmt not in FIGURE_FORMATS:
        raise PlotError(f"--format {fmt!r}: expected one of {', '.join(FIGURE_FORMATS)}")
    if animation_format not in ANIMATION_FORMATS:
        raise PlotError(f"--animation-format {animation_format!r}: expected one of {', '.join(ANIMATION_FORMATS)}")
    if not items:
        raise PlotError("no result file given")
    out = Path(out_dir) if out_dir is not None else items[0].path.parent
    if kinds:
        unknown = [k for k in kinds if k not in KINDS]
        if unknown:
            raise PlotError(f"unknown plot kind {unknown[0]!r} (known: {', '.join(KINDS)})")
        plan = []
        for k in dict.fromkeys(kinds):
            takers = [it for it in items if it.kind in KINDS[k][0]]
            if not takers:
                need = " or ".join(KINDS[k][0])
                have = ", ".join(f"{it.path.name} ({it.kind})" for it in items)
                raise PlotError(f"--kind {k} needs a {need} file; given {have}")
            plan.append((k, takers))
    else:
        plan = []
        for k in KINDS:
            takers = [it for it in items if k in default_kinds(it)]
            if takers:
                plan.append((k, takers))
    written: list[Path] = []
    say = echo or (lambda _m: None)
    for kind, takers in plan:
        if kind == "return-map":
            from copwalk.plots.poincare import plot_return_map

            stem = "+".join(it.stem for it in takers)
            fig = _figure_of(plot_return_map([it.result for it in takers]))
            written.append(_save(fig, out / f"{stem}-return-map.{fmt}"))
            say(str(written[-1]))
            continue
        for it in takers:
            try:
                if kind == "animation":
                    from copwalk.plots.animation import animate_walk

                    path = out / f"{it.stem}-animation.{animation_format}"
                    path.parent.mkdir(parents=True, exist_ok=True)
                    animate_walk(it.result, path, **(animation or {}))
                    written.append(path)
                else:
                    written.append(_save(_draw_one(kind, it), out / f"{it.stem}-{kind}.{fmt}"))
            except (ValueError, RuntimeError) as exc:  # a result this kind cannot show (no series, ...)
                import matplotlib.pyplot as plt

                plt.close("all")
                raise PlotError(f"{it.path}: cannot draw {kind}: {exc}") from None
            say(str(written[-1]))
    return written


def render_files(paths: Sequence[str | os.PathLike], kinds: Sequence[str] | None = None,
                 out_dir: str | os.PathLike | None = None, fmt: str = "png", animation_format: str = "gif",
                 echo: Callable[[str], None] | None = None, animation: dict | None = None) -> list[Path]:
    """:func:`load_results` then :func:`render`."""
    return render(load_results(paths), kinds, out_dir, fmt, animation_format, echo, animation)
