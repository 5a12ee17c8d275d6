"""Parameter sweeps: a spec of axes over dotted config keys, planned into cells of one registered cell
type, run in chunks through an injected ``map``, assembled by cell index.

>>> from copwalk.sweep import load_spec, run_sweep
>>> spec = load_spec("configs/sweeps/cop-profile.yaml")
>>> run = run_sweep(spec)                          # serial, in memory: run.result is a SweepResult
>>> run.result.grid("mean_speed")                  # (n_start, n_end) array, NaN where no cycle

Modules
-------
* :mod:`copwalk.sweep.registry` — the cell-type registry (:class:`CellType`: fields, outcomes, options,
  run function) and :data:`LABELS`, derived from :class:`copwalk.outcomes.Outcome`;
* :mod:`copwalk.sweep.cells` — the cell types ``poincare``, ``simulate`` and ``basin``;
* :mod:`copwalk.sweep.spec` — the spec (:func:`load_spec`, :class:`SweepSpec`, :class:`Axis`);
* :mod:`copwalk.sweep.result` — :class:`SweepResult`, :class:`ChunkResult`, :class:`MemorySink`;
* :mod:`copwalk.sweep.run` — validation, chunks, :func:`run_sweep` and the maps (contract there).

The HDF5 sink and reader are :mod:`copwalk.storage.sweep`.
"""

from __future__ import annotations

from copwalk.sweep import cells as _cells  # noqa: F401  (registers the cell types)
from copwalk.sweep.registry import CELLS, FIELDS, LABELS, CellType, Field, Option, cell_type, register
from copwalk.sweep.result import PENDING, ChunkResult, MemorySink, SweepResult
from copwalk.sweep.run import (ComputeTask, SweepRun, auto_chunk, compute_chunk, dask_map, executor_map,
                               init_worker, run_sweep, validate_chunk, warm)
from copwalk.sweep.spec import Axis, SweepError, SweepSpec, load_spec, spec_from_dict, spec_from_yaml

ANALYSES = tuple(CELLS)  # the cell types registered by copwalk itself

__all__ = [
    "ANALYSES",
    "Axis",
    "CELLS",
    "CellType",
    "ChunkResult",
    "ComputeTask",
    "FIELDS",
    "Field",
    "LABELS",
    "MemorySink",
    "Option",
    "PENDING",
    "SweepError",
    "SweepResult",
    "SweepRun",
    "SweepSpec",
    "auto_chunk",
    "cell_type",
    "compute_chunk",
    "dask_map",
    "executor_map",
    "init_worker",
    "load_spec",
    "register",
    "run_sweep",
    "spec_from_dict",
    "spec_from_yaml",
    "validate_chunk",
    "warm",
]
