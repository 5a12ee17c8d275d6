"""Running a sweep: every pending cell validated, then computed in chunks through an injected ``map``,
the chunks assembled by cell index into a sink.

* Every pending cell's config is validated (with its :class:`copwalk.problem.Problem`) before any
  analysis runs. An invalid one is a labelled ``invalid`` cell with the config's one-line message; a
  spec in which *every* cell is invalid is refused (:class:`SweepError`).
* Failure is data: each cell ends with an :class:`copwalk.outcomes.Outcome` of its cell type
  (:mod:`copwalk.sweep.registry`). A cell whose analysis raises (a bug) is labelled ``error`` with the
  exception's message, and the sweep goes on.
* Parallelism is injected: :func:`run_sweep` takes any ``map(fn, iterable)`` that yields ``fn(item)``
  for every item, in any order (``builtins.map``, :func:`executor_map` of a process pool,
  :func:`dask_map` of a Dask client). Chunks carry their cell indices and results are assembled by
  index, so the datasets do not depend on the map, the number of workers or the chunk size.
* Results go to a *sink* (:class:`MemorySink`, or :class:`copwalk.storage.sweep.SweepWriter` for an
  HDF5 file), written chunk by chunk as they arrive, only by the calling process.
"""

from __future__ import annotations

import builtins
import importlib
import math
import os
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from copwalk.config import Config, ConfigError, config_hash, with_overrides
from copwalk.threads import one_blas_thread
from copwalk.outcomes import NoCycleError, Outcome
from copwalk.sweep.registry import CELLS, empty_values
from copwalk.sweep.result import ChunkResult, MemorySink, SweepResult
from copwalk.sweep.spec import SweepError, SweepSpec, apply_overrides

MESSAGE_BYTES = 255  # a cell's message is cut to this many UTF-8 bytes (the file stores S256)


def end_with_parent(parent: int, poll: float = 0.5) -> None:
    """Make this process end when process ``parent`` dies, even by SIGKILL: on Linux the kernel sends
    SIGTERM (prctl PR_SET_PDEATHSIG); everywhere a daemon thread checks ``getppid()`` every ``poll`` s."""
    import sys
    import threading

    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGTERM), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover (no libc prctl)
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)

    def watch():
        while True:
            time.sleep(poll)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="copwalk-parent-watch", daemon=True).start()


def init_worker(analysis: str | None = None, parent: int | None = None) -> None:
    """Pool initializer: end with the ``parent`` process (pid) if given (no orphans after a kill -9 of
    the sweep); one numba thread per worker, set before numba is imported in the process, and one BLAS
    thread unless the user set a count (copwalk.threads); then import the modules of
    ``analysis`` so that the first chunk does not pay for it."""
    if parent is not None:
        end_with_parent(parent)
    os.environ["NUMBA_NUM_THREADS"] = "1"
    one_blas_thread()
    if analysis is not None:
        for module in CELLS[analysis].modules:
            importlib.import_module(module)


def _message(text: str) -> str:
    """One line, at most MESSAGE_BYTES of UTF-8 (never cutting a character)."""
    text = " ".join(str(text).split())
    raw = text.encode("utf-8")
    if len(raw) <= MESSAGE_BYTES:
        return text
    return raw[: MESSAGE_BYTES - 3].decode("utf-8", "ignore") + "..."


def _describe_exception(exc: BaseException) -> str:
    frames = traceback.extract_tb(exc.__traceback__)
    where = ""
    if frames:
        last = frames[-1]
        where = f" (at {Path(last.filename).name}:{last.lineno} in {last.name})"
    return _message(f"{type(exc).__name__}: {exc}{where}")


def validate_chunk(task) -> list[tuple[int, Config | None, str, Outcome | None, str]]:
    """[(index, config or None, config hash, None | INVALID | ERROR, message)] for a chunk."""
    base, source, cells = task
    out = []
    for i, overrides in cells:
        try:
            cfg = apply_overrides(base, f"{source}[cell {i}]", overrides)
            from copwalk.problem import Problem

            Problem.from_config(cfg)  # the physical checks (an admissible path) make a cell valid too
            out.append((i, cfg, config_hash(cfg), None, ""))
        except ConfigError as exc:  # stored without the source, so the file does not depend on where the spec is
            out.append((i, None, "", Outcome.INVALID,
                        _message(f"{exc.key}: {exc.problem}" if exc.key else exc.problem)))
        except Exception as exc:  # noqa: BLE001 (a bug in validation: recorded, the sweep goes on)
            out.append((i, None, "", Outcome.ERROR, _describe_exception(exc)))
    return out


@dataclass(frozen=True)
class ComputeTask:
    """A chunk of cells for a worker, with what their run function reads (options and width)."""

    analysis: str
    options: tuple[tuple[str, Any], ...]  # the spec's options of the cell type
    width: int  # columns of the per-step fields
    cells: tuple  # ((index, Config, hash), ...)

    def option(self, name: str):
        return dict(self.options)[name]



