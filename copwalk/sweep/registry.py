"""The registry of sweep cell types: what a cell of each ``analysis`` stores, how it can end, which spec
options it takes and the function that runs it.

A new cell type is one :func:`register` call with its run function (see :mod:`copwalk.sweep.cells`):
the spec parser, the runner, the file writer and reader, the summaries and the figures all ask this
registry. Its labels are derived from :class:`copwalk.outcomes.Outcome`: status code ``i`` of a cell
means ``labels[i]``, the labels of its :attr:`CellType.outcomes` followed by those of
:data:`copwalk.outcomes.NOT_RUN` (``invalid``, ``error``) and of :attr:`CellType.later` (outcomes added
after the cell type's files were first written, so that the stored codes of the others never move).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from copwalk.outcomes import NOT_RUN, Outcome
from copwalk.registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config
    from copwalk.sweep.run import ComputeTask
    from copwalk.sweep.spec import SweepSpec


def is_real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def is_int(v) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, (bool, np.bool_))


@dataclass(frozen=True)
class Field:
    """One per-cell dataset: ``/results/<name>``, float64 (fill NaN) or int64 (fill -1)."""

    name: str
    dtype: str  # "f8" | "i8"
    units: str
    description: str
    per_step: bool = False  # (n_cells, steps) instead of (n_cells,)
    since: str | None = None  # added after a release: a file written before lacks it and still resumes (fill)

    @property
    def fill(self):
        return np.nan if self.dtype == "f8" else -1


def empty_values(fields, k: int, width: int) -> dict[str, np.ndarray]:
    """Every field of ``fields`` for ``k`` cells at its fill value (per-step ones ``width`` wide)."""
    return {f.name: np.full((k, width) if f.per_step else (k,), f.fill, dtype=f.dtype) for f in fields}


@dataclass(frozen=True)
class Option:
    """A top-level spec key that a cell type reads (``steps``, ``converged_tol``).

    ``parse(value)`` returns the canonical value or raises ``ValueError`` with the problem; a key that
    is absent or null takes ``default``. The value is part of the spec's hash.
    """

    name: str
    default: Any
    parse: Callable[[Any], Any]


@dataclass(frozen=True)
class CellType:
    """One kind of sweep cell (the spec's ``analysis``)."""

    name: str
    fields: tuple[Field, ...]
    outcomes: tuple[Outcome, ...]  # what a run can end with (a NoCycleError raised by ``run``: NO_CYCLE)
    run: Callable[["Config", "ComputeTask"], tuple[Outcome, Mapping[str, Any]]]
    options: tuple[Option, ...] = ()
    width: Callable[["SweepSpec"], int] | None = None  # columns of the per-step fields
    modules: tuple[str, ...] = ()  # imported by workers before their first chunk (and checked by warm)
    warm: Callable[["SweepSpec"], tuple[dict, float]] | None = None  # cheaper options, cost factor
    reset: Callable[[], None] | None = None  # forget per-process memos (so that warm times a cold cell)
    heatmap: tuple[str, ...] = ()  # the fields `copwalk plot --kind heatmap` draws, in order
    help: str = ""
    later: tuple[Outcome, ...] = ()  # outcomes added later: coded after NOT_RUN

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(o.label for o in (*self.outcomes, *NOT_RUN, *self.later))

    def code(self, outcome: Outcome) -> int:
        """The status code of ``outcome`` (ValueError if this cell type cannot end with it)."""
        labels = self.labels
        if outcome.label not in labels:
            raise ValueError(f"the {self.name} analysis returned the label {outcome.label!r}, which is not one "
                             f"of {', '.join(labels)}")
        return labels.index(outcome.label)

    def option(self, name: str) -> Option | None:
        return next((o for o in self.options if o.name == name), None)


CELLS: Registry = Registry("sweep cell type")  # {name: CellType}


def register(cell: CellType) -> CellType:
    return CELLS.register(cell.name, cell)


def cell_type(name: str) -> CellType:
    return CELLS[name]


def option_names() -> tuple[str, ...]:
    """Every option of every cell type, in registration order."""
    return tuple(dict.fromkeys(o.name for c in CELLS.values() for o in c.options))


def owners(option: str) -> tuple[str, ...]:
    """The cell types that take ``option``."""
    return tuple(c.name for c in CELLS.values() if c.option(option) is not None)


class _View(Mapping):
    """{analysis: an attribute of its cell type}, read from the registry when asked (so that it lists
    the cell types registered later too)."""

    def __init__(self, attribute: str):
        self._attribute = attribute

    def __getitem__(self, name: str):
        return getattr(CELLS[name], self._attribute)

    def __iter__(self):
        return iter(CELLS)

    def __len__(self) -> int:
        return len(CELLS)


# label vocabulary of each analysis: status code i of a cell means LABELS[analysis][i]
LABELS: Mapping[str, tuple[str, ...]] = _View("labels")
FIELDS: Mapping[str, tuple[Field, ...]] = _View("fields")
