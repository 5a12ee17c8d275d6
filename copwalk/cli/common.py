"""Options and helpers shared by the copwalk commands.

Nothing heavy is imported here (the config module is imported inside :func:`load_or_exit`), so that
``copwalk --help`` stays instant.
"""

from __future__ import annotations

from pathlib import Path

import click

SET_HELP = (
    "Override one configuration value: KEY is a dotted key of the YAML schema, VALUE is read as YAML. "
    "Repeatable; applied in order after CONFIG (a YAML file merged over the packaged paper.yaml, "
    "which is used alone when CONFIG is omitted). A list item is set by index, e.g. "
    "sim.joint_offset[0]=2. Example: --set control.kvs=2 --set cop.end=0.15"
)


class ConfigFailure(click.ClickException):
    """A configuration error: ``Error: <source>: <key>: <problem>`` on stderr, exit code 2."""

    exit_code = 2


def config_options(f):
    """Add an optional ``CONFIG`` argument and a repeatable ``--set KEY=VALUE`` (parameter ``sets``)."""
    f = click.option("--set", "sets", multiple=True, metavar="KEY=VALUE", help=SET_HELP)(f)
    # plain click.Path (no exists=True, no dir_okay=False): the loader reports a missing or
    # unreadable file, or a directory, in its own one-line format
    f = click.argument("config", required=False, metavar="[CONFIG]", type=click.Path(path_type=Path))(f)
    return f


def load_or_exit(config: str | Path | None, sets=()):
    """Load and validate the configuration, and build its (cached) :class:`copwalk.problem.Problem`,
    whose checks need the robot's model; or exit with a one-line message and status 2."""
    from copwalk.config import ConfigError, load_config

    try:
        cfg = load_config(config, tuple(sets))
        from copwalk.problem import Problem

        Problem.from_config(cfg)
        return cfg
    except ConfigError as exc:
        raise ConfigFailure(str(exc)) from None


def output_option(f=None, *, required: bool = False, help: str = "Write the result to PATH."):
    """``-o/--output PATH`` (parameter ``output``, a ``pathlib.Path`` or None).

    Use bare (``@output_option``) or configured (``@output_option(required=True, help=...)``).
    """

    def decorate(g):
        return click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
                            required=required, metavar="PATH", help=help)(g)

    return decorate(f) if f is not None else decorate


def json_option(f=None, *, help: str = "Print the result as JSON on stdout."):
    """``--json`` flag (parameter ``as_json``). Use bare or configured like :func:`output_option`."""

    def decorate(g):
        return click.option("--json", "as_json", is_flag=True, default=False, help=help)(g)

    return decorate(f) if f is not None else decorate


def describe_law(cfg) -> str:
    """'law 1 (CoP tracked), l^d linear ...': the head of every command's summary (from the registries)."""
    from copwalk.problem.laws import law_of
    from copwalk.problem.profiles import profile_of

    return f"{law_of(cfg.control.law).label}, {profile_of(cfg.cop).describe(cfg.cop)}"
