"""copwalk push: push-recovery curves, the largest impulse survived against the phase of the push."""

from __future__ import annotations

import time

import click

from copwalk.cli.common import config_options, load_or_exit
from copwalk.cli.pool import (curve_option, curve_sets, guard, parse_curves, pool_map, result_options,
                              save_and_report, workers_option)



@click.command("push")
@config_options
@curve_option(("1", "2:2", "2:20"))
@workers_option
@result_options("push", "Print one JSON object per curve list instead of text.")
def push(config, sets, curves, workers, output, no_save, force, quiet, verbose, as_json):
    """Push recovery on the cycle: for each phase s of a step (push.phases in [push.margin, 1 - margin]),
    bisect on the outcome for the largest impulse on push.point (hip or torso) that the walk survives
    (push.recovery_steps more steps), forward and backward, for each --curve.

    Examples: `copwalk push`; `copwalk push --curve 1 --set push.point=torso --set push.phases=50`.
    """
    cfg = load_or_exit(config, sets)
    guard("push", cfg, output, no_save, force)  # before any work
    from copwalk.analysis.push import push_curve
    from copwalk.storage.robustness import write_push

    cases = [load_or_exit(config, tuple(sets) + curve_sets(law, kvs)) for law, kvs in parse_curves(curves)]
    t0 = time.perf_counter()
    results = []
    with pool_map(workers) as m:
        for c in cases:
            results.append(push_curve(c, map=m))
    elapsed = time.perf_counter() - t0
    path = save_and_report("push", cfg, output, no_save, write_push, results, as_json, "curves", elapsed)
    if as_json:
        return
    from copwalk.problem.laws import law_of

    p = cfg.push
    click.echo(f"copwalk push: impulse on the {p.point} at {p.angle:g} deg, survived = {p.recovery_steps} more "
               f"steps, bisection to {p.tolerance:g} N s in [0, {p.max_impulse:g}] N s, {len(results[0].phases)} "
               f"phases, {elapsed:.1f} s")
    from copwalk.analysis.correction import correction_text

    if (corr := correction_text(cfg)) is not None:
        click.echo(f"  correction         {corr}")
    for r in results:
        name = law_of(r.law).name(r)
        click.echo(f"  {name:18s} forward  min {r.forward.min():6.3g} max {r.forward.max():6.3g} N s;  "
                   f"backward min {r.backward.min():6.3g} max {r.backward.max():6.3g} N s")
    if path is not None:
        click.echo(f"  written            {path}")
