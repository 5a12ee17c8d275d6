"""copwalk optimize: design the gait (reference path and CoP profile) under the robot's constraints."""

from __future__ import annotations

import json
from pathlib import Path

import click

from copwalk.cli.common import (ConfigFailure, config_options, force_option, guard_output, json_option, notes,
                                output_option, verbosity_options)

DISK = 20_000_000  # bytes: an optimisation file is a few MB
# Exit status of a run that worked but whose result is not a verified optimum (docs/optimize.md): a
# result, printed and stored like any other, neither bad input (2) nor the environment (1).
EXIT_UNVERIFIED = 3  # a feasible optimum that failed the full-order check (outcome "unverified")
EXIT_INFEASIBLE = 4  # no start ended feasible (outcome "infeasible")

_ROWS = (("J", "J = (1/d) int |Gamma|^2 dt", "{:.6g} N^2 m s"), ("mean_speed", "mean speed", "{:.6g} m/s"),
         ("fixed_point", "sdot_c(1)", "{:.6g} 1/s"), ("slope", "Delta", "{:.6g}"),
         ("basin_min", "basin min", "{:.6g} 1/s"), ("basin_max", "basin max", "{:.6g} 1/s"),
         ("max_torque", "max |Gamma|", "{:.5g} N m"), ("min_rz", "min R_z", "{:.5g} N"),
         ("max_friction", "max |R_x/R_z|", "{:.4g}"), ("min_clearance_margin", "clearance margin", "{:.3g} m"),
         ("gsn", "GSN (reduced)", "{:.5g}"))


def _human(res, cfg, path, written) -> str:
    opt = cfg.optimize
    lines = [f"copwalk optimize: objective {opt.objective}, law {cfg.control.law}, mean speed "
             f"{res.speed:.6g} +- {opt.speed_tol:g} m/s, {len(res.optimisation.design.vars)} free variables "
             f"({', '.join(opt.free)})"]
    for o in res.starts:
        lines.append(f"  start {o.index}          {'feasible' if o.feasible else 'INFEASIBLE'}, objective "
                     f"{o.objective_start:.6g} -> {o.objective:.6g} (scaled), max violation {o.max_violation:.2g}, "
                     f"{o.iterations} iterations, {o.seconds:.1f} s: {o.message}")
    if res.after is None:
        lines.append(f"  no optimum       {res.error}")
    lines.append(f"  {'':16} {'before':>22} {'after':>22}")
    for key, label, fmt in _ROWS:
        b = fmt.format(res.before.summary[key])
        a = fmt.format(res.after.summary[key]) if res.after is not None else "-"
        lines.append(f"  {label:16} {b:>22} {a:>22}")
    if res.after is not None:
        lines.append(f"  active           {', '.join(res.after.active) or 'none'}")
        worst = max(res.after.fine_violations.items(), key=lambda kv: kv[1])
        lines.append(f"  fine re-check    on analysis.grid ({cfg.analysis.grid}) and 4001 clearance points: largest scaled "
                     f"violation {worst[1]:.2g} ({worst[0]})")
        v = res.verification
        lines.append(f"  full-order check {'passed' if v.passed else 'FAILED'}: {v.steps} steps from 1.1 x the cyclic "
                     f"sdot(0), {v.outcome}, converged from step {v.converged_from}, max |torque| "
                     f"{v.max_torque:.4g} N m, max |R_x/R_z| {v.friction_needed:.4g} (mu {opt.mu:g}), CoP in "
                     f"[{v.cop_min:.4g}, {v.cop_max:.4g}] m ({v.message})")
    lines.append(f"  outcome          {res.outcome.label}")
    if written:
        lines.append(f"  config written   {written}")
    if path is not None:
        lines.append(f"  written          {path}")
    return "\n".join(lines)


