"""copwalk simulate: walk a number of steps of the full-order closed loop from a perturbed start."""

from __future__ import annotations

import json
from pathlib import Path

import click

from copwalk.cli.common import (config_options, force_option, json_option, load_or_exit, max_memory_option,
                                output_option, plan_run, verbosity_options)


def _plant_text(cfg) -> str:
    errs = []
    for name in ("torso", "thigh", "shank"):
        e = getattr(cfg.plant_error, name)
        if e.mass or e.inertia:
            errs.append(f"{name} mass {e.mass:+.0%} inertia {e.inertia:+.0%}")
    return "plant = model" if not errs else "plant error: " + ", ".join(errs)


def _fmt_list(values, fmt="{:.5g}", head=6, tail=3) -> str:
    v = [fmt.format(float(x)) for x in values]
    if len(v) > head + tail + 1:
        v = v[:head] + ["..."] + v[-tail:]
    return " ".join(v)


def _human(sim, cfg, path: Path | None) -> str:
    from copwalk.cli.common import describe_law
    import numpy as np

    from copwalk.outcomes import Outcome

    from copwalk.problem.laws import law_of

    head = f"copwalk simulate: {describe_law(cfg)}, {_plant_text(cfg)}" + law_of(sim.law).settings(cfg.control)
    lines = [head]
    if sim.outcome == Outcome.NO_CYCLE:
        lines.append(f"  outcome          {sim.outcome.message}: nothing simulated")
        return "\n".join(lines)
    lines.append(f"  start            sdot(0) = {sim.sdot0:.6g} 1/s = {cfg.sim.speed_factor:g} x the cyclic "
                 f"sdot(0) (reduced cycle sdot_c(1) = {sim.cycle_sdot_end:.6g} 1/s)")
    n, total = sim.steps_completed, sim.steps_requested
    if sim.outcome == Outcome.COMPLETED:
        lines.append(f"  outcome          completed: {n} of {total} steps in {sim.outcome_time:.4g} s")
    else:
        lines.append(f"  outcome          {sim.outcome.label}: {sim.outcome.message}, in step {sim.outcome_step} "
                     f"at t = {sim.outcome_time:.4g} s, s = {sim.outcome_s:.4g}; {n} of {total} steps completed")
        if sim.outcome == Outcome.MAX_TIME:  # a limit, not a failure of the gait: say which key lifts it
            lines.append(f"  note             sim.max_time = {cfg.sim.max_time:g} s of simulated time ended the run; "
                         f"--set sim.max_time=... for longer runs")
    if n:
        lines.append(f"  sdot_k(1)        {_fmt_list(sim.sdot_end)} 1/s")
        conv = sim.convergence_step()
        last = (f"last step {sim.steps.duration[n - 1]:.4g} s, CoP in "
                f"[{sim.steps.cop_min[n - 1]:.4g}, {sim.steps.cop_max[n - 1]:.4g}] m")
        if conv is not None:
            lines.append(f"  converged        sdot_k(1) within 0.1 % of the last from step {conv}; {last}")
        elif n > 1:
            lines.append(f"  not settled      the last two sdot_k(1) differ by more than 0.1 %; {last}")
        lines.append(f"  mean speed       {sim.mean_speed:.4g} m/s over {sim.distance:.4g} m")
    lines.append(f"  along the run    CoP in [{sim.cop_min:.4g}, {sim.cop_max:.4g}] m, min R_z {sim.min_rz:.4g} N, "
                 f"max |R_x/R_z| {sim.friction_needed:.3g}, max |torque| {sim.max_torque:.4g} N m")
    if sim.ground.size and np.any(sim.ground):
        lines.append(f"  ground           {_fmt_list(sim.ground * 1000, '{:.3g}')} mm (seed {sim.terrain_seed})")
    limits = sim.joints.text()  # None without robot.joint_limits: the paper's output unchanged
    if limits is not None:
        lines.append(f"  joint limits     {limits}")
    from copwalk.analysis.correction import correction_text

    if (corr := correction_text(cfg)) is not None:
        lines.append(f"  correction       {corr}")
    for w in sim.torque_warnings():
        lines.append(f"  warning          {w}")
    if path is not None:
        lines.append(f"  written          {path}")
    return "\n".join(lines)


