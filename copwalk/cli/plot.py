"""copwalk plot: figures and animations from stored result files, and the paper's Figs. 4-13."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from copwalk.cli.common import json_option, notes, verbosity_options
from copwalk.plots.registry import ANIMATION_FORMATS, FIGURE_FORMATS


class _FrameBar:
    """A tqdm bar of the animation's frames on stderr when it is a terminal (writing a GIF takes seconds)."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.bar = None

    def __call__(self, i: int, n: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=n, desc="copwalk plot: animation", unit="frame", file=sys.stderr)
        self.bar.n = i + 1
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


class PlotFailure(click.ClickException):
    """A result file or plot request that cannot be drawn: ``Error: <message>`` on stderr, exit code 2."""

    exit_code = 2


def _kinds():
    from copwalk.plots.registry import figure_kinds

    return figure_kinds()


class _KindChoice(click.Choice):
    """``click.Choice`` over the registered figure kinds, looked up when a command line is parsed (so
    that building the command imports no plot module)."""

    def __init__(self):
        super().__init__(())

    @property
    def choices(self):
        return tuple(_kinds())

    @choices.setter
    def choices(self, _value):
        pass


class _PlotCommand(click.Command):
    """The help lists the figure kinds of the registry (filled in when the help is shown)."""

    def format_help(self, ctx, formatter):
        kinds = _kinds()
        for param in self.params:
            if param.name == "kinds":
                param.help = ("What to draw (repeatable; default: every kind the files support). "
                              "Choices: " + ", ".join(kinds) + ".")
        lines = ["\b", "Plot kinds (--kind):"] + [f"  {k.name:<11} {k.help}" for k in kinds.values()]
        self.epilog = "\n".join(lines)
        super().format_help(ctx, formatter)


@click.command("plot", cls=_PlotCommand)
@click.argument("results", nargs=-1, metavar="[RESULT.h5 ...]",
                type=click.Path(dir_okay=False, path_type=Path))
@click.option("-d", "--out-dir", "out_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Folder for the figures (default: beside the first result; with --paper, "
                   "results/figures/paper).")
@click.option("--name", default=None, metavar="NAME",
              help="File stem of the figures drawn from several files (default: their stems joined by '+', "
                   "shortened with a hash when too long for a file name).")
@click.option("--dpi", type=click.FloatRange(min=10.0, max=2400.0), default=None, metavar="DPI",
              help="Resolution of raster figures (png; default 100, matplotlib's).")
@click.option("--kind", "kinds", multiple=True, type=_KindChoice(), metavar="KIND",
              help="What to draw (repeatable; default: every kind the files support).")
@click.option("--format", "fmt", type=click.Choice(FIGURE_FORMATS), default="png", show_default=True,
              help="Image format of the figures.")
@click.option("--animation-format", type=click.Choice(ANIMATION_FORMATS), default="gif", show_default=True,
              help="Format of the animation (mp4 needs ffmpeg).")
@click.option("--fps", type=click.FloatRange(min=1.0, max=60.0), default=20.0, show_default=True,
              help="Animation frames per second.")
@click.option("--speed", type=click.FloatRange(min=0.05, max=20.0), default=1.0, show_default=True,
              help="Animation playback speed relative to simulated time (2: twice as fast).")
@click.option("--paper", is_flag=True,
              help="Run the missing analyses of the paper's configurations (results stored in DIR) and "
                   "write its Figs. 4-13 as fig04.png ... fig13.png with an index.html of the captions.")
@verbosity_options
@json_option(help="Print the paths written as one JSON list instead of one per line.")
def plot(results, out_dir, name, dpi, kinds, fmt, animation_format, fps, speed, paper, quiet, verbose, as_json):
    """Draw stored result files: phase planes, return maps, CoP curves, walks, sweeps.

    From a poincare file: the phase plane (s, sdot) with the cycle bold and the admissible region
    shaded (Figs. 5, 8), the return map with its fixed point and basin limits (Figs. 6, 10; several
    poincare files share one plot, e.g. K_vs = 2 and 20), the CoP l(s) of law 2 (Fig. 9). From a
    simulate file: the trunk phase plane, l(t) and sdot(t) (Figs. 7, 11-13), tracking errors, torques,
    reactions, the reference stick diagram (Fig. 4) and an animated walk. From a sweep file: heat
    maps, outcome maps and multipliers. Nothing is re-simulated. The paths written are printed.

    Examples: `copwalk plot results/poincare-law1-*.h5`; `copwalk plot k2.h5 k20.h5 --kind return-map`;
    `copwalk plot --paper -d docs/figures`.
    """
    import json

    import matplotlib

    matplotlib.use("Agg")
    from copwalk.storage import ResultFileError

    note, _ = notes(quiet, verbose)
    written: list[str] = []
    show = (lambda p: written.append(str(p))) if as_json else (lambda p: click.echo(str(p)))  # noqa: E731
    if paper:
        if results or kinds:
            raise PlotFailure("--paper takes no RESULT files and no --kind (it draws Figs. 4-13)")
        from copwalk.paper import make_paper_figures

        target = out_dir or Path("results") / "figures" / "paper"
        try:
            figures = make_paper_figures(target, fmt=fmt, echo=note)  # progress notes on stderr
        except ResultFileError as exc:
            raise PlotFailure(str(exc)) from None
        for path in figures.values():  # the paths written on stdout, as for result files
            show(path)
        show(target / "index.html")
    else:
        if not results:
            raise PlotFailure("give one or more RESULT.h5 files (or --paper)")
        from copwalk.plots.render import PlotError, render_files

        try:
            bar = _FrameBar(enabled=not quiet and sys.stderr.isatty())
            render_files(results, kinds or None, out_dir, fmt, animation_format, echo=show,
                         animation={"fps": fps, "speed": speed, "progress": bar}, name=name, dpi=dpi)
        except (ResultFileError, PlotError) as exc:
            raise PlotFailure(str(exc)) from None
        finally:
            bar.close()
    if as_json:
        click.echo(json.dumps(written))
