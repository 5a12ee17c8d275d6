"""The registry of figure kinds (``copwalk plot --kind``): each kind is its plot function with one
:func:`figure_kind` decorator that names it, the result kinds it reads, whether it is drawn by default
and its one line of help.

Importing this module imports nothing heavy. :func:`figure_kinds` imports the plot modules of
:data:`MODULES` (which import numpy, not matplotlib), whose decorators fill :data:`KINDS`; the order
of the kinds is that of the modules and, inside each, of the functions. A new kind is a plot function
with its decorator in one of those modules (a new module is also one line of :data:`MODULES`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from copwalk.registry import Registry

FIGURE_FORMATS = ("png", "pdf", "svg")
ANIMATION_FORMATS = ("gif", "mp4")
# the modules whose functions are figure kinds, in the order of `copwalk plot`'s output
MODULES = ("copwalk.plots.poincare", "copwalk.plots.simulate", "copwalk.plots.animation", "copwalk.plots.stick",
           "copwalk.plots.toe", "copwalk.plots.sweep", "copwalk.plots.stability", "copwalk.plots.robustness", "copwalk.plots.optimize")


@dataclass(frozen=True)
class FigureKind:
    """One kind of figure drawn from result files."""

    name: str
    reads: tuple[str, ...]  # the result kinds it draws ("poincare", "simulate", "sweep")
    draw: Callable  # draw(result) -> axes; combine: draw([results]); animated: draw(result, path, **options)
    help: str
    default: bool | Callable[[Any], bool] = True  # drawn without --kind (a predicate of the loaded result)
    combine: bool = False  # every file it reads on one figure, named after all their stems
    animated: bool = False  # writes its own file in the --animation-format

    def is_default(self, item) -> bool:
        """Whether ``item`` (a :class:`copwalk.plots.render.Loaded`) gets this kind without --kind."""
        if item.kind not in self.reads:
            return False
        return self.default(item) if callable(self.default) else bool(self.default)


KINDS: Registry = Registry("figure kind")  # {name: FigureKind}


def figure_kind(name: str, *, reads: tuple[str, ...], help: str, default: bool | Callable[[Any], bool] = True,
                combine: bool = False, animated: bool = False):
    """Register the decorated plot function as the figure kind ``name``."""

    def register(draw: Callable) -> Callable:
        KINDS.register(name, FigureKind(name, tuple(reads), draw, help, default, combine, animated))
        return draw

    return register


def figure_kinds() -> Registry:
    """Every registered figure kind, by name (importing the plot modules)."""
    for module in MODULES:
        importlib.import_module(module)
    return KINDS


def kinds_help() -> str:
    """One line per kind, for ``copwalk plot --help``."""
    return "\n".join(f"{k.name}: {k.help}" for k in figure_kinds().values())
