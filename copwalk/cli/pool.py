"""The pools the CLI builds and passes to the analyses as a ``map``: the process pool of the robustness
commands (`copwalk push`, `copwalk mfpt`; copwalk.sweep.executor_map, the kernels loaded in the parent
first), and the Dask client of `copwalk sweep --scheduler` (:func:`dask_client`), whose lost scheduler
becomes :class:`ClusterLost` here, at the boundary, rather than in the numerics."""

from __future__ import annotations

import builtins
import contextlib

import click


def parse_curves(curves: tuple[str, ...]) -> list[tuple[int, float | None]]:
    """'1', '2:20' -> [(law, K_vs or None)]."""
    out = []
    for text in curves:
        law, _, kvs = text.partition(":")
        try:
            out.append((int(law), float(kvs) if kvs else None))
        except ValueError:
            raise click.BadParameter(f"{text!r}: expected LAW or LAW:KVS, e.g. 1 or 2:20", param_hint="--curve")
    return out


def curve_sets(law: int, kvs: float | None) -> tuple[str, ...]:
    return (f"control.law={law}",) + ((f"control.kvs={kvs:g}",) if kvs is not None else ())


@contextlib.contextmanager
def pool_map(workers: int):
    """``builtins.map`` for one worker, else a spawned process pool's map (one numba thread each)."""
    if workers <= 1:
        yield builtins.map
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from copwalk.sweep import executor_map, init_worker

    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=init_worker,
                             initargs=(None,)) as pool:
        yield executor_map(pool)


class ClusterLost(Exception):
    """The Dask scheduler at ``address`` went away (or cancelled the work) while cells were running;
    ``reason`` is distributed's word for it (e.g. ``scheduler-connection-lost``)."""

    def __init__(self, address: str, reason: str):
        super().__init__(f"{address}: {reason}")
        self.address = address
        self.reason = reason


def quiet_distributed(verbose: bool) -> None:
    """Silence distributed's loggers unless -v: a lost scheduler is logged there as tracebacks at ERROR
    (its reconnection attempts), and the CLI says it in one line instead. Set here, in the CLI only,
    after distributed is imported (its import installs its logging config)."""
    if verbose:
        return
    import logging

    import distributed  # noqa: F401 (its logging config is set on import; the levels below override it)

    for name in [n for n in logging.root.manager.loggerDict if n == "distributed" or n.startswith("distributed.")]:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


@contextlib.contextmanager
def dask_client(address: str, verbose: bool = False):
    """A ``distributed.Client`` of the scheduler at ``address`` (one line, exit 1, if it cannot be reached);
    a scheduler lost while the block runs (its futures cancelled, its connection closed, a timeout of a
    call to it) raises :class:`ClusterLost`."""
    quiet_distributed(verbose)
    from distributed import Client
    from distributed.client import ClosedClientError, FutureCancelledError, FuturesCancelledError
    from distributed.comm.core import CommClosedError

    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise click.ClickException(f"--scheduler {address}: cannot connect ({' '.join(str(exc).split())})") from None
    lost = None
    try:
        yield client
    except FutureCancelledError as exc:  # the client cancels every future when its scheduler connection drops
        lost = exc.reason
    except FuturesCancelledError as exc:
        lost = "; ".join(sorted({g.reason for g in exc.error_groups}))
    except CommClosedError:  # a call (client.run, nthreads, a result's gather) on the closed connection
        lost = "connection closed"
    except ClosedClientError:  # a call after the client gave up reconnecting (20 s) and closed itself
        lost = "client closed"
    except (OSError, TimeoutError) as exc:
        if client.status == "running":  # the scheduler is there: not its failure (checked before the close)
            raise
        lost = f"client {client.status}: {' '.join(str(exc).split())}"
    finally:
        try:
            client.close(timeout=10)
        except (OSError, TimeoutError):  # closing a client whose scheduler is gone: nothing left to tell it
            if lost is None:
                raise
    if lost is not None:
        raise ClusterLost(address, lost)


def workers_option(f):
    return click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True, metavar="N",
                        help="Worker processes (a process pool; results do not depend on N).")(f)


def curve_option(default: tuple[str, ...]):
    def decorate(f):
        return click.option("--curve", "curves", multiple=True, default=default, show_default=True,
                            metavar="LAW[:KVS]", help="A control law, and law 2's K_vs (repeatable).")(f)
    return decorate


DISK = 20_000_000  # bytes: a push or mfpt file is well under a MB; the margin covers the temporary copy


def result_path(kind: str, cfg, output):
    """-o, else results/<kind>-<hash>.h5."""
    from pathlib import Path

    from copwalk.config import config_hash

    return output or Path("results") / f"{kind}-{config_hash(cfg)[:8]}.h5"


def guard(kind: str, cfg, output, no_save: bool, force: bool) -> None:
    """Before any work: the -o file is ours to replace (or --force), and there is room for it."""
    from copwalk.cli.common import guard_output
    from copwalk.config import config_hash

    if not no_save:
        guard_output(result_path(kind, cfg, output), kind, config_hash(cfg), force, DISK)


def save_and_report(kind: str, cfg, output, no_save: bool, write, results, as_json: bool, key: str,
                    elapsed: float):
    """Write the results with ``write(path, results, yaml, hash)`` unless --no-save; with --json print
    {key: summaries, wall_seconds, output}. Returns the path written (or None)."""
    import json

    from copwalk.config import config_hash, to_yaml

    path = None
    if not no_save:
        path = result_path(kind, cfg, output)
        path.parent.mkdir(parents=True, exist_ok=True)
        write(path, results, to_yaml(cfg), config_hash(cfg))
    if as_json:
        click.echo(json.dumps({key: [r.summary() for r in results], "wall_seconds": elapsed,
                               "output": str(path) if path else None}))
    return path


def result_options(kind: str, json_help: str):
    """-o (default results/<kind>-<hash>.h5), --no-save, --force, -q/-v and --json: the result-file
    options every robustness command takes (parameters output, no_save, force, quiet, verbose, as_json)."""
    from copwalk.cli.common import force_option, json_option, output_option, verbosity_options

    def decorate(f):
        f = json_option(help=json_help)(f)
        f = verbosity_options(f)
        f = force_option(f)
        f = click.option("--no-save", is_flag=True, help="Do not write a result file.")(f)
        return output_option(help=f"HDF5 file to write (default results/{kind}-<hash>.h5).")(f)

    return decorate