def _summary(res, path, written) -> dict:
    from copwalk.optimize.report import finite

    return {"objective": res.optimisation.design.opt.objective, "speed": res.speed, "error": res.error,
            "outcome": res.outcome.label,
            "starts": [{"index": o.index, "feasible": o.feasible, "success": o.success, "message": o.message,
                        "objective_start": o.objective_start, "objective": o.objective,
                        "max_violation": o.max_violation, "iterations": o.iterations, "seconds": o.seconds,
                        "values": [float(v) for v in o.values]} for o in res.starts],
            "keys": [v.key for v in res.optimisation.design.vars],
            "before": {k: finite(v) for k, v in res.before.summary.items()},
            "after": None if res.after is None else {k: finite(v) for k, v in res.after.summary.items()},
            "active": None if res.after is None else list(res.after.active),
            "fine_violations": None if res.after is None else res.after.fine_violations,
            "verification": None if res.verification is None else {
                k: getattr(res.verification, k) for k in ("passed", "outcome", "steps", "converged_from",
                                                          "max_torque", "friction_needed", "message")},
            "output": str(path) if path else None, "config_written": str(written) if written else None}


@click.command("optimize")
@config_options
@click.option("--speed", type=click.FloatRange(min=0, min_open=True), default=None, metavar="V",
              help="Required mean speed, m/s (overrides optimize.speed; default: the starting gait's own).")
@click.option("--workers", type=click.IntRange(min=1), default=1, metavar="N",
              help="Processes for the starts (optimize.starts); 1 runs in this process.")
@click.option("--write-config", "write_config", type=click.Path(dir_okay=False, path_type=Path), default=None,
              metavar="FILE", help="Write the optimised gait as a YAML config that every other command accepts; "
                                   "with --speeds, one per member with an optimum, FILE's name with -v<speed> before "
                                   "its suffix (opt.yaml -> opt-v1.2.yaml).")
@click.option("--speeds", default=None, metavar="V1,V2,...",
              help="Continuation: a family of gaits at these mean speeds (m/s), each started from its neighbour's "
                   "optimum; one result file per speed (<output stem>-v<speed>.h5) and a table.")
@click.option("--check-only", "check_only", is_flag=True,
              help="Do not optimise: re-analyse CONFIG's gait as it is (its numbers, the active constraints and "
                   "joint limits, the fine re-check, the full-order check); exit 3 if the check fails. Writes nothing.")
