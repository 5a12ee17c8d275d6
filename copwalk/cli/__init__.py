"""The copwalk command line: a thin adapter over the analysis API, one module per command."""

from __future__ import annotations

import click

from copwalk import __version__
from copwalk.cli.compile import compile_cmd, install_compile_notice
from copwalk.cli.config import config_cmd
from copwalk.cli.optimize import optimize
from copwalk.cli.mfpt import mfpt
from copwalk.cli.plot import plot
from copwalk.cli.poincare import poincare
from copwalk.cli.push import push
from copwalk.cli.robot import robot
from copwalk.cli.simulate import simulate
from copwalk.cli.sweep import sweep
from copwalk.errors import ConfigError, LimitError, ResultFileError

CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"]}


class _Group(click.Group):
    """Turns a result file that cannot be read or written, met by any command, into a one-line error."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except (ResultFileError, LimitError) as exc:  # exit 2: bad input; 1: the environment
            raise _failure(str(exc), getattr(exc, "exit_code", 1)) from None
        except ConfigError as exc:  # a key a command's analysis refuses (path.toe_roll in the full order): bad input
            raise _failure(str(exc), 2) from None
        except OSError as exc:
            where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            raise click.ClickException(f"{where}{exc.strerror or exc}") from None


def _failure(message: str, code: int) -> click.ClickException:
    exc = click.ClickException(" ".join(message.split()))
    exc.exit_code = code
    return exc


@click.group("copwalk", cls=_Group, context_settings=CONTEXT_SETTINGS)
@click.version_option(__version__, "--version", prog_name="copwalk", message="%(prog)s %(version)s")
def main():
    """Batch stability study of planar biped walking with feet, after Djoudi and Chevallereau.

    A five-link biped follows a joint path parameterised by s while its centre of pressure (CoP) is
    either tracked (control law 1) or monitored (law 2); copwalk computes the Poincaré return map of
    the step and its fixed point, simulates walking from perturbed states, sweeps parameters over
    grids and plots the stored results. Every command starts from the paper's configuration,
    optionally a YAML file merged over it (CONFIG) and --set KEY=VALUE overrides; `copwalk config`
    prints the resolved configuration.
    """
    from copwalk.threads import one_blas_thread

    one_blas_thread()  # copwalk's own process: before numpy loads its BLAS (copwalk.threads)


for _command in (poincare, simulate, sweep, optimize, plot, config_cmd, push, mfpt):
    main.add_command(_command)
main.add_command(robot)
main.add_command(compile_cmd)
install_compile_notice(main)  # last: the cold-cache notice in every command that compiles
