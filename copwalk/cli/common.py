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

        reference = Problem.from_config(cfg).reference
    except ConfigError as exc:
        raise ConfigFailure(str(exc)) from None
    ctx = click.get_current_context(silent=True)
    if reference.note and not (ctx is not None and ctx.params.get("quiet")):
        click.echo(f"copwalk: {reference.note}", err=True)  # what building the path changed (docs/bezier.md)
    return cfg


def output_option(f=None, *, required: bool = False, help: str = "Write the result to PATH."):
    """``-o/--output PATH`` (parameter ``output``, a ``pathlib.Path`` or None).

    Use bare (``@output_option``) or configured (``@output_option(required=True, help=...)``).
    """

    def decorate(g):
        return click.option("-o", "--output", type=click.Path(path_type=Path),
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

    head = f"{law_of(cfg.control.law).label}, {profile_of(cfg.cop).describe(cfg.cop)}"
    if getattr(cfg.path, "toe_roll", None) is not None:  # the sub-phases (copwalk.problem.phases), when not one
        from copwalk.problem.phases import describe

        head += f", {describe(cfg.path)}"
    return head


# ---- conventions of every command (docs/reliability.md, issue 13): -q/-v, --force, limits ---------


class Size(click.ParamType):
    """A byte count: 4000000, 4M, 4G, 500k (powers of 1000), 2GiB (powers of 1024)."""

    name = "SIZE"
    _UNITS = {"": 1, "k": 10**3, "m": 10**6, "g": 10**9, "t": 10**12,
              "ki": 2**10, "mi": 2**20, "gi": 2**30, "ti": 2**40}

    def convert(self, value, param, ctx):
        if isinstance(value, int):
            return value
        import re

        m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:e[0-9]+)?)\s*([kmgt]i?)?b?\s*", str(value).lower())
        if m is None:
            self.fail(f"{value!r} is not a size (e.g. 500M, 4G, 2GiB)", param, ctx)
        return int(float(m.group(1)) * self._UNITS[m.group(2) or ""])


def verbosity_options(f):
    """``-q/--quiet`` (no notes, no progress: only the result) and ``-v/--verbose`` (more notes), on
    stderr; results go to stdout."""
    f = click.option("-v", "--verbose", is_flag=True, help="More notes on stderr (what is checked, timings).")(f)
    f = click.option("-q", "--quiet", is_flag=True, help="No notes and no progress bar on stderr; only the result.")(f)
    return f


def force_option(f):
    return click.option("--force", is_flag=True,
                        help="Replace an existing -o file even if it is not a rerun of this command and "
                             "config (without it, such a file is refused and left unchanged).")(f)


def max_memory_option(f):
    return click.option("--max-memory", type=Size(), default=None, metavar="SIZE",
                        help="Refuse a run whose estimated memory is above SIZE (default 4G; "
                             "docs/reliability.md).")(f)


def notes(quiet: bool, verbose: bool = False):
    """(note, detail): functions that print a note (unless --quiet) or a detail (with --verbose) on stderr."""
    def note(text: str) -> None:
        if not quiet:
            click.echo(text, err=True)

    def detail(text: str) -> None:
        if verbose and not quiet:
            click.echo(text, err=True)

    return note, detail


def guard_output(path: Path, kind: str, cfg_hash: str, force: bool, disk: int) -> None:
    """Before any work: the output path can be a file, an existing file is ours to replace (a rerun of
    ``kind`` with this config hash, or ``--force``), and the disk has room for about ``disk`` bytes."""
    from copwalk.storage.safety import check_free_space, check_output_path, check_overwrite

    check_output_path(path)
    check_overwrite(path, kind, cfg_hash, force)
    check_free_space(path, disk)


def check_limits(estimate, max_memory) -> None:
    """Refuse (exit 2, one line with the estimate) a run above ``--max-memory``."""
    from copwalk.analysis.limits import check

    check(estimate, max_memory)


def default_output(kind: str, cfg) -> Path:
    """results/<kind>-law<L>-<hash>.h5 in the current folder (every command's default -o)."""
    from copwalk.config import config_hash

    return Path("results") / f"{kind}-law{cfg.control.law}-{config_hash(cfg)[:8]}.h5"


def plan_run(kind: str, cfg, output, no_save: bool, force: bool, max_memory, quiet: bool, verbose: bool) -> None:
    """Before any work on a ``kind`` run (poincare, simulate): its memory and file estimated
    (copwalk.analysis.limits) and refused above ``--max-memory``, the estimate told with ``-v``, and
    the -o file (default results/<kind>-law<L>-<hash>.h5) guarded."""
    from copwalk.analysis import limits
    from copwalk.config import config_hash

    _, detail = notes(quiet, verbose)
    estimate = getattr(limits, kind)(cfg)
    check_limits(estimate, max_memory)
    detail(f"copwalk {kind}: estimated {estimate.memory / 1e6:.3g} MB of memory, a file of at most "
           f"{estimate.disk / 1e6:.3g} MB")
    if not no_save:
        guard_output(output or default_output(kind, cfg), kind, config_hash(cfg), force, estimate.disk)
