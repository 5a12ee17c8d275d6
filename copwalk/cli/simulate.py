"""copwalk simulate: walk a number of steps (placeholder until its owner writes it)."""

from __future__ import annotations

import click

from copwalk.cli.common import config_options, json_option, not_implemented, output_option


@click.command("simulate")
@config_options
@output_option
@json_option
def simulate(config, sets, output, as_json):
    """Simulate walking steps from a perturbed initial state."""
    not_implemented("simulate")
