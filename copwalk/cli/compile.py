"""copwalk compile: compile (or load) every numerical kernel ahead of time; and the notice that every
other command prints on stderr before compiling into a cold cache (:mod:`copwalk.compile`)."""

from __future__ import annotations

import functools

import click


@click.command("compile")
@click.option("-q", "--quiet", is_flag=True, help="Print nothing but errors.")
@click.option("-v", "--verbose", is_flag=True, help="Also print the cache folder and what each group holds.")
def compile_cmd(quiet, verbose):
    """Compile copwalk's numerical kernels now, once, into numba's cache.

    Every command compiles the kernels it needs the first time it runs (the notice "compiling copwalk's
    numerical kernels (once, about N s)…" says so on stderr), then loads them from the cache in about a
    second. This does all of it ahead of time, one progress line per group on stderr: the model (any
    command), the zero dynamics (poincare), the full-order closed loop (simulate, sweep, poincare
    --full-order), the reduced rough-ground map (mfpt with mfpt.model=reduced). The cache lives in a folder named after a hash of copwalk's core sources
    (~/.cache/copwalk/numba/<hash>, or $NUMBA_CACHE_DIR), so an upgrade or an edit compiles again.
    """
    from copwalk import compile as cc

    if verbose and not quiet:
        click.echo(f"numba cache: {cc.cache_folder()}", err=True)
    cold = cc.cold_groups()
    if cold and not quiet and cc.notice_enabled():
        click.echo(cc.NOTICE.format(seconds=cc.estimate(cold)), err=True)

    def progress(group, how, seconds):
        if quiet:
            return
        verb = "compiled" if how == "compiled" else "loaded from the cache"
        click.echo(f"  {group.name:8s} {verb} in {seconds:.1f} s CPU: {group.what}", err=True)

    cc.compile_groups(progress=progress)
    if not quiet:
        click.echo("copwalk's kernels are compiled: commands now start in about a second", err=True)


def _command_key(name: str, params: dict) -> str:
    if name == "poincare" and params.get("full_order"):
        return "poincare --full-order"
    if name == "plot" and params.get("paper"):
        return "plot --paper"
    return name


def _with_notice(callback, name: str):
    @functools.wraps(callback)
    def run(*args, **kwargs):
        armed = False
        if not kwargs.get("quiet"):
            from copwalk.compile import arm_notice

            armed = arm_notice(_command_key(name, kwargs))
        try:
            return callback(*args, **kwargs)
        finally:
            if armed:
                from copwalk.compile import disarm_notice

                disarm_notice()

    return run


def install_compile_notice(group: click.Group) -> None:
    """Arm the cold-cache notice in every command of ``group`` that compiles kernels (call it after the
    commands are added); nothing is imported until a command runs, so ``--help`` stays instant."""
    from copwalk.compile import COMMAND_GROUPS

    for name, command in group.commands.items():
        if name in COMMAND_GROUPS and command.callback is not None:
            command.callback = _with_notice(command.callback, name)
