"""copwalk sweep: a grid of configurations, each cell analysed (poincare, simulate or basin), resumable."""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import click

from copwalk.cli.common import (ConfigFailure, config_options, force_option, json_option, load_or_exit,
                                max_memory_option, notes, output_option, verbosity_options)

SCHEDULER_SCHEMES = ("tcp", "tls", "ucx", "ws", "wss", "inproc")


def check_scheduler(address: str) -> str:
    """A Dask scheduler address ``[tcp://]HOST:PORT`` (or another scheme of distributed), or exit 2."""
    import re

    m = re.fullmatch(r"(?:([a-z]+)://)?(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+)(?::([0-9]{1,5}))?/?", address.strip())
    ok = m is not None and (m.group(1) in (None, *SCHEDULER_SCHEMES)) and (m.group(1) or m.group(3))
    if ok and m.group(3) is not None and not 0 < int(m.group(3)) < 65536:
        ok = False
    if not ok:
        raise ConfigFailure(f"--scheduler {address}: not a scheduler address; expected SCHEME://HOST:PORT with "
                            f"SCHEME one of {', '.join(SCHEDULER_SCHEMES)}, e.g. tcp://10.0.0.5:8786")
    return address.strip()


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class _Progress:
    """tqdm bars (validation, then computation) on a terminal; nothing otherwise."""

    def __init__(self, enabled: bool, name: str):
        self.enabled = enabled
        self.name = name
        self.bar = None
        self.phase = None

    def __call__(self, phase: str, done: int, total: int) -> None:
        if not self.enabled:
            return
        if phase != self.phase:
            self.close()
            from tqdm import tqdm

            self.phase = phase
            desc = f"{self.name}: {'validating' if phase == 'validate' else 'computing'}"
            self.bar = tqdm(total=total, desc=desc, unit="cell", dynamic_ncols=True, file=sys.stderr,
                            smoothing=0.1)
        self.bar.n = done
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _summary_line(result, run, output: Path, elapsed: float, where: str) -> str:
    from copwalk.outcomes import NOT_RUN

    counts = result.counts()
    labels = ", ".join(f"{name} {n}" for name, n in counts.items())
    for name in (o.label for o in NOT_RUN):  # always shown, 0 included
        if name not in counts:
            labels += f", {name} 0"
    already = run.n_cells - run.n_todo if run is not None else result.n_cells
    now = run.n_todo if run is not None else 0
    resumed = f" ({already} already done)" if already else ""
    return (f"copwalk sweep {result.name}: {result.n_cells} cells, {now} computed now{resumed}: {labels}; "
            f"{elapsed:.1f} s{where} -> {output}")


@click.command("sweep")
@click.argument("spec_path", metavar="SPEC", type=click.Path(path_type=Path))
@config_options
@output_option(help="HDF5 file to write (default results/<spec name>.h5). An existing file of the same "
                    "spec is resumed; anything else is refused unless --force.")
@click.option("--workers", type=click.IntRange(min=1), default=None, metavar="N",
              help="Worker processes (default: every core of this machine). 1 runs in this process.")
@click.option("--resume", is_flag=True,
              help="Only resume: fail if the output file does not exist (rerunning without --resume also "
                   "resumes an existing file of the same spec).")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="Send the cells to a Dask distributed scheduler (e.g. tcp://10.0.0.5:8786) instead of a "
                   "local process pool. Its workers need copwalk installed in their environment.")
@click.option("--chunk", "chunk_size", type=click.IntRange(min=1), default=None, metavar="N",
              help="Cells per chunk (default: about 0.5 s of work, at least 4 chunks per worker).")
@click.option("--max-cells", type=click.IntRange(min=1), default=None, metavar="N",
              help="Refuse a spec of more than N cells (default 1000000; docs/reliability.md).")
