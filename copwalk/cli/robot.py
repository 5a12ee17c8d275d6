"""copwalk robot: robots from other descriptions (``copwalk robot from-urdf``)."""

from __future__ import annotations

from pathlib import Path

import click

from copwalk.cli.common import ConfigFailure, output_option


@click.group("robot")
def robot():
    """Robots from other descriptions: `copwalk robot from-urdf FILE.urdf -o robot.yaml`."""


@robot.command("from-urdf")
@click.argument("urdf", metavar="FILE.urdf", type=click.Path(path_type=Path))
@output_option(help="Write the robot section to PATH (a CONFIG for every command) instead of stdout; "
                    "nothing is written when the URDF does not fit.")
@click.option("--rotor-inertia", type=float, default=None, metavar="KG_M2",
              help="Hip and knee motor inertia at the joint, kg m^2 (0 for none). Default: the <copwalk "
                   "rotor_inertia> element, else Drake-style <transmission> rotor_inertia x gear_ratio^2.")
@click.option("--torso-length", type=float, default=None, metavar="M",
              help="Hip to head, m. Default: <copwalk torso_length>, else the torso's collision box, cylinder "
                   "or sphere along its line from the hip through its centre of mass.")
@click.option("--gravity", type=float, default=None, metavar="M_S2",
              help="Gravity, m/s^2. Default: <copwalk gravity>, else 9.81.")
@click.option("--foot", type=(float, float, float), default=None, metavar="HEIGHT HEEL TOE",
              help="Ankle height above the sole, heel behind and toe in front of the ankle, m. Default: the feet's "
                   "collision (else visual) boxes at the zero configuration.")
@click.option("--shank-length", type=click.FloatRange(min=0.0, min_open=True), default=None, metavar="M",
              help="Point feet (no ankle joint, the HZD tools' walkers): knee to contact point, m. Default: the "
                   "shank's collision (else visual) box, cylinder or sphere along its line from the knee through "
                   "its centre of mass.")
@click.option("--tolerance", type=click.FloatRange(min=0.0), default=1e-6, show_default=True, metavar="TOL",
              help="Largest centre-of-mass offset from a link line and hip gap (m), axis tilt (rad) and left/right "
                   "difference (relative) accepted.")
@click.option("-q", "--quiet", is_flag=True, help="Print nothing but errors.")
@click.option("-v", "--verbose", is_flag=True, help="Also say on stderr which URDF element gave each value.")
@click.option("--force", is_flag=True, help="Replace an existing -o file with other contents.")
def from_urdf(urdf, output, rotor_inertia, torso_length, gravity, foot, shank_length, tolerance, quiet, verbose,
              force):
    """Read a planar five-link walker from a URDF as copwalk's robot section (docs/urdf.md).

    The URDF must have the paper's topology, rooted at the torso (optionally below a massless floating or
    planar base): torso -> two revolute hips -> thigh -> knee -> shank -> ankle -> massless foot, or
    point feet with no ankle (the shank ends at the contact: foot height, heel and toe 0), every
    joint turning about the root link's y axis (x forward, z up), both legs the same. Masses, centres
    of mass and inertias map onto robot.torso/thigh/shank (centre of mass from the proximal joint, on
    the link line; inertia about that joint); values are rounded to 12 significant digits. A URDF that
    does not fit gets a one-line error naming the element (exit status 2) and no file is written.

    Example: `copwalk robot from-urdf walker.urdf --rotor-inertia 0.5 -o robot.yaml`, then
    `copwalk poincare robot.yaml`.
    """
    from copwalk.errors import ConfigError
    from copwalk.robot.urdf import import_urdf

    try:
        result = import_urdf(urdf, rotor_inertia=rotor_inertia, torso_length=torso_length, gravity=gravity,
                             foot=foot, tolerance=tolerance, shank_length=shank_length)
        text = result.to_yaml()
        _check_config(result, text, quiet)
    except ConfigError as exc:
        raise ConfigFailure(str(exc)) from None
    if verbose and not quiet:
        for line in text.splitlines():
            if line.startswith("#"):
                click.echo(line[2:], err=True)
    if output is None:
        click.echo(text, nl=False)
        return
    from copwalk.storage.safety import write_text

    write_text(output, text, force)


def _check_config(result, text: str, quiet: bool) -> None:
    """The robot section must validate; a key of another section that fails with it (e.g. the paper's CoP
    behind a shorter heel) is only a note, since the user's own config will set it."""
    from copwalk.config import config_from_dict
    from copwalk.config.loader import parse_yaml
    from copwalk.errors import ConfigError

    try:
        config_from_dict(parse_yaml(text, result.source), result.source)
    except ConfigError as exc:
        if exc.key.startswith("robot"):
            raise
        if not quiet:
            click.echo(f"note: over the paper's configuration, {exc.key}: {exc.problem}; set it in the config "
                       f"you use with this robot", err=True)
