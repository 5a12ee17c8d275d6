"""`copwalk robot from-urdf`: the paper's URDF gives configs/paper.yaml's robot back exactly, another
walker maps as computed by hand, and a URDF that does not fit gets one line naming the element, exit
status 2 and no file."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from copwalk import load_config
from copwalk.cli import main
from copwalk.robot import UrdfError, import_urdf

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
PAPER = DATA / "paper-biped.urdf"
WALKER2 = DATA / "walker2.urdf"


def _run(*args):
    return CliRunner().invoke(main, ["robot", "from-urdf", *map(str, args)])


def test_paper_urdf_gives_back_the_paper_robot_exactly(tmp_path):
    out = tmp_path / "robot.yaml"
    result = _run(PAPER, "-o", out)
    assert result.exit_code == 0, result.output
    assert result.stdout == ""
    assert load_config(out).robot == load_config(ROOT / "configs" / "paper.yaml").robot  # float ==, every field
    assert yaml.safe_load(out.read_text()) == {"robot": load_config().to_dict()["robot"]}


def test_the_shipped_paper_urdf_is_what_the_generator_writes(tmp_path):
    out = tmp_path / "paper.urdf"
    subprocess.run([sys.executable, str(ROOT / "tools" / "make_paper_urdf.py"), "-o", str(out)], check=True,
                   capture_output=True)
    assert out.read_text() == PAPER.read_text()


def test_without_output_the_yaml_goes_to_stdout_and_is_a_config(tmp_path):
    result = _run(WALKER2)
    assert result.exit_code == 0, result.output
    path = tmp_path / "r.yaml"
    path.write_text(result.stdout)
    assert load_config(path).robot.thigh.length == 0.45
    assert result.stderr == ""


def test_second_walker_maps_as_computed_by_hand():
    """walker2.urdf: planar base above the torso, pitched joint frames, axes of both signs, hips 0.24 m
    apart along y, a 3 kg battery fixed to the torso, motors in Drake-style transmissions."""
    r = import_urdf(WALKER2)
    assert r.names["base"] == ["slide_x", "slide_z", "pitch"]
    assert r.names["hip"] == ["hip_left", "hip_right"]
    torso = r.robot["torso"]
    # torso + battery: 15 kg at (0.045, 0.2) from the hip, 0.205 m (a 9-40-41 triangle)
    assert torso["mass"] == 15.0 and torso["com"] == 0.205
    # iyy 0.41 + 0.02, parallel axes 12 * 0.005^2 + 3 * 0.02^2, then + 15 * 0.205^2 about the hip
    assert torso["inertia"] == 1.061875
    assert r.robot["thigh"] == {"length": 0.45, "mass": 5.5, "com": 0.16, "inertia": 0.2208}
    assert r.robot["shank"] == {"length": 0.42, "mass": 2.4, "com": 0.18, "inertia": 0.11276}
    assert r.robot["foot"] == {"height": 0.09, "heel": 0.07, "toe": 0.22}
    assert r.robot["rotor_inertia"] == 0.3  # 1.2e-4 x 50^2
    assert r.robot["gravity"] == 9.81
    assert 0.52 < torso["length"] < 0.56  # the visual cylinder's far end along the torso's line


def test_options_override_the_file():
    r = import_urdf(WALKER2, rotor_inertia=0.5, torso_length=0.6, gravity=9.8, foot=(0.1, 0.05, 0.25))
    assert (r.robot["rotor_inertia"], r.robot["torso"]["length"], r.robot["gravity"]) == (0.5, 0.6, 9.8)
    assert r.robot["foot"] == {"height": 0.1, "heel": 0.05, "toe": 0.25}
    assert r.origins["rotor_inertia"] == "--rotor-inertia"


def test_verbose_says_where_each_value_came_from():
    result = CliRunner().invoke(main, ["robot", "from-urdf", str(WALKER2), "-v"])
    assert result.exit_code == 0
    assert "rotor_inertia: <transmission>" in result.stderr
    assert "base joints above the torso" in result.stderr


def test_quiet_prints_no_note(tmp_path):
    # a shorter heel than the paper's CoP start: a note (the user's config sets cop), not an error
    text = WALKER2.read_text().replace('xyz="0.075 0 -0.075"', 'xyz="0.095 0 -0.075"')
    path = tmp_path / "w.urdf"
    path.write_text(text)
    loud = _run(path)
    assert loud.exit_code == 0 and "note: over the paper's configuration, cop.start" in loud.stderr
    quiet = _run(path, "-q")
    assert quiet.exit_code == 0 and quiet.stderr == ""


def test_tolerance_admits_and_projects_an_offset_centre_of_mass():
    text = WALKER2.read_text().replace('<origin xyz="0 0 -0.16" rpy="0 0 0"/>', '<origin xyz="0.002 0 -0.16" rpy="0 0 0"/>')
    path = WALKER2.with_name("_tmp_offset.urdf")
    try:
        path.write_text(text)
        with pytest.raises(UrdfError, match=r"link 'thigh_left' <inertial>: the centre of mass is 0.002 m off"):
            import_urdf(path)
        r = import_urdf(path, tolerance=0.01)
        assert r.robot["thigh"]["com"] == pytest.approx(0.16, abs=1e-3)
    finally:
        path.unlink(missing_ok=True)


def _swap(base: Path, old: str, new: str, count: int = 1) -> str:
    text = base.read_text()
    assert text.count(old) >= count, old
    return text.replace(old, new, count)


def _swap_last(base: Path, old: str, new: str) -> str:
    head, tail = base.read_text().rsplit(old, 1)
    return head + new + tail


_THIGH_INERTIAL = ('    <inertial>\n      <origin xyz="0 0 -0.16" rpy="0 0 0"/>\n      <mass value="5.5"/>\n'
                   '      <inertia ixx="0.09" ixy="0" ixz="0" iyy="0.08" iyz="0.001" izz="0.012"/>\n    </inertial>\n')

BAD = {
    "non-parallel axis": (
        lambda: _swap(WALKER2, '<origin xyz="0 0 -0.45" rpy="0 -0.5 0"/>\n    <axis xyz="0 1 0"/>',
                      '<origin xyz="0 0 -0.45" rpy="0 -0.5 0"/>\n    <axis xyz="1 0 0"/>'),
        r"joint 'knee_left' <axis>: \(.*\) in the root link's frame is not parallel to its y axis"),
    "axis tilted by a rotated frame": (
        lambda: _swap(WALKER2, '<origin xyz="0 -0.12 0" rpy="0 0.2 0"/>', '<origin xyz="0 -0.12 0" rpy="0.1 0.2 0"/>'),
        r"joint 'hip_right' <axis>: .* not parallel"),
    "three legs": (
        lambda: _swap(PAPER, "</robot>", '  <joint name="tail" type="revolute"><parent link="torso"/>'
                      '<child link="tail_link"/><axis xyz="0 1 0"/></joint>\n  <link name="tail_link"/>\n</robot>'),
        r"link 'torso': 3 movable child joints \('left_hip', 'right_hip', 'tail'\): expected the torso with two hips"),
    "no knee": (
        lambda: _swap(PAPER, '<joint name="left_knee" type="revolute">', '<joint name="left_knee" type="fixed">'),
        r"link 'left_foot': no movable joint below 'left_ankle' \(a point foot\) while the other leg has the ankle "
        r"'right_ankle'"),
    "prismatic knee": (
        lambda: _swap(PAPER, '<joint name="left_knee" type="revolute">', '<joint name="left_knee" type="prismatic">'),
        r"joint 'left_knee': type 'prismatic': the knee must be revolute"),
    "rooted at a foot": (
        lambda: _swap(PAPER, '<robot name="paper_biped">', '<robot name="paper_biped">\n  <link name="ground"/>\n'
                      '  <joint name="glue" type="fixed"><parent link="ground"/><child link="torso"/></joint>'
                      '\n  <link name="x"/>'),
        r"<robot>: expected one root link, found 2 \(ground, x\)"),
    "missing inertial": (
        lambda: _swap(WALKER2, _THIGH_INERTIAL, ""),
        r"link 'thigh_left': no <inertial> with a positive mass"),
    "centre of mass off the line": (
        lambda: _swap(WALKER2, '<origin xyz="0 0 -0.18" rpy="0 0 0"/>', '<origin xyz="0.01 0 -0.18" rpy="0 0 0"/>'),
        r"link 'shank_left' <inertial>: the centre of mass is 0.01 m off the shank's line from joint 'knee_left' "
        r"to 'ankle_left'"),
    "legs that differ": (
        lambda: _swap(WALKER2, '<mass value="2.4"/>', '<mass value="2.5"/>', 2).replace(
            '<mass value="2.5"/>', '<mass value="2.4"/>', 1),
        r"link 'shank_right' <inertial>: shank mass 2.5 kg differs from 2.4 kg at link 'shank_left'"),
    "thighs of different lengths": (
        lambda: _swap_last(WALKER2, '<origin xyz="0 0 -0.45"', '<origin xyz="0 0 -0.46"'),
        r"joint 'knee_right' <origin>: thigh length 0.46 m differs from 0.45 m at joint 'knee_left'"),
    "hips apart": (
        lambda: _swap(WALKER2, '<origin xyz="0 -0.12 0" rpy="0 0.2 0"/>', '<origin xyz="0.01 -0.12 0" rpy="0 0.2 0"/>'),
        r"joint 'hip_right' <origin>: the hip is 0.01 m from joint 'hip_left' in the x-z plane"),
    "heavy foot": (
        lambda: _swap(WALKER2, '<link name="foot_right">', '<link name="foot_right">\n    <inertial><mass value="0.4"/>'
                      '<inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>'),
        r"link 'foot_right' <inertial>: mass 0.4 kg: copwalk's feet are massless"),
    "tilted sole": (
        lambda: _swap(WALKER2, '<origin xyz="0.075 0 -0.075" rpy="0 0 0"/>', '<origin xyz="0.075 0 -0.075" rpy="0 0.1 0"/>'),
        r"link 'foot_left' <collision> <box>: tilted in the root link's frame"),
    "no sole": (
        lambda: _swap(PAPER, '<box size="0.26 0.1 0.08"/>', '<mesh filename="foot.stl"/>'),
        r"link 'left_foot': no <collision> or <visual> box to read the sole from"),
    "no rotor inertia": (
        lambda: _swap(PAPER, 'rotor_inertia="0.83" ', ""),
        r"<robot>: no rotor inertia .*pass --rotor-inertia VALUE"),
    "one motor missing": (
        lambda: _swap(WALKER2, '<drake:rotor_inertia value="1.2e-4"/><drake:gear_ratio value="50"/></actuator>\n'
                      '  </transmission>\n  <transmission name="hip_right_tr">',
                      '</actuator>\n  </transmission>\n  <transmission name="hip_right_tr">'),
        r"joint 'knee_left': no <transmission> with a rotor inertia"),
    "motors that differ": (
        lambda: _swap(WALKER2, '<actuator name="knee_right_motor"><drake:rotor_inertia value="1.2e-4"/>',
                      '<actuator name="knee_right_motor"><drake:rotor_inertia value="1.3e-4"/>'),
        r"<transmission 'knee_right_tr'>: reflected rotor inertia 0.325 kg m\^2 differs from 0.3"),
    "unknown extension attribute": (
        lambda: _swap(PAPER, 'rotor_inertia="0.83"', 'rotor_inertai="0.83"'),
        r"<copwalk rotor_inertai>: unknown attribute \(did you mean 'rotor_inertia'\?\)"),
    "not XML": (lambda: "<robot><link name='a'></robot>", r"bad.urdf: not well-formed XML: mismatched tag"),
    "not a robot": (lambda: "<sdf/>", r"<sdf>: the top element must be <robot>"),
    "undefined link": (
        lambda: _swap(PAPER, '<child link="left_shank"/>', '<child link="left_shin"/>'),
        r"joint 'left_knee' <child>: link 'left_shin' is not defined"),
    "bad number": (
        lambda: _swap(PAPER, '<mass value="6.8"/>', '<mass value="6,8"/>'),
        r"link 'left_thigh' <inertial> <mass>: value='6,8': expected 1 number"),
    "centre of mass beyond the torso": (
        lambda: _swap(PAPER, 'rotor_inertia="0.83"', 'rotor_inertia="0.83" torso_length="0.1"'),
        r"link 'torso' <inertial>: the centre of mass is 0.1434 m from the hip, beyond the torso length 0.1 m"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_urdf_that_does_not_fit_gets_one_line_naming_the_element(case, tmp_path):
    make, pattern = BAD[case]
    path = tmp_path / "bad.urdf"
    path.write_text(make())
    out = tmp_path / "robot.yaml"
    result = _run(path, "-o", out)
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"Error: {path}: ")
    import re

    assert re.search(pattern, lines[0]), lines[0]
    assert not out.exists() and list(tmp_path.iterdir()) == [path]


def test_missing_file_is_one_line(tmp_path):
    result = _run(tmp_path / "none.urdf")
    assert result.exit_code == 2
    assert result.stderr.strip() == f"Error: {tmp_path / 'none.urdf'}: cannot read file: No such file or directory"


def test_robot_group_help():
    result = CliRunner().invoke(main, ["robot", "-h"])
    assert result.exit_code == 0 and "from-urdf" in result.output
    result = CliRunner().invoke(main, ["robot", "from-urdf", "-h"])
    assert result.exit_code == 0 and "copwalk robot from-urdf" in result.output
