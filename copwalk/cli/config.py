"""copwalk config: print the resolved configuration."""

from __future__ import annotations

import click

from copwalk.cli.common import config_options, force_option, load_or_exit, output_option, verbosity_options


@click.command("config")
@config_options
@output_option(help="Write the YAML to PATH instead of stdout (an existing file only if unchanged, or --force).")
@force_option
@click.option("--bezier", is_flag=True, help="Give the path as the equivalent path.bezier section (its control "
                                             "points, deg, 15 significant digits; docs/bezier.md).")
@verbosity_options
def config_cmd(config, sets, output, force, bezier, quiet, verbose):
    """Print the resolved configuration.

    Loads CONFIG (default: the packaged paper configuration) with the --set overrides, validates it
    and prints its canonical YAML, preceded by comments giving the source and the config hash. The
    output is itself a valid CONFIG.
    """
    from copwalk import __version__
    from copwalk.config import config_hash, to_yaml

    cfg = load_or_exit(config, sets)
    if bezier:
        import dataclasses

        from copwalk.config import PathConfig
        from copwalk.problem import Problem
        from copwalk.problem.paths import as_bezier

        ctrl = as_bezier(Problem.from_config(cfg).reference.coeffs)
        complete = cfg.path.complete if cfg.path.kind == "bezier" else True
        cfg = dataclasses.replace(cfg, path=PathConfig(bezier=tuple(map(tuple, ctrl)), complete=complete,
                                                       tolerance=cfg.path.tolerance))
    text = (f"# copwalk {__version__} resolved configuration\n"
            f"# source: {cfg.source}\n"
            f"# hash: {config_hash(cfg)}\n" + to_yaml(cfg))
    if output is None:
        click.echo(text, nl=False)
    else:
        from copwalk.storage.safety import write_text

        write_text(output, text, force)
        if verbose and not quiet:
            click.echo(f"copwalk config: wrote {output}", err=True)
