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

from copwalk.plots.registry import ANIMATION_FORMATS, FIGURE_FORMATS, FigureKind, figure_kinds


class PlotError(ValueError):
    """A plot request that cannot be met (a kind that needs another result kind, a bad format, ...)."""


@dataclass(frozen=True)
class Loaded:
    path: Path
    kind: str  # "poincare", "simulate", "toe-simulate" (a toe-roll run's simulate file), "sweep", ...
    result: object

    @property
    def stem(self) -> str:
        return self.path.stem


def load_results(paths: Sequence[str | os.PathLike]) -> list[Loaded]:
    """Read every file (``ResultFileError`` naming the file and the missing dataset on failure)."""
    from copwalk.storage import ResultFileError, read_result, result_kind

    out = []
    for p in paths:
        path = Path(p)
        kind = result_kind(path)
        try:
            result = read_result(path)
        except KeyError as exc:  # h5py's "object 'x' doesn't exist" from a reader that does not check
            text = str(exc).strip("\"'")
            raise ResultFileError(f"{path}: {kind} file is missing a dataset or group: {text}") from None
        # a result may be drawn as its own kind: a toe-roll run's simulate file is a "toe-simulate"
        out.append(Loaded(path, getattr(result, "plot_kind", kind), result))
    return out


def default_kinds(item: Loaded) -> tuple[str, ...]:
    """The kinds drawn for ``item`` when no --kind is given."""
    return tuple(name for name, k in figure_kinds().items() if k.is_default(item))


def _figure_of(drawn):
    """The Figure of what a plot function returned (an Axes, or an array of them)."""
    if hasattr(drawn, "savefig"):
        return drawn
    if hasattr(drawn, "figure"):
        return drawn.figure
    return _figure_of(list(getattr(drawn, "flat", drawn))[0])


def _temporary(path: Path) -> Path:
    """A hidden name beside ``path`` with its suffix (matplotlib picks the writer by it)."""
    return path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")


def _replace(tmp: Path, path: Path) -> None:
    """Move a complete figure into place (fsynced first), or remove it."""
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _save(fig, path: Path, dpi: float | None = None) -> Path:
    """Write ``fig`` to a temporary file beside ``path``, renamed into place when complete: a failure
    never leaves a partial figure under the name."""
    import matplotlib.pyplot as plt

    from copwalk.plots.style import style

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    try:
        with style():
            fig.savefig(tmp, format=path.suffix.lstrip("."), **({"dpi": dpi} if dpi else {}))
        _replace(tmp, path)
    finally:
        plt.close(fig)
        tmp.unlink(missing_ok=True)
    return path


def _unknown(name: str) -> PlotError:
    return PlotError(f"unknown plot kind {name!r} (known: {', '.join(figure_kinds())})")


def _plan(items: Sequence[Loaded], kinds: Sequence[str] | None) -> list[tuple[FigureKind, list[Loaded]]]:
    """(kind, the results it draws) in the order of the registry (default) or of ``kinds``."""
    registry = figure_kinds()
    if not kinds:
        plan = [(k, [it for it in items if k.is_default(it)]) for k in registry.values()]
        return [(k, takers) for k, takers in plan if takers]
    unknown = [k for k in kinds if k not in registry]
    if unknown:
        raise _unknown(unknown[0])
    plan = []
    for name in dict.fromkeys(kinds):
        kind = registry[name]
        takers = [it for it in items if it.kind in kind.reads]
        if not takers:
            need = " or ".join(kind.reads)
            have = ", ".join(f"{it.path.name} ({it.kind})" for it in items)
            raise PlotError(f"--kind {name} needs a {need} file; given {have}")
        plan.append((kind, takers))
    return plan


NAME_BYTES = 200  # a figure's stem stays under this many bytes (file names are limited to 255)


def figure_stem(takers: Sequence[Loaded], name: str | None = None) -> str:
    """The stem of a figure's file: ``name`` if given, else the results' stems joined by '+', or, if
    that would be too long for a file name, the first stem, the count of the others and a hash."""
    if name:
        return name
    stem = "+".join(it.stem for it in takers)
    if len(stem.encode()) <= NAME_BYTES:
        return stem
    import hashlib

    digest = hashlib.sha256(stem.encode()).hexdigest()[:8]
    head = takers[0].stem.encode()[: NAME_BYTES - 40].decode("utf-8", "ignore")
    return f"{head}+{len(takers) - 1}-more-{digest}"


def _draw(kind: FigureKind, takers: list[Loaded], out: Path, fmt: str, animation_format: str,
          animation: dict | None, name: str | None = None, dpi: float | None = None) -> Path:
    """Draw one figure (of every taker if the kind combines them, else of the one taker) to its file."""
    stem = figure_stem(takers, name if kind.combine else None)
    if kind.animated:
        path = out / f"{stem}-{kind.name}.{animation_format}"
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = _temporary(path)
        try:
            kind.draw(takers[0].result, tmp, **(animation or {}))
            _replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
        return path
    drawn = kind.draw([it.result for it in takers] if kind.combine else takers[0].result)
    return _save(_figure_of(drawn), out / f"{stem}-{kind.name}.{fmt}", dpi)


def render(items: Sequence[Loaded], kinds: Sequence[str] | None = None, out_dir: str | os.PathLike | None = None,
           fmt: str = "png", animation_format: str = "gif",
           echo: Callable[[str], None] | None = None, animation: dict | None = None,
           name: str | None = None, dpi: float | None = None) -> list[Path]:
    """Draw ``kinds`` (default: every kind each file supports) of the loaded results; return the paths.

    A kind that combines (the return map) draws every file it reads on one figure, named after all
    their stems; every other kind is one file per result, ``<out_dir>/<result stem>-<kind>.<fmt>``
    (default ``out_dir``: beside the first result). ``animation``: keyword arguments of
    :func:`copwalk.plots.animation.animate_walk` (fps, speed, dpi).
    """
    if fmt not in FIGURE_FORMATS:
        raise PlotError(f"--format {fmt!r}: expected one of {', '.join(FIGURE_FORMATS)}")
    if animation_format not in ANIMATION_FORMATS:
        raise PlotError(f"--animation-format {animation_format!r}: expected one of {', '.join(ANIMATION_FORMATS)}")
    if not items:
        raise PlotError("no result file given")
    out = Path(out_dir) if out_dir is not None else items[0].path.parent
    written: list[Path] = []
    say = echo or (lambda _m: None)
    for kind, takers in _plan(items, kinds):
        for group in [takers] if kind.combine else [[it] for it in takers]:
            try:
                written.append(_draw(kind, group, out, fmt, animation_format, animation, name, dpi))
            except (ValueError, RuntimeError) as exc:  # a result this kind cannot show (no series, ...)
                import matplotlib.pyplot as plt

                plt.close("all")
                where = ", ".join(str(it.path) for it in group)
                raise PlotError(f"{where}: cannot draw {kind.name}: {exc}") from None
            say(str(written[-1]))
    return written


def render_files(paths: Sequence[str | os.PathLike], kinds: Sequence[str] | None = None,
                 out_dir: str | os.PathLike | None = None, fmt: str = "png", animation_format: str = "gif",
                 echo: Callable[[str], None] | None = None, animation: dict | None = None,
                 name: str | None = None, dpi: float | None = None) -> list[Path]:
    """:func:`load_results` then :func:`render` (``name``: the stem of figures drawn from several
    files; ``dpi``: raster resolution)."""
    return render(load_results(paths), kinds, out_dir, fmt, animation_format, echo, animation, name, dpi)
