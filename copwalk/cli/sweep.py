"""copwalk sweep: a parameter grid (placeholder until its owner writes it)."""

from __future__ import annotations

import click

from copwalk.cli.common import config_options, not_implemented, output_option


@click.command("sweep")
@config_options
@output_option
def sweep(config, sets, output):
    """Run a parameter sweep over a grid of dotted configuration keys."""
    not_implemented("sweep")
