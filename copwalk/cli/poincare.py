"""copwalk poincare: the step-to-step return map of the zero dynamics, its fixed point and basin."""

from __future__ import annotations

import json
from pathlib import Path

import click

from copwalk.cli.common import (ConfigFailure, config_options, default_output, describe_law, force_option, json_option,
                                load_or_exit, max_memory_option, output_option, plan_run, verbosity_options)


def _human(result, cfg, path: Path | None) -> str:
    from copwalk.outcomes import Outcome

    from copwalk.problem.laws import law_of

    head = (f"copwalk poincare: {describe_law(cfg)}, alpha = {result.alpha:g}"
            + law_of(result.law).settings(result, full=True))
    lines = [head, f"  path             step length {result.step_length:.4g} m, swing-foot clearance >= "
                   f"{result.min_clearance * 1e3:.3g} mm on s in [0.1, 0.9]"]
    limits = result.joints.text()  # None without robot.joint_limits: the paper's output unchanged
    if limits is not None:
        lines.append(f"  joint limits     {limits}")
    if result.outcome == Outcome.CYCLE:
        stable = "stable" if abs(result.slope) < 1 else "UNSTABLE"
        lines += [
            f"  cyclic gait      sdot_c(1) = {result.fixed_point:.6g} 1/s",
            f"  slope            Delta = phi'(sdot_c(1)) = {result.slope:.4g} ({stable})",
            f"  basin            {result.basin_min:.6g} <= sdot_k(1) <= {result.basin_max:.6g} 1/s",
            f"  cyclic step      {result.step_duration:.4g} s, {result.step_length:.4g} m, "
            f"mean speed {result.mean_speed:.4g} m/s",
            f"  along the cycle  min R_z {result.min_rz:.4g} N, max |R_x/R_z| {result.max_friction:.3g}, "
            f"CoP in [{result.cop_min:.4g}, {result.cop_max:.4g}] m, max |torque| {result.max_torque:.4g} N m",
        ]
        if len(result.fixed_points) > 1:
            lines.append(f"  other fixed points: {[round(float(v), 6) for v in result.fixed_points]}")
    elif result.outcome == Outcome.NO_CYCLE:
        lines.append(f"  no cyclic gait: steps complete for {result.basin_min:.6g} <= sdot_k(1) <= "
                     f"{result.basin_max:.6g} 1/s but phi has no fixed point there")
    else:
        lines.append("  no step completes for any sdot(0) scanned: the robot falls back or takes off")
    if path is not None:
        lines.append(f"  written          {path}")
    return "\n".join(lines)


@click.command("poincare")
@config_options
@output_option(help="HDF5 file to write (default results/poincare-law<L>-<hash>.h5). An existing file is "
                    "replaced only by a rerun (same command and config) or with --force.")
@click.option("--no-save", is_flag=True, help="Do not write a result file.")
@force_option
@max_memory_option
@json_option(help="Print one JSON object (fixed_point, slope, basin_min, basin_max, ...) instead of text.")
@click.option("--full-order", is_flag=True,
              help="Also find the periodic orbit of the full-order closed loop (Newton on the post-impact "
                   "state (q, dq)), print its Floquet multipliers beside Delta with an accuracy estimate of "
                   "each, and its gait sensitivity norm; stored under /floquet and /gsn.")
@click.option("--method", type=click.Choice(["monodromy", "fd"]), default="monodromy", show_default=True,
              help="With --full-order: how the Jacobian DP of the step map is found. monodromy: exact, from "
                   "the variational equations with saltation matrices at the impact and at law 2's switches; "
                   "fd: central differences (for cross-checks only; biased where law 2 sits on a CoP limit).")
@click.option("--sensitivity", "sensitivity_keys", multiple=True, metavar="KEY",
              help="Derivatives of the fixed point, slope, mean speed, step duration and basin edges with "
                   "respect to the numeric config KEY (e.g. path.alpha, cop.end, control.kvs, "
                   "robot.masses[4]), exact by complex step through the reduced pipeline. Repeatable; "
                   "'all' takes every key the reduced analysis reads. Stored under /sensitivity.")
@verbosity_options
def poincare(config, sets, output, no_save, force, max_memory, as_json, full_order, method, sensitivity_keys, quiet,
             verbose):
    """Poincaré analysis of the zero dynamics (paper Sects. 3.3, 4, 5).

    With the joints on the reference path q^d(s), a step maps sdot(0) to sdot(1); the impact gives
    sdot_{k+1}(0) = sdot_k(1)/alpha. copwalk reports the return map's fixed point sdot_c(1) (the cyclic
    gait), its slope Delta (|Delta| < 1: stable), the basin of sdot_k(1) for which the next step
    completes, and the cyclic step's duration, length and mean speed. It stores the phase-plane
    curves, the sampled return map and (law 2) the CoP curves in an HDF5 file for `copwalk plot`.

    Examples: `copwalk poincare` (the paper, law 1); `copwalk poincare --set control.law=2
    --set control.kvs=2`; `copwalk poincare my.yaml --json`.
    """
    cfg = load_or_exit(config, sets)
    from copwalk.config import config_hash
    from copwalk.analysis.poincare import analyse
    from copwalk.outcomes import NoCycleError

    plan_run("poincare", cfg, output, no_save, force, max_memory, quiet, verbose)
    try:
        result = analyse(cfg)
    except NoCycleError as exc:
        raise ConfigFailure(f"{cfg.source}: {exc}") from None
    sens = _sensitivities(cfg, result, sensitivity_keys) if sensitivity_keys else None
    floquet_result, gsn = _full_order(cfg, result, method) if full_order else (None, None)
    path = None
    if not no_save:
        from copwalk.storage.poincare import write_poincare  # h5py: only to write

        path = output or default_output("poincare", cfg)
        write_poincare(path, result, config_hash(cfg))
        if floquet_result is not None or sens is not None:
            from copwalk.storage.stability import write_stability

            write_stability(path, floquet_result, gsn, sens)
    if as_json:
        out = result.summary()
        if floquet_result is not None:
            out.update(floquet_result.summary())
        if gsn is not None:
            out.update(gsn.summary())
        if sens is not None:
            out["sensitivities"] = sens.to_dict()
        out["output"] = str(path) if path else None
        click.echo(json.dumps(out))
    else:
        text = _human(result, cfg, path)
        extra = []
        if full_order:
            from copwalk.analysis.correction import correction_text

            corr = correction_text(cfg)
            extra += ([f"  correction       {corr} (full order)"] if corr else []) + _floquet_lines(
                floquet_result, result) + _gsn_lines(gsn)
        if sens is not None:
            extra += _sensitivity_lines(sens)
        if extra:
            lines = text.split("\n")
            at = len(lines) - 1 if path is not None else len(lines)
            lines[at:at] = extra
            text = "\n".join(lines)
        click.echo(text)