@max_memory_option
@force_option
@verbosity_options
@json_option(help="Print the final summary as one JSON object instead of a line.")
def sweep(spec_path, config, sets, output, workers, resume, scheduler, chunk_size, max_cells, max_memory, force,
          quiet, verbose, as_json):
    """Run a parameter sweep: every cell of a grid of configurations through one analysis.

    SPEC is a YAML sweep file (docs/sweeps.md): a base config, axes over dotted config keys (values,
    linspace or logspace) combined as a product or zipped, and the analysis of each cell: `poincare`
    (fixed point, slope, basin, speed), `simulate` (outcome, steps, final sdot, CoP range) or `basin`
    (full simulations labelled converged / walking / fell_back / took_off / ...).

    Each finished chunk of cells is flushed to the HDF5 file as it arrives, so an interrupted run
    (even killed) loses at most the chunks in flight: run the same command again to compute only the
    missing cells. Results are assembled by cell index, so the file does not depend on --workers,
    --chunk or --scheduler.

    CONFIG and --set KEY=VALUE (optional) give the config the spec's `base` mapping is merged over
    (default: the packaged paper.yaml). The run stops at --max-cells and --max-memory (estimated from
    the spec before anything is allocated).

    Examples: `copwalk sweep configs/sweeps/cop-profile.yaml`; `copwalk sweep my.yaml -o results/my.h5
    --workers 2`; `copwalk sweep my.yaml --scheduler tcp://127.0.0.1:8786`.
    """
    t0 = time.perf_counter()
    from copwalk.analysis import limits
    from copwalk.cli.pool import ClusterLost
    from copwalk.config import ConfigError
    from copwalk.storage import ResultFileError
    from copwalk.storage.safety import check_free_space, check_output_path
    from copwalk.storage.sweep import SweepFileBusy, SweepWriter, file_size
    from copwalk.sweep import SweepError, load_spec, warm

    if scheduler:
        scheduler = check_scheduler(scheduler)
    if scheduler and workers is not None:
        raise click.UsageError("--workers and --scheduler exclude each other (the cluster has its own workers)")
    under = load_or_exit(config, sets) if (config is not None or sets) else None
    max_cells = limits.DEFAULT_MAX_CELLS if max_cells is None else max_cells
    try:
        spec = load_spec(spec_path, under=under, max_values=max_cells)
    except ConfigError as exc:
        raise ConfigFailure(str(exc)) from None
    limits.check_cells(spec.n_cells, max_cells, spec.shape)
    output = output or Path("results") / f"{spec.name}.h5"
    note, detail = notes(quiet, verbose)
    note = (lambda text: None) if quiet else (lambda text: click.echo(f"copwalk sweep: {text}", err=True))  # noqa: E731
    check_output_path(output)
    size = file_size(spec)
    estimate = _estimate(spec, size, workers or (1 if scheduler else _cpu_count()))
    limits.check(estimate, max_memory)
    detail(f"copwalk sweep: {spec.n_cells} cells, a file of {size / 1e6:.3g} MB, about "
           f"{estimate.memory / 1e6:.3g} MB of memory")
    if force and output.exists():
        try:
            SweepWriter(output, spec)
        except SweepFileBusy as exc:  # being written by another process: never removed
            raise click.ClickException(str(exc)) from None
        except ResultFileError:  # not this spec's file: --force replaces it
            note(f"--force: replacing {output}")
            output.unlink()
    try:
        writer = SweepWriter(output, spec, require_existing=resume)
    except SweepFileBusy as exc:
        raise click.ClickException(str(exc)) from None
    except ResultFileError as exc:  # another spec's file, not a sweep file, or --resume without a file
        raise ConfigFailure(str(exc)) from None
    if writer.fresh:
        check_free_space(output, size)
    with writer:
        if not writer.fresh:
            note(f"resuming {output}: {writer.n_done} of {spec.n_cells} cells already done")
        if writer.pending().size == 0:
            result = writer.result()
            _finish(result, None, output, time.perf_counter() - t0, "", as_json)
            return
        try:
            cell_seconds = warm(spec)  # compile in this process before any worker starts (numba #4807)
        except SweepError as exc:
            raise ConfigFailure(str(exc)) from None
        progress = _Progress(enabled=not quiet and sys.stderr.isatty(), name=spec.name)
        try:
            run, where = _run(spec, writer, workers, scheduler, chunk_size, cell_seconds, progress, verbose)
        except ClusterLost as exc:  # exit 1: the environment; the finished chunks are in the file
            progress.close()
            writer.close()
            again = _same_sweep(spec_path, config, sets, output, max_cells, max_memory)
            raise click.ClickException(_lost_line(exc, writer.n_done, spec.n_cells, output, again)) from None
        except SweepError as exc:
            raise ConfigFailure(str(exc)) from None
        except SweepFileBusy as exc:
            raise click.ClickException(str(exc)) from None
        except KeyboardInterrupt:
            progress.close()
            writer.close()
            if output.exists() and writer.n_done:
                text = (f"interrupted; the {writer.n_done} finished cells are in {output}: run the same command "
                        "again to compute the rest")
            elif output.exists():
                text = f"interrupted before any cell was computed; {output} holds no result yet"
            else:
                text = "interrupted while checking the cells, before anything was written; nothing saved"
            click.echo(f"copwalk sweep: {text}", err=True)
            sys.exit(130)
        finally:
            progress.close()
    if run.n_invalid_new:
        note(f"{run.n_invalid_new} cells are invalid configurations, labelled 'invalid' "
             f"(first, {run.first_invalid})")
    from copwalk.outcomes import Outcome

    errors = [(i, m) for i, m in enumerate(run.result.message) if run.result.label(i) == Outcome.ERROR.label]
    if errors:
        i, m = errors[0]
        click.echo(f"copwalk sweep: warning: {len(errors)} cells raised an exception, labelled 'error' "
                   f"(first, cell {i}: {m})", err=True)
    _finish(run.result, run, output, time.perf_counter() - t0, where, as_json)


