"""copwalk plot: figures from stored results (placeholder until its owner writes it)."""

from __future__ import annotations

import click

from copwalk.cli.common import not_implemented, output_option


@click.command("plot")
@click.argument("result", required=False, type=click.Path(dir_okay=False))
@output_option
def plot(result, output):
    """Plot a stored result file."""
    not_implemented("plot")
