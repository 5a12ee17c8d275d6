"""Sweep results: the per-cell datasets (:class:`SweepResult`), a computed chunk of cells
(:class:`ChunkResult`) and the in-memory sink (:class:`MemorySink`; the file sink is
:class:`copwalk.storage.sweep.SweepWriter`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from copwalk.config import to_yaml
from copwalk.outcomes import Outcome
from copwalk.sweep.registry import Field, empty_values
from copwalk.sweep.spec import Axis, SweepSpec, spec_from_yaml

PENDING = -1  # status code of a cell not computed yet


@dataclass
class SweepResult:
    """The per-cell datasets of a sweep (in memory or read back by :func:`copwalk.storage.sweep.read_sweep`)."""

    name: str
    analysis: str
    combine: str
    axes: tuple[Axis, ...]
    shape: tuple[int, ...]
    labels: tuple[str, ...]
    status: np.ndarray  # int8 (n,), index into labels, -1 pending
    done: np.ndarray  # bool (n,)
    config_hash: np.ndarray  # (n,) str, "" for invalid or pending cells
    message: np.ndarray  # (n,) str, the error or invalid message ("" otherwise)
    coords: np.ndarray  # (n, n_axes) int32
    data: dict[str, np.ndarray]
    fields: tuple[Field, ...]
    spec_yaml: str = ""
    spec_hash: str = ""
    config_yaml: str = ""  # the base config
    source: str = "<memory>"

    @classmethod
    def empty(cls, spec: SweepSpec) -> "SweepResult":
        n = spec.n_cells
        data = empty_values(spec.fields, n, spec.step_width)
        return cls(name=spec.name, analysis=spec.analysis, combine=spec.combine, axes=spec.axes,
                   shape=spec.shape, labels=spec.labels, status=np.full(n, PENDING, dtype=np.int8),
                   done=np.zeros(n, dtype=bool), config_hash=np.full(n, "", dtype=object),
                   message=np.full(n, "", dtype=object), coords=spec.all_coords(), data=data,
                   fields=spec.fields, spec_yaml=spec.to_yaml(), spec_hash=spec.spec_hash,
                   config_yaml=to_yaml(spec.base))

    def apply(self, chunk: "ChunkResult") -> None:
        """Assemble a chunk's cells by index."""
        idx = chunk.indices
        self.status[idx] = chunk.status
        self.config_hash[idx] = chunk.hashes
        self.message[idx] = chunk.messages
        for name, arr in chunk.values.items():
            self.data[name][idx] = arr
        self.done[idx] = True

    @property
    def n_cells(self) -> int:
        return int(self.status.shape[0])

    @property
    def n_done(self) -> int:
        return int(self.done.sum())

    @property
    def complete(self) -> bool:
        return bool(self.done.all())

    @property
    def spec(self) -> SweepSpec:
        return spec_from_yaml(self.spec_yaml, self.source)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def label(self, i: int) -> str:
        code = int(self.status[i])
        return "pending" if code < 0 else self.labels[code]

    def label_array(self) -> np.ndarray:
        """(n,) label of each cell as str ('pending' where not computed)."""
        names = np.array([*self.labels, "pending"], dtype=object)
        return names[np.where(self.status < 0, len(self.labels), self.status)]

    def counts(self) -> dict[str, int]:
        """{label: number of cells}, in vocabulary order, labels with no cell left out."""
        out = {}
        for code, name in enumerate(self.labels):
            n = int((self.status == code).sum())
            if n:
                out[name] = n
        pending = int((self.status < 0).sum())
        if pending:
            out["pending"] = pending
        return out

    def axis_values(self, j: int) -> np.ndarray:
        """(n,) the value of axis ``j`` at each cell (float64 if numeric, else object)."""
        num = self.axes[j].numeric()
        vals = num if num is not None else np.array(self.axes[j].values, dtype=object)
        return vals[self.coords[:, j]]

    def grid(self, name: str) -> np.ndarray:
        """A per-cell dataset (or ``"status"``) shaped like the grid (product: one dimension per axis)."""
        arr = self.status if name == "status" else self.data[name]
        return arr.reshape(self.shape + arr.shape[1:])

    def summary(self) -> dict:
        counts = self.counts()
        return {"name": self.name, "analysis": self.analysis, "cells": self.n_cells, "done": self.n_done,
                "shape": list(self.shape), "axes": [a.name for a in self.axes], "counts": counts,
                "invalid": counts.get(Outcome.INVALID.label, 0), "errors": counts.get(Outcome.ERROR.label, 0),
                "spec_hash": self.spec_hash}


@dataclass
class ChunkResult:
    """The computed cells of one chunk: indices, status codes, per-cell hashes, messages and values."""

    indices: np.ndarray  # int64 (k,), increasing
    status: np.ndarray  # int8 (k,)
    hashes: list[str]
    messages: list[str]
    values: dict[str, np.ndarray]  # every field of the analysis, (k,) or (k, steps)
    seconds: float = 0.0  # compute time of the chunk's cells in the worker
    cell_seconds: np.ndarray = field(default_factory=lambda: np.zeros(0))


class MemorySink:
    """Collects the chunks into a :class:`SweepResult` (no file)."""

    def __init__(self, spec: SweepSpec):
        self.spec = spec
        self._result = SweepResult.empty(spec)
        self.fresh = True

    def pending(self) -> np.ndarray:
        return np.flatnonzero(~self._result.done)

    def begin(self) -> None:
        pass

    def write(self, chunk: ChunkResult) -> None:
        self._result.apply(chunk)

    def result(self) -> SweepResult:
        return self._result