def compute_chunk(task: ComputeTask) -> ChunkResult:
    """Run a chunk of cells (top-level, so process pools and Dask can pickle it)."""
    cell = CELLS[task.analysis]
    k = len(task.cells)
    values = empty_values(cell.fields, k, task.width)
    status = np.empty(k, dtype=np.int8)
    hashes, messages = [], []
    cell_seconds = np.empty(k)
    for n, (i, cfg, h) in enumerate(task.cells):
        t0 = time.perf_counter()
        msg = ""
        try:
            try:
                outcome, vals = cell.run(cfg, task)
            except NoCycleError:
                outcome, vals = Outcome.NO_CYCLE, {}
            code = cell.code(outcome)
            for name, v in vals.items():
                values[name][n] = v
        except Exception as exc:  # noqa: BLE001 (a bug: recorded with its message, the sweep goes on)
            code = cell.code(Outcome.ERROR)
            msg = _describe_exception(exc)
            for f in cell.fields:  # nothing half-written for a cell that raised
                values[f.name][n] = f.fill
        cell_seconds[n] = time.perf_counter() - t0
        status[n] = code
        hashes.append(h)
        messages.append(msg)
    return ChunkResult(np.array([c[0] for c in task.cells], dtype=np.int64), status, hashes, messages, values,
                       float(cell_seconds.sum()), cell_seconds)


def _not_run_chunk(spec: SweepSpec, rows: list[tuple[int, Outcome, str]]) -> ChunkResult:
    """Invalid (or validation-error) cells as a chunk: label and message, every value at its fill."""
    rows = sorted(rows)
    k = len(rows)
    values = empty_values(spec.fields, k, spec.step_width)
    return ChunkResult(np.array([r[0] for r in rows], dtype=np.int64),
                       np.array([spec.cell_type.code(r[1]) for r in rows], dtype=np.int8),
                       [""] * k, [r[2] for r in rows], values)


# ---------------------------------------------------------------------------------------------------
# running


def executor_map(executor) -> Callable[[Callable, Iterable], Iterator]:
    """A map over a ``concurrent.futures`` executor that yields results as they complete."""
    from concurrent.futures import as_completed

    def _map(fn, items):
        futures = [executor.submit(fn, item) for item in items]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    return _map


