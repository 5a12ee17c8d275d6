"""`copwalk robot from-urdf` on a point-foot walker as HZD tools ship them: no ankle joint, the shank ending
at the contact, the rotor inertia only in ROS <transmission>s (motor inertia x reduction^2)."""

from __future__ import annotations

import dataclasses
import json
import re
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
URDF = ROOT / "tests" / "data" / "point-foot-walker.urdf"
RABBIT = ROOT / "configs" / "rabbit-point-foot.yaml"


def _close_section(a: dict, b: dict, rel=1e-12):
    for k, v in a.items():
        if isinstance(v, dict):
            _close_section(v, b[k], rel)
        else:
            assert v == pytest.approx(b[k], rel=rel, abs=rel), k


def test_the_point_foot_urdf_is_the_point_foot_rabbit():
    got = import_urdf(URDF)
    _close_section(got.robot, load_config(RABBIT).to_dict()["robot"])
    assert got.robot["foot"] == {"height": 0.0, "heel": 0.0, "toe": 0.0}
    assert "transmission" in got.origins["rotor_inertia"] and "cylinder" in got.origins["shank_length"]


def test_the_shipped_file_is_what_the_generator_writes(tmp_path):
    out = tmp_path / "pf.urdf"
    subprocess.run([sys.executable, str(ROOT / "tools" / "make_paper_urdf.py"), "--point-foot", "-o", str(out)],
                   check=True, capture_output=True)
    assert out.read_text() == URDF.read_text()


def test_the_transmission_is_read_as_motor_inertia_times_reduction_squared(tmp_path):
    text = URDF.read_text().replace("<mechanicalReduction>50.0<", "<mechanicalReduction>25.0<")
    f = tmp_path / "r25.urdf"
    f.write_text(text)
    assert import_urdf(f).robot["rotor_inertia"] == pytest.approx(0.83 / 4, rel=1e-12)
    f.write_text(re.sub(r"<transmission.*?</transmission>\n", "", URDF.read_text(), flags=re.S))
    with pytest.raises(UrdfError, match="no rotor inertia"):
        import_urdf(f)


def test_the_shank_length_option_and_its_missing_geometry(tmp_path):
    assert import_urdf(URDF, shank_length=0.45).robot["shank"]["length"] == pytest.approx(0.45, rel=1e-12)
    f = tmp_path / "bare.urdf"
    f.write_text(re.sub(r"(<link name=\"(left|right)_shank\">.*?)<collision>.*?</collision>\n", r"\1",
                        URDF.read_text(), flags=re.S))
    with pytest.raises(UrdfError, match="pass --shank-length"):
        import_urdf(f)


def test_one_leg_with_an_ankle_is_refused(tmp_path):
    ankle = ('  <joint name="left_ankle" type="revolute">\n    <parent link="left_shank"/>\n'
             '    <child link="left_foot"/>\n    <origin xyz="0 0 -0.4" rpy="0 0 0"/>\n    <axis xyz="0 1 0"/>\n'
             '  </joint>\n  <link name="left_foot"/>\n')
    f = tmp_path / "mixed.urdf"
    f.write_text(URDF.read_text().replace("</robot>", ankle + "</robot>"))
    with pytest.raises(UrdfError, match="one leg has an ankle and the other a point foot"):
        import_urdf(f)


def test_poincare_runs_on_the_imported_robot(tmp_path):
    robot = tmp_path / "robot.yaml"
    res = CliRunner().invoke(main, ["robot", "from-urdf", str(URDF), "-o", str(robot)])
    assert res.exit_code == 0, res.output
    rabbit = load_config(RABBIT).to_dict()
    cfg = tmp_path / "walker.yaml"
    cfg.write_text(yaml.safe_dump({**yaml.safe_load(robot.read_text()),
                                   "path": rabbit["path"], "cop": rabbit["cop"]}))
    res = CliRunner().invoke(main, ["poincare", str(cfg), "--no-save", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    from copwalk.analysis.poincare import analyse

    assert out["slope"] == pytest.approx(analyse(load_config(RABBIT)).slope, rel=1e-10)
