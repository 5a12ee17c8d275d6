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