def _full_order(cfg, result, method):
    """(the full-order cycle and its multipliers, its gait sensitivity norm), or (None, None) without a
    reduced cycle to start from."""
    from copwalk.analysis.full_order import full_order_floquet
    from copwalk.analysis.gsn import gait_sensitivity
    from copwalk.outcomes import Outcome

    if result.outcome != Outcome.CYCLE:
        return None, None
    fl = full_order_floquet(cfg, method=method)
    return fl, gait_sensitivity(cfg, fl)


def _sensitivities(cfg, result, keys):
    from copwalk.analysis.sensitivity import sensitivities
    from copwalk.config import ConfigError
    from copwalk.outcomes import NoCycleError

    try:
        return sensitivities(cfg, keys)
    except ConfigError as exc:
        raise ConfigFailure(f"--sensitivity: {exc}") from None
    except NoCycleError:
        raise ConfigFailure(f"{cfg.source}: --sensitivity: no cyclic gait ({result.status}): nothing to "
                            "differentiate") from None


def _sensitivity_lines(sens) -> list[str]:
    from copwalk.analysis.sensitivity import QUANTITIES

    head = "  sensitivity      d/d key of " + ", ".join(QUANTITIES)
    width = max(len(k) for k in sens.keys)
    rows = [f"    {k:<{width}}  " + "  ".join(f"{sens.derivatives[k][q]:+.4e}" for q in QUANTITIES)
            for k in sens.keys]
    return [head, *rows]


def _gsn_lines(gsn) -> list[str]:
    from copwalk.outcomes import Outcome

    if gsn is None:
        return []
    if gsn.outcome != Outcome.COMPLETED:
        return [f"  gait sensitivity not available ({gsn.outcome.label})"]
    from copwalk.analysis.gsn import DISTURBANCE_UNITS

    parts = ", ".join(f"{d} {v:.4g} (per {DISTURBANCE_UNITS[d]}, +-{e:.1g})"
                      for d, v, e in zip(gsn.disturbances, gsn.norm, gsn.error))
    return [f"  gait sensitivity norm (indicators {', '.join(gsn.indicators)}): {parts}"]


def _floquet_lines(fl, result) -> list[str]:
    if fl is None:
        return ["  full order       no reduced cycle to start Newton from"]
    if not fl.converged:
        return [f"  full order       Newton did not converge ({fl.outcome.label}, residual {fl.residual:.3g})"
                ] + _joint_lines(fl)
    mult = ", ".join(f"{abs(v):.4g}" if abs(v.imag) < 1e-12 * max(1.0, abs(v)) else f"{v.real:.3g}{v.imag:+.3g}j"
                     for v in fl.multipliers[:4])
    dom = fl.dominant
    rel = abs(dom.real - result.slope) / abs(result.slope) if result.slope else float("nan")
    return [
        f"  full order       cycle sdot_k(1) = {fl.sdot_end:.6g} 1/s, step {fl.period:.4g} s "
        f"(Newton: {fl.newton_iterations} iterations, residual {fl.residual:.2g})",
        f"  Floquet          dominant multiplier {dom.real:.6g} beside Delta = {result.slope:.6g} "
        f"(relative difference {rel:.2g}); largest |multipliers| {mult}",
        f"                   (10 on the post-impact section, DP by {getattr(fl, 'method_text', _METHOD_TEXT[fl.method])}; "
        f"accuracy estimate of the dominant multiplier {fl.multiplier_error[0]:.2g}; "
        f"{getattr(fl, 'check_text', _CHECK_TEXT[fl.method])} changes DP by {fl.fd_change:.2g} relative)",
    ] + ([f"  rotation         {fl.rotation_text}"] if hasattr(fl, "rotation_text") else []) + _joint_lines(fl)


def _joint_lines(fl) -> list[str]:
    limits = fl.joints.text() if hasattr(fl, "joints") else None  # None without robot.joint_limits
    return [] if limits is None else [f"  full-order joints {limits} (the recorded cycle step)"]


_METHOD_TEXT = {"monodromy": "the monodromy matrix (exact)", "fd": "central differences"}
_CHECK_TEXT = {"monodromy": "10x looser integrator tolerances (the asked ones)", "fd": "halving the difference step"}
