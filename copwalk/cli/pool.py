"""The process pool of the robustness commands (`copwalk push`, `copwalk mfpt`): built here, passed to
the analyses as a ``map`` (copwalk.sweep.executor_map); the kernels are loaded in the parent first."""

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