def dask_map(client) -> Callable[[Callable, Iterable], Iterator]:
    """A map over a ``dask.distributed.Client`` that yields results as they complete."""
    from distributed import as_completed

    def _map(fn, items):
        futures = client.map(fn, list(items), pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            # a lost scheduler's futures are cancelled already; cancel() on a closed client would raise
            # ClosedClientError over the real cause, and on a reconnecting one queue stale messages
            if client.status == "running":
                client.cancel(futures)

    return _map


def warm(spec: SweepSpec) -> float:
    """Compile (or load from numba's cache) every kernel the analysis uses, in this process, before any
    worker starts (numba issue 4807); returns the measured seconds of one base cell (for chunk sizes)."""
    from copwalk.problem.laws import LAWS

    base = spec.base
    cell = spec.cell_type
    cells: list[Config] = []
    for law in LAWS:
        try:
            cells.append(with_overrides(base, {"control.law": law}))
        except ConfigError:
            pass
    options, scale = cell.warm(spec) if cell.warm is not None else ({}, 1.0)
    task = ComputeTask(spec.analysis, tuple({**dict(spec.options), **options}.items()), max(spec.step_width, 1), ())
    for module in cell.modules:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise SweepError(spec.source, "analysis", f"{spec.analysis} needs {module}, which cannot be "
                                                      f"imported: {exc}") from None
    reset = cell.reset or (lambda: None)
    for cfg in cells:  # first calls: compilation or cache load
        try:
            cell.run(cfg, task)
        except Exception:  # noqa: BLE001 (the cells themselves will report it)
            pass
    reset()
    t0 = time.perf_counter()
    try:
        cell.run(base, task)
    except Exception:  # noqa: BLE001
        pass
    seconds = time.perf_counter() - t0
    reset()
    return seconds * scale  # timed on the cheaper options, scaled to a cell's cost


def auto_chunk(n: int, workers: int, cell_seconds: float, target_seconds: float = 0.5) -> int:
    """Cells per chunk: about ``target_seconds`` of work (so the per-chunk cost is small beside it), but
    at least 4 chunks per worker so that the load balances and the progress moves."""
    if n <= 0:
        return 1
    by_time = max(1, math.ceil(target_seconds / max(cell_seconds, 1e-4)))
    by_balance = max(1, math.ceil(n / (4 * max(workers, 1))))
    return int(min(by_time, by_balance, 2000))


def _chunks(items: list, size: int) -> list[list]:
    return [items[k:k + size] for k in range(0, len(items), size)]


@dataclass
class SweepRun:
    """What :func:`run_sweep` returns: the result and how the run went."""

    result: SweepResult
    n_cells: int
    n_todo: int  # cells that were pending when the run started
    n_invalid_new: int  # cells found invalid by this run
    first_invalid: str  # "cell i: message" of the first of them ("" if none)
    workers: int
    chunk_size: int
    n_chunks: int
    validate_seconds: float
    compute_seconds: float  # wall time of the compute phase
    cell_seconds: float  # sum over the computed cells of their own compute time (in the workers)
    wall_seconds: float
    cell_times: np.ndarray = field(default_factory=lambda: np.zeros(0))  # per computed cell, arrival order

    @property
    def overhead(self) -> float:
        """Cost of scheduling, transfer and writing per cell, relative to the cells' own compute time:
        (workers x compute-phase wall time - sum of cell times) / sum of cell times."""
        if self.cell_seconds <= 0:
            return math.nan
        return (self.workers * self.compute_seconds - self.cell_seconds) / self.cell_seconds


def run_sweep(spec: SweepSpec, sink=None, *, map: Callable = builtins.map, workers: int = 1,  # noqa: A002
              chunk_size: int | None = None, cell_seconds: float | None = None,
              progress: Callable[[str, int, int], None] | None = None) -> SweepRun:
    """Validate the pending cells of ``spec``, then compute them in chunks through ``map``.

    ``sink``: where results go (default a :class:`MemorySink`); its ``pending()`` says which cells to run
    (a resumed file: only the missing ones). ``workers`` only sizes the chunks (:func:`auto_chunk`, with
    ``cell_seconds`` from :func:`warm` if given). ``progress(phase, done, total)`` is called as chunks
    arrive, phase ``"validate"`` or ``"compute"``. Raises :class:`SweepError` if every cell of a fresh
    sweep is invalid.
    """
    t_start = time.perf_counter()
    sink = sink if sink is not None else MemorySink(spec)
    todo = [int(i) for i in sink.pending()]
    report = progress or (lambda phase, done, total: None)

    # 1. validate every pending cell before any work (in chunks through the same map)
    vsize = max(1, min(200, math.ceil(len(todo) / (4 * max(workers, 1))))) if todo else 1
    vtasks = [(spec.base, spec.source, [(i, spec.overrides(i)) for i in part]) for part in _chunks(todo, vsize)]
    runnable: list[tuple[int, Config, str]] = []
    not_run: list[tuple[int, Outcome, str]] = []
    report("validate", 0, len(todo))
    seen = 0
    for out in map(validate_chunk, vtasks):
        for i, cfg, h, outcome, msg in out:
            if cfg is None:
                not_run.append((i, outcome, msg))
            else:
                runnable.append((i, cfg, h))
        seen += len(out)
        report("validate", seen, len(todo))
    runnable.sort(key=lambda c: c[0])
    not_run.sort()
    t_valid = time.perf_counter()
    if todo and not runnable and len(todo) == spec.n_cells:
        i, _, msg = not_run[0]
        raise SweepError(spec.source, "axes", f"every one of the {spec.n_cells} cells is invalid, "
                                              f"first (cell {i}): {msg}")
    first_invalid = next((f"cell {i}: {m}" for i, o, m in not_run if o == Outcome.INVALID), "")
    n_invalid = sum(1 for r in not_run if r[1] == Outcome.INVALID)

    # 2. compute the runnable cells in chunks; write each chunk as it arrives
    sink.begin()
    if not_run:
        sink.write(_not_run_chunk(spec, not_run))
    if chunk_size is None:
        chunk_size = auto_chunk(len(runnable), workers, cell_seconds if cell_seconds else 0.03)
    width = max(spec.step_width, 1) if any(f.per_step for f in spec.fields) else 0
    tasks = [ComputeTask(spec.analysis, spec.options, width, tuple(part))
             for part in _chunks(runnable, chunk_size)]
    done = len(not_run)
    report("compute", done, len(todo))
    t_compute = time.perf_counter()
    cell_sum = 0.0
    times = []
    for chunk in map(compute_chunk, tasks):
        sink.write(chunk)
        cell_sum += chunk.seconds
        times.append(chunk.cell_seconds)
        done += len(chunk.indices)
        report("compute", done, len(todo))
    t_end = time.perf_counter()
    return SweepRun(result=sink.result(), n_cells=spec.n_cells, n_todo=len(todo), n_invalid_new=n_invalid,
                    first_invalid=first_invalid, workers=max(workers, 1), chunk_size=chunk_size,
                    n_chunks=len(tasks),
                    validate_seconds=t_valid - t_start, compute_seconds=t_end - t_compute,
                    cell_seconds=cell_sum, wall_seconds=t_end - t_start,
                    cell_times=np.concatenate(times) if times else np.zeros(0))