@output_option(help="HDF5 file to write (default results/optimize-<hash>.h5).")
@click.option("--no-save", is_flag=True, help="Do not write a result file.")
@force_option
@json_option(help="Print one JSON object (each start's outcome, before and after, the check) instead of text.")
@verbosity_options
def optimize(config, sets, speed, workers, speeds, write_config, check_only, output, no_save, force, as_json, quiet,
             verbose):
    """Design the gait: the path q^d(1), dq^d(1)/ds, q^d(1/2), alpha (and law 1's CoP profile, or law 2's
    constant target) that minimise the paper's torque criterion J = (1/d) int |Gamma|^2 dt
    (optimize.objective torque; or slope, gsn, basin, basin_ratio) at a required mean speed, subject to:
    double support at s = 1, the swing foot above optimize.clearance x sin(pi s), |Gamma_i| <=
    optimize.torque_limit, R_z >= optimize.rz_margin, |R_x/R_z| <= optimize.mu, law 2's CoP inside the
    foot, a valid impact, a cyclic gait with |Delta| <= optimize.rho_max, and the optional bounds
    optimize.j_max, gsn_max, basin_width_min, every one checked on the table's points along the cyclic
    step (reduced model in closed form for law 1 and law 2's free branch; SLSQP with complex-step
    gradients). Each start's outcome is printed; the optimum is re-analysed by the
    Poincare analysis and checked by a 20-step full-order simulation (docs/optimize.md).

    Exit status: 0 for a verified optimum; 3 when the optimum failed the full-order check (outcome
    unverified) and 4 when no start ended feasible (outcome infeasible): both are results, printed
    and stored; with --speeds the worst member's. 2 is bad input, 1 an environment failure.

    Examples: `copwalk optimize configs/rabbit-point-foot.yaml --write-config rabbit-opt.yaml`;
    `copwalk optimize --set optimize.objective=basin --set optimize.j_max=1300`.
    """
    from copwalk.config import ConfigError, config_hash, load_config, to_yaml

    try:  # validated, but the start need not be an admissible path (the optimiser may repair it)
        cfg = load_config(config, tuple(sets))
    except ConfigError as exc:
        raise ConfigFailure(str(exc)) from None
    from copwalk.optimize import design_gait

    from copwalk.optimize.design import check_design

    try:  # the design's own checks (law, free variables) before any note or work
        check_design(cfg)
    except ValueError as exc:
        raise ConfigFailure(f"{cfg.source}: {exc}") from None
    if check_only:
        extra = [name for name, given in (("--speeds", speeds), ("--write-config", write_config), ("-o", output),
                                          ("--speed", speed)) if given is not None]
        if extra:
            raise ConfigFailure(f"--check-only optimises nothing and writes nothing: drop {', '.join(extra)}")
        return _check_only(cfg, as_json)
    note, _ = notes(quiet, verbose)
    if not no_save and speeds is None:
        from copwalk.cli.poincare import default_output

        guard_output(output or default_output("optimize", cfg), "optimize", config_hash(cfg), force, DISK)
    note(f"copwalk optimize: {cfg.optimize.starts} start(s) of up to {cfg.optimize.max_iter} SLSQP iterations "
         "(about 10-60 s each)")
    if speeds is not None:
        return _family(cfg, speeds, output, no_save, as_json, write_config)
    try:
        if workers > 1 and cfg.optimize.starts > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            from copwalk.sweep import executor_map, init_worker

            with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                     initializer=init_worker) as pool:
                res = design_gait(cfg, map=executor_map(pool), speed=speed)
        else:
            res = design_gait(cfg, speed=speed)
    except ValueError as exc:
        raise ConfigFailure(f"{cfg.source}: optimize: {exc}") from None
    written = None
    if write_config is not None and res.best_config is not None:
        write_config.write_text(f"# written by copwalk optimize from {cfg.source}\n" + to_yaml(res.best_config))
        written = write_config
    path = None
    if not no_save:
        from copwalk.cli.poincare import default_output
        from copwalk.storage.optimize import write_optimize

        path = output or default_output("optimize", cfg)
        write_optimize(path, res, to_yaml(cfg), config_hash(cfg))
    if as_json:
        click.echo(json.dumps(_summary(res, path, written)))
    else:
        click.echo(_human(res, cfg, path, written))
    _exit(res.outcome)


def _check_only(cfg, as_json) -> None:
    from copwalk.config import ConfigError
    from copwalk.optimize import check_gait
    from copwalk.optimize.report import finite

    try:
        rep, v = check_gait(cfg)
    except (ConfigError, ValueError) as exc:
        raise ConfigFailure(f"{cfg.source}: optimize --check-only: {exc}") from None
    if as_json:
        click.echo(json.dumps({"summary": {k: finite(x) for k, x in rep.summary.items()}, "active": list(rep.active),
                               "fine_violations": rep.fine_violations,
                               "verification": {k: getattr(v, k) for k in ("passed", "outcome", "steps", "converged_from",
                                                                           "max_torque", "friction_needed", "message")}}))
    else:
        lines = [f"copwalk optimize --check-only: {cfg.source}, law {cfg.control.law}"]
        lines += [f"  {label:16} {fmt.format(rep.summary[key]):>22}" for key, label, fmt in _ROWS]
        worst = max(rep.fine_violations.items(), key=lambda kv: kv[1])
        lines += [f"  active           {', '.join(rep.active) or 'none'} (optimize.max_change is a box around the "
                  "start: never active here)",
                  f"  fine re-check    largest scaled violation {worst[1]:.2g} ({worst[0]})",
                  f"  full-order check {'passed' if v.passed else 'FAILED'}: {v.steps} steps, {v.outcome}, converged "
                  f"from step {v.converged_from}, max |torque| {v.max_torque:.4g} N m, max |R_x/R_z| "
                  f"{v.friction_needed:.4g} (mu {cfg.optimize.mu:g}) ({v.message})"]
        click.echo("\n".join(lines))
    if not v.passed:
        raise SystemExit(EXIT_UNVERIFIED)