@click.command("simulate")
@config_options
@click.option("--steps", type=click.IntRange(min=1), default=None, metavar="N",
              help="Number of steps to walk (overrides sim.steps; default 20, the paper's). The run ends "
                   "earlier at sim.max_time seconds of simulated time (default 30; --set sim.max_time=T), or "
                   "with a fall, a take-off or the CoP leaving the foot: the outcome says which.")
@output_option(help="HDF5 file to write (default results/simulate-law<L>-<hash>.h5). An existing file is "
                    "replaced only by a rerun (same command and config) or with --force.")
@click.option("--no-save", is_flag=True, help="Do not write a result file.")
@force_option
@max_memory_option
@json_option(help="Print one JSON object (outcome, steps, sdot_end, mean_speed, cop_min, cop_max, "
                  "max_torque, friction_needed, ...) instead of text.")
@verbosity_options
def simulate(config, sets, steps, output, no_save, force, max_memory, as_json, quiet, verbose):
    """Simulate walking with the full-order closed loop (paper Sects. 5.2, 5.3, 6).

    The joints track the path q^d(s) with the finite-time controller (18)-(19) while sddot is given
    by law 1 (CoP tracked, eq. 22) or law 2 (CoP monitored, eqs. 28-31); the controller uses the
    nominal model, the simulated robot the one with plant_error. The run starts on the path at s = 0
    with sdot(0) = sim.speed_factor x the cyclic value, plus sim.joint_offset and sim.velocity_error,
    and walks sim.steps steps or stops with an outcome (fell back, took off, CoP outside the foot,
    scuff, singular, max time, ...), which is a result, not an error (exit status 0). It prints
    sdot_k(1) per step, the mean speed and the CoP range, and writes the time series and the
    per-step table to an HDF5 file.

    Examples: `copwalk simulate` (Fig. 7); `copwalk simulate --set control.law=2` (Fig. 11);
    `copwalk simulate configs/paper-model-error.yaml` (Fig. 12); `copwalk simulate --steps 5 --json`.
    """
    if steps is not None:
        sets = tuple(sets) + (f"sim.steps={steps}",)
    cfg = load_or_exit(config, sets)
    from copwalk.cli.common import describe_law
    from copwalk.cli.poincare import default_output
    from copwalk.config import config_hash
    from copwalk.analysis.simulate import simulate as run_simulation

    plan_run("simulate", cfg, output, no_save, force, max_memory, quiet, verbose)

    toe = cfg.path.toe_roll is not None  # the contact-mode simulator's ToeSimulation (copwalk.analysis.toe_run)
    sim = run_simulation(cfg, record=not (toe and no_save))  # --no-save: a toe roll's run records nothing
    path = None
    if toe:
        lines = [f"copwalk simulate: {describe_law(cfg)}, {_plant_text(cfg)}", *sim.text_lines()]
        if not no_save:
            from copwalk.storage.toe_simulate import write_toe_simulation  # h5py: only to write

            path = output or default_output("simulate", cfg)
            write_toe_simulation(path, sim, config_hash(cfg))
            lines.append(f"  written          {path}")
        out = sim.summary()
        out["output"] = str(path) if path else None
        click.echo(json.dumps(out) if as_json else "\n".join(lines))
        return
    if not no_save:
        from copwalk.storage.simulate import write_simulation  # h5py: only to write

        path = output or default_output("simulate", cfg)
        write_simulation(path, sim, config_hash(cfg))
    if as_json:
        out = sim.summary()
        out["output"] = str(path) if path else None
        click.echo(json.dumps(out))
    else:
        click.echo(_human(sim, cfg, path))
