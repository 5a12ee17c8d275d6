"""Write the URDF of the paper's biped (Sect. 2.1) from a copwalk configuration.

    python tools/make_paper_urdf.py                       # configs/paper.yaml -> tests/data/paper-biped.urdf
    python tools/make_paper_urdf.py my.yaml -o my.urdf
    python tools/make_paper_urdf.py --point-foot          # configs/rabbit-point-foot.yaml -> tests/data/point-foot-walker.urdf

The URDF is the walker as `copwalk robot from-urdf` reads it (docs/urdf.md): the torso is the root
link, its frame at the hip, z up along the torso; each leg hangs straight down at the zero
configuration (thigh frame at the hip, shank frame at the knee, foot frame at the ankle), the hips
0.1 m either side of the walking plane along the joints' common y axis. Centres of mass lie on the
link lines, inertias are about the centres of mass (the config's joint inertia minus m d^2), the
torso's and the feet's collision boxes give the torso length and the soles, and the rotor inertia
and gravity, which a URDF has no field for, are in the ``<copwalk>`` extension element. Numbers are
written with ``repr`` (shortest round-trip), so importing the file gives the config back exactly.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from copwalk import load_config  # noqa: E402

HIP_Y = 0.1  # m, each hip's offset along the axis (out of the walking plane: no effect on the model)
FOOT_WIDTH = 0.1  # m, across the walking plane
TORSO_WIDTH = (0.12, 0.25)  # m, torso box depth (x) and width (y)


def _inertial(mass: float, com_z: float, joint_inertia: float, com: float) -> str:
    i_c = joint_inertia - mass * com * com  # about the centre of mass (schema: about the joint)
    return (f'    <inertial>\n      <origin xyz="0 0 {com_z!r}" rpy="0 0 0"/>\n      <mass value="{mass!r}"/>\n'
            f'      <inertia ixx="{i_c!r}" ixy="0" ixz="0" iyy="{i_c!r}" iyz="0" izz="{0.1 * i_c!r}"/>\n'
            f'    </inertial>\n')


def _box(x: float, z: float, size: tuple[float, float, float]) -> str:
    return (f'    <collision>\n      <origin xyz="{x!r} 0 {z!r}" rpy="0 0 0"/>\n'
            f'      <geometry><box size="{size[0]!r} {size[1]!r} {size[2]!r}"/></geometry>\n    </collision>\n')


def _joint(name: str, parent: str, child: str, xyz: str) -> str:
    return (f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin xyz="{xyz}" rpy="0 0 0"/>\n    <axis xyz="0 1 0"/>\n'
            f'    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="10"/>\n  </joint>\n')


def _walker(robot, name: str, comment: str, head: str, shank_end, tail: str = "") -> str:
    """The torso and the two legs down to the knee's shank, then ``shank_end(side)`` (the rest of the
    shank link and what hangs below it)."""
    t, th, sh = robot.torso, robot.thigh, robot.shank
    out = ['<?xml version="1.0"?>\n', comment, f'<robot name="{name}">\n', head,
           '  <link name="torso">\n', _inertial(t.mass, t.com, t.inertia, t.com),
           _box(0.0, 0.5 * t.length, (TORSO_WIDTH[0], TORSO_WIDTH[1], t.length)), "  </link>\n"]
    for side, y in (("left", HIP_Y), ("right", -HIP_Y)):
        out += [_joint(f"{side}_hip", "torso", f"{side}_thigh", f"0 {y!r} 0"),
                f'  <link name="{side}_thigh">\n', _inertial(th.mass, -th.com, th.inertia, th.com), "  </link>\n",
                _joint(f"{side}_knee", f"{side}_thigh", f"{side}_shank", f"0 0 {-th.length!r}"),
                f'  <link name="{side}_shank">\n', _inertial(sh.mass, -sh.com, sh.inertia, sh.com), shank_end(side)]
    return "".join(out) + tail + "</robot>\n"


def paper_urdf(robot, name: str = "paper_biped") -> str:
    """The URDF text of a :class:`copwalk.config.schema.RobotConfig`."""
    sh, ft = robot.shank, robot.foot

    def ankle_and_foot(side: str) -> str:
        return ("  </link>\n" + _joint(f"{side}_ankle", f"{side}_shank", f"{side}_foot", f"0 0 {-sh.length!r}")
                + f'  <link name="{side}_foot">\n'  # massless: no <inertial>
                + _box(0.5 * (ft.toe - ft.heel), -0.5 * ft.height, (ft.toe + ft.heel, FOOT_WIDTH, ft.height))
                + "  </link>\n")

    return _walker(robot, name,
                   "<!-- The planar five-link biped of Djoudi & Chevallereau, Sect. 2.1, written by\n"
                   "     tools/make_paper_urdf.py from copwalk's configuration; read by `copwalk robot from-urdf`. -->\n",
                   f'  <copwalk rotor_inertia="{robot.rotor_inertia!r}" gravity="{robot.gravity!r}"/>\n',
                   ankle_and_foot)


def _transmission(joint: str, reduction: float, motor_inertia: float) -> str:
    return (f'  <transmission name="{joint}_transmission">\n'
            f'    <type>transmission_interface/SimpleTransmission</type>\n'
            f'    <joint name="{joint}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>'
            f'</joint>\n'
            f'    <actuator name="{joint}_motor"><mechanicalReduction>{reduction!r}</mechanicalReduction>'
            f'<motorInertia>{motor_inertia!r}</motorInertia></actuator>\n'
            f'  </transmission>\n')


REDUCTION = 50.0  # the point-foot file's gear ratio: rotor inertia at the joint = motor inertia x 50^2


def point_foot_urdf(robot, name: str = "point_foot_walker") -> str:
    """The URDF of a point-foot walker as HZD tools ship them: no ankle joint, each shank a cylinder ending
    at the contact point, inertias about the centres of mass, no copwalk extension (gravity: the default),
    the motors only in ROS <transmission> elements (motor inertia and reduction)."""
    sh = robot.shank

    def cylinder(side: str) -> str:
        return (f'    <collision>\n      <origin xyz="0 0 {-0.5 * sh.length!r}" rpy="0 0 0"/>\n'
                f'      <geometry><cylinder radius="0.02" length="{sh.length!r}"/></geometry>\n    </collision>\n'
                "  </link>\n")

    motor = robot.rotor_inertia / REDUCTION ** 2
    tail = "".join(_transmission(f"{side}_{j}", REDUCTION, motor) for side in ("left", "right") for j in ("hip", "knee"))
    return _walker(robot, name,
                   "<!-- A point-foot five-link walker in the form HZD tools ship (no ankle, rotor inertia in the\n"
                   "     transmissions), written by tools/make_paper_urdf.py with its point-foot option. -->\n",
                   "", cylinder, tail)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default=str(ROOT / "configs" / "paper.yaml"))
    parser.add_argument("-o", "--output", default=None, help="default: tests/data/paper-biped.urdf, or "
                        "tests/data/point-foot-walker.urdf with --point-foot")
    parser.add_argument("--point-foot", action="store_true", help="no ankle joints, rotor inertia in <transmission>s "
                        "(default config: configs/rabbit-point-foot.yaml)")
    args = parser.parse_args(argv)
    if args.point_foot:
        config = args.config if args.config != str(ROOT / "configs" / "paper.yaml") else str(
            ROOT / "configs" / "rabbit-point-foot.yaml")
        args.output = args.output or str(ROOT / "tests" / "data" / "point-foot-walker.urdf")
        text = point_foot_urdf(load_config(config).robot)
    else:
        args.output = args.output or str(ROOT / "tests" / "data" / "paper-biped.urdf")
        text = paper_urdf(load_config(args.config).robot)
    Path(args.output).write_text(text, encoding="utf-8")
    print(args.output)


if __name__ == "__main__":
    main()