def _estimate(spec, size: int, workers: int):
    """Memory of a sweep: the file image built in memory and the empty result (about 3 x the file),
    plus one cell's analysis in each worker."""
    from copwalk.analysis import limits

    cell = limits.poincare(spec.base) if spec.analysis == "poincare" else limits.simulate(
        spec.base, steps=max(spec.step_width, 1), record=False)
    return limits.Estimate(3 * size + workers * cell.memory, size,
                           f"{spec.n_cells} cells, {workers} workers, per cell {cell.what}")


def _run(spec, writer, workers, scheduler, chunk_size, cell_seconds, progress, verbose):
    from copwalk.sweep import run_sweep

    if scheduler:
        return _run_dask(spec, writer, scheduler, chunk_size, cell_seconds, progress, verbose)
    workers = workers or _cpu_count()
    if workers == 1:
        run = run_sweep(spec, writer, workers=1, chunk_size=chunk_size, cell_seconds=cell_seconds,
                        progress=progress)
        return run, " in 1 process"
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    from copwalk.sweep import executor_map, init_worker

    # spawn: fresh interpreters that import numba after init_worker set NUMBA_NUM_THREADS=1 and load the
    # kernels that warm() just compiled into the cache
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=context, initializer=init_worker,
                             initargs=(spec.analysis, os.getpid())) as pool:
        try:
            run = run_sweep(spec, writer, map=executor_map(pool), workers=workers, chunk_size=chunk_size,
                            cell_seconds=cell_seconds, progress=progress)
        except BrokenProcessPool as exc:
            raise click.ClickException(f"a worker process died ({exc}); the finished cells are saved, run the "
                                       "same command again to resume (with --workers 1 to see the failing cell)")
    return run, f" on {workers} workers"


def _run_dask(spec, writer, address, chunk_size, cell_seconds, progress, verbose):
    from copwalk.cli.pool import dask_client
    from copwalk.sweep import dask_map, init_worker, run_sweep, warm

    with dask_client(address, verbose) as client:
        client.run(init_worker, spec.analysis)
        names = sorted(client.nthreads())
        for w in names:  # one worker at a time loads (or compiles) the kernels: no concurrent cache builds
            client.run(warm, spec, workers=[w])
        threads = sum(client.nthreads().values())
        run = run_sweep(spec, writer, map=dask_map(client), workers=threads, chunk_size=chunk_size,
                        cell_seconds=cell_seconds, progress=progress)
    return run, f" on the Dask cluster {address} ({threads} threads)"


def _same_sweep(spec_path, config, sets, output, max_cells, max_memory) -> list[str]:
    """The arguments that name this sweep's file and spec again (not its pool: the one that failed)."""
    from copwalk.analysis import limits

    return ["copwalk", "sweep", str(spec_path), *([str(config)] if config is not None else []),
            *[a for kv in sets for a in ("--set", kv)], "-o", str(output),
            *(["--max-cells", str(max_cells)] if max_cells != limits.DEFAULT_MAX_CELLS else []),
            *(["--max-memory", str(max_memory)] if max_memory is not None else [])]


def _lost_line(lost, n_done: int, n_cells: int, output: Path, again: list[str]) -> str:
    """One line for a lost Dask scheduler: which, what the file holds, and the command that continues."""
    import shlex

    if output.exists():  # created once validation ended: --resume continues it
        saved, verb = f"{n_done} of {n_cells} cells are saved in {output}", "continue"
        again = again + ["--resume"]
    else:
        saved, verb = f"nothing is saved yet ({output} not created)", "start again"
    command = " ".join(shlex.quote(a) for a in again)
    return (f"lost the Dask scheduler {lost.address} mid-sweep ({lost.reason}); {saved}; {verb} with: "
            f"{command} (on this machine; add --scheduler ADDRESS for a cluster)")


def _finish(result, run, output, elapsed, where, as_json) -> None:
    if as_json:
        out = result.summary()
        out.update(output=str(output), wall_seconds=elapsed, computed=run.n_todo if run is not None else 0)
        if run is not None:
            out.update(workers=run.workers, chunk_size=run.chunk_size, chunks=run.n_chunks,
                       validate_seconds=run.validate_seconds, compute_seconds=run.compute_seconds,
                       cell_seconds=run.cell_seconds, overhead=run.overhead if run.cell_seconds > 0 else None)
        click.echo(json.dumps(out))
    else:
        click.echo(_summary_line(result, run, output, elapsed, where))