def _exit(outcome) -> None:
    """The exit status of an optimisation's outcome (0 when it is a verified optimum)."""
    from copwalk.outcomes import Outcome

    code = {Outcome.OPTIMAL: 0, Outcome.UNVERIFIED: EXIT_UNVERIFIED, Outcome.INFEASIBLE: EXIT_INFEASIBLE}[outcome]
    if code:
        raise SystemExit(code)


def member_path(path: Path, speed: float) -> Path:
    """The file of one member of a speed family: ``path``'s name with -v<speed> before its suffix."""
    return path.with_name(f"{path.stem}-v{speed:g}{path.suffix}")


def _family(cfg, speeds, output, no_save, as_json, write_config=None):
    from copwalk.config import config_hash, to_yaml
    from copwalk.optimize import continuation

    try:
        values = [float(v) for v in speeds.split(",") if v.strip()]
    except ValueError:
        raise ConfigFailure(f"--speeds: expected numbers separated by commas, got {speeds!r}") from None
    if not values or min(values) <= 0:
        raise ConfigFailure(f"--speeds: expected positive speeds, got {speeds!r}")
    try:
        family = continuation(cfg, values)
    except ValueError as exc:
        raise ConfigFailure(f"{cfg.source}: optimize: {exc}") from None
    from copwalk.cli.poincare import default_output
    from copwalk.storage.optimize import write_optimize

    base = output or default_output("optimize", cfg)
    rows = []
    for v, res in zip(values, family):
        path = None
        if not no_save:
            path = member_path(base.with_suffix(".h5"), v)
            write_optimize(path, res, to_yaml(cfg), config_hash(cfg))
        written = None
        if write_config is not None and res.best_config is not None:
            written = member_path(write_config, v)
            written.write_text(f"# written by copwalk optimize --speeds from {cfg.source} at {v:g} m/s\n"
                               + to_yaml(res.best_config))
        after = res.after.summary if res.after is not None else None
        rows.append({"speed": v, "feasible": after is not None, "output": str(path) if path else None,
                     "outcome": res.outcome.label, "config_written": str(written) if written else None,
                     "seconds": sum(o.seconds for o in res.starts),
                     "verified": bool(res.verification and res.verification.passed),
                     **({k: after[k] for k in ("J", "mean_speed", "slope", "basin_min", "basin_max", "max_torque")}
                        if after else {})})
    if as_json:
        click.echo(json.dumps({"family": rows}))
    else:
        _family_table(cfg, values, rows)
    from copwalk.outcomes import Outcome

    worst = [Outcome.INFEASIBLE, Outcome.UNVERIFIED, Outcome.OPTIMAL]
    _exit(min((r.outcome for r in family), key=worst.index))


def _family_table(cfg, values, rows) -> None:
    click.echo(f"copwalk optimize: continuation over {len(values)} speeds, objective {cfg.optimize.objective}")
    click.echo(f"  {'speed':>6} {'J':>10} {'mean speed':>10} {'Delta':>8} {'basin':>17} {'max|G|':>7} {'check':>6} {'s':>5}")
    for r in rows:
        if r["feasible"]:
            click.echo(f"  {r['speed']:6.3g} {r['J']:10.5g} {r['mean_speed']:10.5g} {r['slope']:8.4g} "
                       f"[{r['basin_min']:6.4g}, {r['basin_max']:6.4g}] {r['max_torque']:7.4g} "
                       f"{'passed' if r['verified'] else 'FAILED':>6} {r['seconds']:5.1f}")
        else:
            click.echo(f"  {r['speed']:6.3g}  no feasible optimum ({r['seconds']:.1f} s)")
    for r in rows:
        if r["config_written"]:
            click.echo(f"  config written   {r['config_written']}")
