"""copwalk mfpt: the mean first-passage time on rough ground, from a Markov chain over sdot."""

from __future__ import annotations

import math
import time

import click

from copwalk.cli.common import config_options, load_or_exit
from copwalk.cli.pool import (curve_option, curve_sets, guard, parse_curves, pool_map, result_options,
                              save_and_report, workers_option)



@click.command("mfpt")
@config_options
@curve_option(("1",))
@click.option("--sigma", "sigmas", multiple=True, type=click.FloatRange(min=0.0), metavar="M",
              help="terrain.sigma values (m; repeatable); the distribution becomes normal unless the config "
                   "sets one. Default: the config's terrain.")
@click.option("--monte-carlo", "walks", type=click.IntRange(min=0), default=0, metavar="N",
              help="Also run N walks per chain (up to mfpt.mc_steps steps each; of mfpt.model) to cross-check.")
@workers_option
@result_options("mfpt", "Print one JSON object instead of text.")
def mfpt(config, sets, curves, sigmas, walks, workers, output, no_save, force, quiet, verbose, as_json):
    """Mean first-passage time (steps before a fall) on ground whose foothold heights are i.i.d.
    (terrain section), for each --curve and --sigma: a Markov chain over sdot at mid-step
    (mfpt.bins bins plus an absorbing fallen state) from one-step full-order simulations over the
    terrain distribution; MFPT = 1 / (1 - lambda_2), the expected steps to failure from each bin and
    the quasi-stationary distribution. --monte-carlo N cross-checks with N full-order walks.
    With `--set mfpt.model=reduced` (and `--set control.correction=bezier`, control.blend <=
    mfpt.section) the transitions and the walks are the reduced model's (docs/robustness.md).

    Examples: `copwalk mfpt --sigma 0.005 --sigma 0.01`; `copwalk mfpt --curve 1 --curve 2:20 --sigma 0.01
    --monte-carlo 1000 --workers 2`.
    """
    cfg = load_or_exit(config, sets)
    from copwalk.analysis.correction import section_problem
    from copwalk.cli.common import ConfigFailure

    if (why := section_problem(cfg)) is not None:
        raise ConfigFailure(why)
    _refuse_reduced(cfg)
    guard("mfpt", cfg, output, no_save, force)  # before any work
    from copwalk.analysis.mfpt import mfpt as run_mfpt
    from copwalk.storage.robustness import write_mfpt

    dist = () if cfg.terrain.distribution != "flat" else ("terrain.distribution=normal",)
    sigma_sets = [dist + (f"terrain.sigma={s!r}",) for s in sigmas] or [()]
    cases = [load_or_exit(config, tuple(sets) + curve_sets(law, kvs) + ss)
             for law, kvs in parse_curves(curves) for ss in sigma_sets]
    t0 = time.perf_counter()
    results = []
    with pool_map(workers) as m:
        for c in cases:
            t1 = time.perf_counter()
            results.append(run_mfpt(c, map=m, monte_carlo_walks=walks))
            if not as_json:
                click.echo(_line(results[-1], time.perf_counter() - t1))
    elapsed = time.perf_counter() - t0
    path = save_and_report("mfpt", cfg, output, no_save, write_mfpt, results, as_json, "chains", elapsed)
    if not as_json and path is not None:
        click.echo(f"  written {path} ({elapsed:.1f} s)")


def _refuse_reduced(cfg) -> None:
    """mfpt.model=reduced only where the reduced model is the full-order motion: one line, exit 2."""
    if cfg.mfpt.model == "reduced":
        from copwalk.cli.common import ConfigFailure
        from copwalk.problem.rough import refusal_of

        why = refusal_of(cfg)
        if why:
            raise ConfigFailure(f"{cfg.source}: {why[0]}: {why[1]}")


def _line(r, seconds: float) -> str:
    from copwalk.problem.laws import law_of

    name = law_of(r.law).name(r, sep=" ")
    mf = f"> {r.resolvable_bound:.3g} (above the resolvable bound)" if r.above_bound else f"{r.mfpt:.5g}"
    if r.config_yaml and "model: reduced" in r.config_yaml:  # (mfpt.model is left out at its default)
        name += " (reduced)"
    text = (f"{name:16s} {r.distribution} sigma {r.sigma * 1000:g} mm, restart {r.restart}: MFPT {mf} steps, "
            f"from the cycle {r.start_expected_steps:.5g}; stationary sdot {r.stationary_mean:.5g} "
            f"(cycle {r.cycle_sdot0:.5g}) 1/s; {len(r.centres)} bins, {seconds:.1f} s")
    from copwalk.analysis.correction import correction_of

    kind, blend = correction_of(r.config_yaml)
    if kind != "none":
        text += f"; correction {kind}, s_c = {blend:g}"
    modes = r.failure_modes()
    if modes:
        text += "; failures " + ", ".join(f"{k} {v:.0%}" for k, v in modes.items())
    mean, se, cens = r.monte_carlo_estimate()
    if len(r.mc_steps):
        lo, hi = mean - 1.96 * se, mean + 1.96 * se
        inside = "inside" if lo <= r.start_expected_steps <= hi else "OUTSIDE"
        text += (f"\n{'':16s} Monte Carlo {len(r.mc_steps)} walks: {mean:.5g} +- {se:.3g} steps (95 % CI "
                 f"[{lo:.5g}, {hi:.5g}], chain {inside}); {cens} censored at {r.mc_max_steps}")
        if cens:
            text += " (the mean is then a lower bound)"
    return text if math.isfinite(seconds) else text
