"""copwalk.config: schema, merge over the paper, validation messages, overrides, canonical YAML, hash."""

from __future__ import annotations

import dataclasses
import math
import pickle
import sys
import types

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from copwalk.config import (
    PACKAGED_SOURCE,
    Config,
    ConfigError,
    config_from_dict,
    config_hash,
    load_config,
    to_yaml,
    with_overrides,
)

PAPER_Q_END = (5.73, 185.08, 40.43, 133.33, 25.81)


@pytest.fixture(scope="module")
def paper() -> Config:
    return load_config()


def write(tmp_path, text: str, name: str = "cfg.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def error_of(path, overrides=()) -> str:
    """The message of the ConfigError raised by loading ``path``; checks it is one line."""
    with pytest.raises(ConfigError) as info:
        load_config(path, overrides)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(f"{path}: ")
    return msg


def leaves(d: dict, prefix: str = ""):
    for k, v in d.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from leaves(v, key)
        else:
            yield key, v


# ---------------------------------------------------------------------------------------------------
# the packaged defaults


def test_packaged_default_is_the_paper(paper):
    assert paper.source == PACKAGED_SOURCE
    r = paper.robot
    assert (r.gravity, r.rotor_inertia) == (9.81, 0.83)
    assert (r.foot.height, r.foot.heel, r.foot.toe) == (0.08, 0.06, 0.2)
    assert dataclasses.astuple(r.torso) == (0.625, 17.05, 0.1434, 1.8694)
    assert dataclasses.astuple(r.thigh) == (0.4, 6.8, 0.123, 0.25)
    assert dataclasses.astuple(r.shank) == (0.4, 3.2, 0.163, 0.10)
    assert paper.path.q_end == PAPER_Q_END
    assert paper.path.dq_end == (3.57, 32.60, -61.60, 0.09, 29.50)
    assert paper.path.q_mid == (19.97, 161.22, 42.51, 154.93, 17.72)
    assert paper.path.alpha == 1.98
    assert (paper.cop.profile, paper.cop.start, paper.cop.end) == ("linear", -0.06, 0.18)
    assert paper.control == type(paper.control)(law=1, kvs=20.0, target="cyclic", nu=0.7, epsilon=0.05)
    assert paper.sim.steps == 20 and paper.sim.speed_factor == 1.6  # Sect. 5.2: 20 steps, 60 % too fast
    # tolerances and analysis resolution are not the paper's numbers: only their validity is pinned


def test_packaged_copy_in_configs_is_identical():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    repo_copy = root / "configs" / "paper.yaml"
    if not repo_copy.exists():
        pytest.skip("no configs/paper.yaml in this tree")
    assert load_config(repo_copy) == load_config()


def test_types_are_tuples_floats_and_ints(paper):
    for name in ("q_end", "dq_end", "q_mid"):
        v = getattr(paper.path, name)
        assert isinstance(v, tuple) and all(type(x) is float for x in v)
    assert isinstance(paper.sim.joint_offset, tuple)
    assert type(paper.sim.steps) is int and type(paper.control.law) is int
    assert type(paper.control.kvs) is float


def test_radian_properties(paper):
    q = paper.path.q_end_rad
    assert q.dtype == np.float64 and q.shape == (5,)
    np.testing.assert_allclose(q, np.radians(PAPER_Q_END))
    np.testing.assert_allclose(paper.path.dq_end_rad, np.radians(paper.path.dq_end))
    np.testing.assert_allclose(paper.path.q_mid_rad, np.radians(paper.path.q_mid))
    q[0] = 99.0  # a fresh array: the config is unaffected
    assert paper.path.q_end_rad[0] == pytest.approx(math.radians(5.73))


def test_frozen_and_slotted(paper):
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.control.kvs = 3.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.robot.thigh.mass = 1.0
    with pytest.raises((AttributeError, TypeError)):
        paper.sim.new_attribute = 1
    assert not hasattr(paper.robot, "__dict__")


def test_config_is_hashable_and_equality_ignores_source(tmp_path, paper):
    other = load_config(write(tmp_path, "control: {law: 1}\n"))
    assert other.source != paper.source
    assert other == paper and hash(other) == hash(paper)


# ---------------------------------------------------------------------------------------------------
# user files merge over the paper


def test_partial_file_merges_over_defaults(tmp_path, paper):
    path = write(tmp_path, "control: {law: 2}\n")
    cfg = load_config(path)
    assert cfg.source == str(path)
    assert cfg.control.law == 2
    assert cfg.control.kvs == paper.control.kvs
    assert dataclasses.replace(cfg, control=paper.control) == paper


def test_deep_partial_merge(tmp_path, paper):
    cfg = load_config(write(tmp_path, "plant_error:\n  torso: {mass: 0.5}\nrobot:\n  foot: {toe: 0.25}\n"))
    assert cfg.plant_error.torso.mass == 0.5 and cfg.plant_error.torso.inertia == 0.0
    assert cfg.robot.foot.toe == 0.25 and cfg.robot.foot.heel == 0.06
    assert cfg.robot.thigh == paper.robot.thigh


def test_empty_file_and_empty_section_keep_defaults(tmp_path, paper):
    assert load_config(write(tmp_path, "")) == paper
    assert load_config(write(tmp_path, "# nothing\nrobot:\nsim:\n", "b.yaml")) == paper


def test_yaml_exponent_without_dot_is_a_float(tmp_path):
    cfg = load_config(write(tmp_path, "sim: {rtol: 1e-10, atol: 2E-8}\n"))
    assert cfg.sim.rtol == 1e-10 and cfg.sim.atol == 2e-8


def test_ints_accepted_for_floats(tmp_path, paper):
    cfg = load_config(write(tmp_path, "control: {kvs: 20}\nsim: {joint_offset: [1, 0, 0, 0, 0]}\n"))
    assert type(cfg.control.kvs) is float and cfg.sim.joint_offset == (1.0, 0.0, 0.0, 0.0, 0.0)
    assert config_hash(load_config(write(tmp_path, "control: {kvs: 20}\n", "c.yaml"))) == config_hash(paper)


def test_config_from_dict_partial(paper):
    cfg = config_from_dict({"control": {"law": 2, "target": 4}}, "sweep-cell")
    assert cfg.source == "sweep-cell" and cfg.control.target == 4.0 and cfg.robot == paper.robot
    with pytest.raises(ConfigError, match=r"^sweep-cell: control\.lw: unknown key \(did you mean 'law'\?\)$"):
        config_from_dict({"control": {"lw": 2}}, "sweep-cell")


# ---------------------------------------------------------------------------------------------------
# file-level errors


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    assert "cannot read file" in error_of(path)


def test_directory_is_not_a_file(tmp_path):
    assert "cannot read file" in error_of(tmp_path)


def test_not_utf8(tmp_path):
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"robot: \xff\xfe\n")
    assert "not UTF-8" in error_of(path)


def test_yaml_syntax_error_gives_the_line(tmp_path):
    path = write(tmp_path, "robot:\n  gravity: 9.81\n  foot: [1, 2\ncontrol: {law: 1}\n")
    msg = error_of(path)
    assert "YAML syntax error" in msg and "line " in msg


def test_duplicate_key_is_an_error(tmp_path):
    msg = error_of(write(tmp_path, "control: {law: 1}\ncontrol: {law: 2}\n"))
    assert "duplicate key 'control'" in msg and "line 2" in msg


@pytest.mark.parametrize("text", ["[1, 2, 3]\n", "just a string\n", "42\n"])
def test_top_level_must_be_a_mapping(tmp_path, text):
    assert "expected a mapping" in error_of(write(tmp_path, text))


def test_python_tags_are_refused(tmp_path):
    msg = error_of(write(tmp_path, "control: !!python/object/apply:os.getcwd []\n"))
    assert "YAML syntax error" in msg


# ---------------------------------------------------------------------------------------------------
# unknown keys


@pytest.mark.parametrize(
    "text, key, suggestion",
    [
        ("contrl: {law: 1}\n", "contrl", "control"),
        ("robot:\n  tigh: {mass: 1.0}\n", "robot.tigh", "thigh"),
        ("robot:\n  thigh: {mas: 1.0}\n", "robot.thigh.mas", "mass"),
        ("robot:\n  foot: {heal: 0.05}\n", "robot.foot.heal", "heel"),
        ("plant_error:\n  shank: {inertai: 0.1}\n", "plant_error.shank.inertai", "inertia"),
        ("sim: {step: 3}\n", "sim.step", "steps"),
        ("cop: {brakpoints: [0.5]}\n", "cop.brakpoints", "breakpoints"),
    ],
)
def test_unknown_key_suggests_nearest(tmp_path, text, key, suggestion):
    msg = error_of(write(tmp_path, text))
    assert msg == f"{tmp_path / 'cfg.yaml'}: {key}: unknown key (did you mean {suggestion!r}?)"


def test_unknown_key_without_close_match_lists_valid_keys(tmp_path):
    msg = error_of(write(tmp_path, "control: {zzzzzz: 1}\n"))
    assert "control.zzzzzz: unknown key (valid keys: law, kvs, target, nu, epsilon, correction, blend)" in msg


def test_section_given_as_a_value(tmp_path):
    msg = error_of(write(tmp_path, "robot: 3\n"))
    assert ": robot: expected a mapping" in msg


# ---------------------------------------------------------------------------------------------------
# validation rules: one case per rule, with the dotted key and the problem


CASES = [
    # types
    ("robot: {gravity: fast}\n", "robot.gravity", "expected a number, got the string 'fast'"),
    ("robot: {gravity: true}\n", "robot.gravity", "expected a number, got a boolean (true)"),
    ("robot: {gravity: null}\n", "robot.gravity", "expected a number, got null"),
    ("robot: {gravity: .nan}\n", "robot.gravity", "finite"),
    ("robot: {gravity: .inf}\n", "robot.gravity", "finite"),
    ("robot: {gravity: [9.81]}\n", "robot.gravity", "expected a number, got a list"),
    ("sim: {steps: 2.5}\n", "sim.steps", "expected an integer"),
    ("sim: {steps: '20'}\n", "sim.steps", "expected an integer, got the string '20'"),
    ("control: {law: 1.0}\n", "control.law", "expected an integer"),
    ("control: {law: true}\n", "control.law", "expected an integer, got a boolean"),
    ("cop: {profile: 3}\n", "cop.profile", "expected a string"),
    # robot
    ("robot: {gravity: 0}\n", "robot.gravity", "must be > 0"),
    ("robot: {rotor_inertia: -0.1}\n", "robot.rotor_inertia", "must be >= 0"),
    ("robot:\n  torso: {length: 0}\n", "robot.torso.length", "must be > 0"),
    ("robot:\n  thigh: {mass: -6.8}\n", "robot.thigh.mass", "must be > 0"),
    ("robot:\n  thigh: {com: -0.1}\n", "robot.thigh.com", "0 <= com <= length"),
    ("robot:\n  thigh: {com: 0.5}\n", "robot.thigh.com", "0 <= com <= length (0.4 m)"),
    ("robot:\n  torso: {inertia: 0}\n", "robot.torso.inertia", "must be > 0"),
    ("robot:\n  shank: {inertia: 0.05}\n", "robot.shank.inertia",
     "0.05 kg m^2 about the joint is less than mass*com^2 = 0.085"),
    ("robot:\n  torso: {mass: 100}\n", "robot.torso.inertia", "less than mass*com^2 = 2.06"),
    ("robot:\n  foot: {height: -0.01}\n", "robot.foot.height", "must be >= 0"),
    ("robot:\n  foot: {heel: -0.01}\n", "robot.foot.heel", "must be >= 0"),
    ("robot:\n  foot: {toe: -0.01}\n", "robot.foot.toe", "must be >= 0"),
    # path
    ("path: {q_end: [1, 2, 3, 4]}\n", "path.q_end", "exactly 5 numbers, got 4"),
    ("path: {dq_end: [1, 2, 3, 4, 5, 6]}\n", "path.dq_end", "exactly 5 numbers, got 6"),
    ("path: {q_mid: [1, 2, x, 4, 5]}\n", "path.q_mid[2]", "expected a number, got the string 'x'"),
    ("path: {q_mid: 5}\n", "path.q_mid", "expected a list of 5 numbers"),
    ("path: {alpha: 0}\n", "path.alpha", "must be > 0"),
    # cop
    ("cop: {profile: lineer}\n", "cop.profile", "unknown profile 'lineer' (did you mean 'linear'? expected one of linear"),
    ("cop: {profile: spline}\n", "cop.profile", "expected one of linear, piecewise_constant, table"),
    ("cop: {end: 0.25}\n", "cop.end", "0.25 m is beyond the toe (0.2 m)"),
    ("cop: {start: -0.1}\n", "cop.start", "-0.1 m is behind the heel (-0.06 m)"),
    ("robot:\n  foot: {heel: 0.05}\n", "cop.start", "-0.06 m is behind the heel (-0.05 m)"),
    ("robot:\n  foot: {toe: 0.15}\n", "cop.end", "0.18 m is beyond the toe (0.15 m)"),
    ("cop: {profile: piecewise_constant, breakpoints: [0.5], values: [0.0]}\n", "cop.values",
     "expected 2 values (one more than the 1 breakpoints), got 1"),
    ("cop: {profile: piecewise_constant, breakpoints: [0.0], values: [0.0, 0.1]}\n", "cop.breakpoints[0]",
     "not strictly inside (0, 1)"),
    ("cop: {profile: piecewise_constant, breakpoints: [0.2, 1.0], values: [0, 0, 0]}\n", "cop.breakpoints[1]",
     "not strictly inside (0, 1)"),
    ("cop: {profile: piecewise_constant, breakpoints: [0.6, 0.3], values: [0, 0, 0]}\n", "cop.breakpoints[1]",
     "strictly increasing"),
    ("cop: {profile: piecewise_constant, breakpoints: [0.5], values: [0.0, 0.3]}\n", "cop.values[1]",
     "0.3 m is beyond the toe (0.2 m)"),
    ("cop: {profile: table, s: [0.0], l: [0.0]}\n", "cop.s", "at least 2 knots"),
    ("cop: {profile: table, s: [0.1, 1.0], l: [0.0, 0.1]}\n", "cop.s[0]", "must start at s = 0"),
    ("cop: {profile: table, s: [0.0, 0.9], l: [0.0, 0.1]}\n", "cop.s[1]", "must end at s = 1"),
    ("cop: {profile: table, s: [0.0, 0.5, 0.5, 1.0], l: [0, 0, 0, 0]}\n", "cop.s[2]", "strictly increasing"),
    ("cop: {profile: table, s: [0.0, 0.5, 1.0], l: [0.0, 0.1]}\n", "cop.l", "expected 3 values"),
    ("cop: {profile: table, s: [0.0, 0.5, 1.0], l: [0.0, -0.07, 0.1]}\n", "cop.l[1]",
     "-0.07 m is behind the heel (-0.06 m)"),
    ("cop: {profile: table, s: [0.0, 1.0], l: [0.0, x]}\n", "cop.l[1]", "expected a number"),
    # control
    ("control: {law: 0}\n", "control.law", "not a control law"),
    ("control: {kvs: -1}\n", "control.kvs", "must be >= 0"),
    ("control: {target: cyclc}\n", "control.target", "expected 'cyclic' or a positive number, got 'cyclc'"),
    ("control: {target: 0}\n", "control.target", "must be > 0"),
    ("control: {target: true}\n", "control.target", "expected 'cyclic' or a positive number, got a boolean"),
    ("control: {nu: 0}\n", "control.nu", "0 < nu < 1"),
    ("control: {nu: 1}\n", "control.nu", "0 < nu < 1"),
    ("control: {epsilon: 0}\n", "control.epsilon", "must be > 0"),
    # plant errors
    ("plant_error:\n  torso: {mass: -1}\n", "plant_error.torso.mass", "must be > -1"),
    ("plant_error:\n  thigh: {inertia: -1.5}\n", "plant_error.thigh.inertia", "must be > -1"),
    ("plant_error:\n  shank: {mass: 0.3}\n", "plant_error.shank.inertia",
     "is less than its mass*com^2 = (1+0.3)*3.2*0.163^2 = 0.111 kg m^2"),
    ("plant_error:\n  torso: {inertia: -0.85}\n", "plant_error.torso.inertia", "negative inertia about the centre"),
    ("plant_error:\n  shank: 0.3\n", "plant_error.shank", "expected a mapping"),
    # sim
    ("sim: {steps: 0}\n", "sim.steps", "must be >= 1"),
    ("sim: {speed_factor: 0}\n", "sim.speed_factor", "must be > 0"),
    ("sim: {joint_offset: [0, 0, 0, 0]}\n", "sim.joint_offset", "exactly 5 numbers, got 4"),
    ("sim: {velocity_error: [0, 0, 0, 0, false]}\n", "sim.velocity_error[4]", "got a boolean"),
    ("sim: {rtol: 0}\n", "sim.rtol", "must be > 0"),
    ("sim: {atol: -1e-9}\n", "sim.atol", "must be > 0"),
    ("sim: {max_time: -1}\n", "sim.max_time", "must be > 0"),
    # analysis
    ("analysis: {grid: 49}\n", "analysis.grid", "must be >= 50, got 49"),
    ("analysis: {phase_curves: 0}\n", "analysis.phase_curves", "must be >= 1"),
    ("analysis: {map_samples: 1}\n", "analysis.map_samples", "must be >= 2"),
]


@pytest.mark.parametrize("text, key, fragment", CASES, ids=[f"{c[1]}-{i}" for i, c in enumerate(CASES)])
def test_validation_message(tmp_path, text, key, fragment):
    path = write(tmp_path, text)
    msg = error_of(path)
    assert msg.startswith(f"{path}: {key}: "), msg
    assert fragment in msg, msg


def test_config_error_is_structured_and_picklable(tmp_path):
    path = write(tmp_path, "cop: {end: 0.25}\n")
    with pytest.raises(ConfigError) as info:
        load_config(path)
    e = info.value
    assert (e.source, e.key) == (str(path), "cop.end")
    assert e.problem == "0.25 m is beyond the toe (0.2 m)"
    again = pickle.loads(pickle.dumps(e))
    assert str(again) == str(e)


def test_boundary_values_are_accepted(tmp_path):
    # the CoP exactly on the heel and on the toe, K_vs = 0
    cfg = load_config(write(tmp_path, "cop: {start: -0.06, end: 0.2}\ncontrol: {kvs: 0}\n"))
    assert (cfg.cop.start, cfg.cop.end, cfg.control.kvs) == (-0.06, 0.2, 0.0)
    # com may sit on the joint or at the far end; inertia may equal mass*com^2 exactly
    cfg = with_overrides(cfg, {"robot.torso.com": 0.0, "robot.foot.heel": 0.0, "cop.start": 0.0})
    assert cfg.robot.torso.com == 0.0 and cfg.robot.foot.heel == 0.0
    cfg = with_overrides(cfg, {"robot.torso.com": 0.625, "robot.torso.mass": 1.0,
                               "robot.torso.inertia": 0.625**2})
    assert cfg.robot.torso.inertia == 0.625**2


def test_plant_error_that_keeps_the_plant_physical_is_accepted():
    # Sect. 6's masses (+10 % thighs, +30 % shanks, +50 % trunk, trunk inertia +30 %) need a shank
    # inertia error of at least (1.3 * 3.2 * 0.163^2 / 0.10 - 1) = 0.1053 with joint-inertia scaling
    cfg = load_config(None, {
        "plant_error.thigh.mass": 0.1, "plant_error.shank.mass": 0.3, "plant_error.torso.mass": 0.5,
        "plant_error.torso.inertia": 0.3, "plant_error.shank.inertia": 0.11,
    })
    assert cfg.plant_error.shank == type(cfg.plant_error.shank)(0.3, 0.11)


# ---------------------------------------------------------------------------------------------------
# CoP profiles


def test_piecewise_constant_profile(tmp_path):
    cfg = load_config(write(tmp_path, "cop: {profile: piecewise_constant, breakpoints: [0.3, 0.7], "
                                      "values: [-0.06, 0.05, 0.2]}\n"))
    c = cfg.cop
    assert c.profile == "piecewise_constant"
    assert c.breakpoints == (0.3, 0.7) and c.values == (-0.06, 0.05, 0.2)
    # the paper's linear start/end are not used by this profile and are reset
    assert (c.start, c.end, c.s, c.l) == (0.0, 0.0, (), ())


def test_piecewise_constant_without_breakpoints_is_a_constant():
    cfg = load_config(None, ["cop.profile=piecewise_constant", "cop.values=[0.1]"])
    assert cfg.cop.breakpoints == () and cfg.cop.values == (0.1,)


def test_table_profile(tmp_path):
    cfg = load_config(write(tmp_path, "cop:\n  profile: table\n  s: [0, 0.5, 1]\n  l: [-0.06, 0.0, 0.18]\n"))
    c = cfg.cop
    assert c.s == (0.0, 0.5, 1.0) and c.l == (-0.06, 0.0, 0.18)
    assert (c.start, c.end, c.breakpoints, c.values) == (0.0, 0.0, (), ())


def test_unused_cop_fields_do_not_change_the_hash(paper):
    a = with_overrides(paper, {"cop.breakpoints": [0.5], "cop.values": [0.0, 0.1]})
    assert a == paper and config_hash(a) == config_hash(paper)


# ---------------------------------------------------------------------------------------------------
# overrides


def test_string_overrides(paper):
    cfg = load_config(None, ["control.kvs=2", "cop.end=0.15", "sim.joint_offset=[1,0,0,0,0]",
                             "control.target=cyclic", "sim.rtol=1e-11", "control.law=2"])
    assert cfg.control.kvs == 2.0 and cfg.cop.end == 0.15 and cfg.control.law == 2
    assert cfg.sim.joint_offset == (1.0, 0.0, 0.0, 0.0, 0.0)
    assert cfg.control.target == "cyclic" and cfg.sim.rtol == 1e-11
    assert load_config(None, ["control.target=3.5"]).control.target == 3.5
    assert load_config(None, [" control.kvs = 3 "]).control.kvs == 3.0


def test_mapping_overrides():
    cfg = load_config(None, {"control.kvs": 2, "sim.velocity_error": (0, 5, 0, 0, 0), "control.target": "cyclic",
                             "path.alpha": np.float64(2.0), "sim.steps": np.int64(3)})
    assert cfg.control.kvs == 2.0 and cfg.sim.velocity_error == (0.0, 5.0, 0.0, 0.0, 0.0)
    assert cfg.path.alpha == 2.0 and cfg.sim.steps == 3 and type(cfg.sim.steps) is int


def test_indexed_override(paper):
    cfg = load_config(None, ["sim.joint_offset[1]=2.5", "sim.velocity_error[-1]=-3"])
    assert cfg.sim.joint_offset == (0.0, 2.5, 0.0, 0.0, 0.0)
    assert cfg.sim.velocity_error == (0.0, 0.0, 0.0, 0.0, -3.0)
    msg = str(pytest.raises(ConfigError, load_config, None, ["sim.joint_offset[5]=1"]).value)
    assert "sim.joint_offset[5]: index out of range (the list has 5 items)" in msg
    msg = str(pytest.raises(ConfigError, load_config, None, ["sim.steps[0]=1"]).value)
    assert "sim.steps: cannot index 20: it is not a list" in msg
    msg = str(pytest.raises(ConfigError, load_config, None, ["robot[0]=1"]).value)
    assert "robot: only a list value can be indexed" in msg


def test_section_override_with_a_mapping(paper):
    cfg = load_config(None, ["robot.torso={mass: 18.0}"])
    assert cfg.robot.torso.mass == 18.0 and cfg.robot.torso.inertia == paper.robot.torso.inertia


def test_overrides_apply_in_order_after_the_file(tmp_path):
    path = write(tmp_path, "control: {kvs: 5}\n")
    assert load_config(path).control.kvs == 5.0
    assert load_config(path, ["control.kvs=1", "control.kvs=7"]).control.kvs == 7.0


def test_a_single_string_is_one_override():
    assert load_config(None, "control.kvs=4").control.kvs == 4.0


@pytest.mark.parametrize(
    "override, key, fragment",
    [
        ("robot.tigh.mass=3", "robot.tigh", "unknown key (did you mean 'thigh'?)"),
        ("contol.kvs=3", "contol", "unknown key (did you mean 'control'?)"),
        ("control.kv=3", "control.kv", "unknown key (did you mean 'kvs'?)"),
        ("control.kvs", "control.kvs", "malformed override: expected KEY=VALUE"),
        ("=3", "(override)", "the key before '=' is empty"),
        ("control..kvs=3", "control..kvs", "malformed key"),
        ("control.kvs.x=1", "control.kvs", "is a value, not a section"),
        ("sim.joint_offset=[1, 2", "sim.joint_offset", "cannot parse the value '[1, 2'"),
        ("control.kvs=", "control.kvs", "expected a number, got null"),
        ("control.kvs=abc", "control.kvs", "expected a number, got the string 'abc'"),
        ("robot=3", "robot", "expected a mapping"),
        ("cop.end=0.5", "cop.end", "0.5 m is beyond the toe (0.2 m)"),
    ],
)
def test_bad_override(tmp_path, override, key, fragment):
    path = write(tmp_path, "control: {law: 1}\n")
    msg = error_of(path, [override])
    assert msg.startswith(f"{path}: {key}: "), msg
    assert fragment in msg, msg
    assert msg.endswith(f" [override: {override.strip()}]"), msg


def test_error_from_a_file_value_is_not_blamed_on_an_override(tmp_path):
    msg = error_of(write(tmp_path, "cop: {end: 0.25}\n"), ["control.kvs=3"])
    assert msg.endswith("cop.end: 0.25 m is beyond the toe (0.2 m)")


def test_with_overrides_returns_a_new_validated_config(paper):
    cell = with_overrides(paper, {"cop.end": 0.15, "control.kvs": 2.0})
    assert cell.cop.end == 0.15 and cell.control.kvs == 2.0 and cell.source == paper.source
    assert paper.cop.end == 0.18  # the original is untouched
    assert with_overrides(paper, ["control.nu=0.5"]).control.nu == 0.5
    assert with_overrides(paper, {}) == paper
    with pytest.raises(ConfigError, match=r"control\.nu: .*0 < nu < 1"):
        with_overrides(paper, {"control.nu": 1.5})
    with pytest.raises(ConfigError, match=r"robot\.foot\.tow: unknown key \(did you mean 'toe'\?\)"):
        with_overrides(paper, {"robot.foot.tow": 0.3})


def test_cross_section_check_after_override(paper):
    # making the foot shorter must re-check the CoP profile
    msg = str(pytest.raises(ConfigError, with_overrides, paper, ["robot.foot.toe=0.1"]).value)
    assert "cop.end: 0.18 m is beyond the toe (0.1 m)" in msg


# ---------------------------------------------------------------------------------------------------
# canonical YAML, round trip, hash


def test_to_yaml_is_in_schema_order_and_round_trips(tmp_path, paper):
    text = to_yaml(paper)
    tops = [line.split(":")[0] for line in text.splitlines() if line and not line.startswith(" ")]
    assert tops == ["robot", "path", "cop", "control", "plant_error", "sim", "analysis"]
    assert "source" not in text
    again = load_config(write(tmp_path, text))
    assert again == paper and to_yaml(again) == text and config_hash(again) == config_hash(paper)


def test_to_dict_is_plain(paper):
    d = paper.to_dict()
    assert list(d) == ["robot", "path", "cop", "control", "plant_error", "sim", "analysis"]
    assert d["path"]["q_end"] == list(PAPER_Q_END)
    assert config_from_dict(d) == paper


def test_round_trip_of_every_profile(tmp_path):
    for i, overrides in enumerate([
        ["cop.profile=piecewise_constant", "cop.breakpoints=[0.25, 0.75]", "cop.values=[0, 0.1, -0.05]"],
        ["cop.profile=table", "cop.s=[0, 0.3, 1]", "cop.l=[-0.06, 0.1, 0.2]", "control.law=2",
         "control.target=2.5"],
    ]):
        cfg = load_config(None, overrides)
        again = load_config(write(tmp_path, to_yaml(cfg), f"{i}.yaml"))
        assert again == cfg and config_hash(again) == config_hash(cfg)


def test_config_hash(paper, tmp_path):
    h = config_hash(paper)
    assert len(h) == 16 and int(h, 16) >= 0
    assert config_hash(load_config()) == h  # deterministic
    assert config_hash(load_config(write(tmp_path, "control: {law: 1}\n"))) == h  # source ignored
    assert config_hash(with_overrides(paper, {"control.kvs": 20.0})) == h  # same value
    changed = {config_hash(with_overrides(paper, {k: v})) for k, v in [
        ("control.kvs", 21.0), ("robot.thigh.mass", 6.9), ("sim.joint_offset[2]", 0.5),
        ("control.target", 3.0), ("analysis.grid", 2001), ("cop.end", 0.17),
    ]}
    assert h not in changed and len(changed) == 6


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    kvs=st.floats(0.0, 1e6),
    alpha=st.floats(1.6, 2.4),  # wide alphas give paths that hit the ground (a config error)
    nu=st.floats(0.0, 1.0, exclude_min=True, exclude_max=True),
    epsilon=st.floats(1e-9, 10.0),
    offset=st.lists(st.floats(-30.0, 30.0), min_size=5, max_size=5),
    target=st.one_of(st.just("cyclic"), st.floats(1e-6, 100.0)),
)
def test_round_trip_property(tmp_path, paper, kvs, alpha, nu, epsilon, offset, target):
    cfg = with_overrides(paper, {"control.kvs": kvs, "path.alpha": alpha, "control.nu": nu,
                                 "control.epsilon": epsilon, "sim.joint_offset": offset,
                                 "control.target": target})
    path = write(tmp_path, to_yaml(cfg), "prop.yaml")
    again = load_config(path)
    assert again == cfg
    assert config_hash(again) == config_hash(cfg)
    assert again.control.kvs == kvs and again.sim.joint_offset == tuple(offset)


_LEAVES = [k for k, _ in leaves(load_config().to_dict())]
_ANY = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
              st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=6)),
    lambda children: st.one_of(st.lists(children, max_size=6),
                               st.dictionaries(st.text(max_size=4), children, max_size=3)),
    max_leaves=8,
)


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.sampled_from(_LEAVES + ["robot", "cop", "sim", "robot.foot"]), _ANY, max_size=3))
def test_any_mapping_override_gives_a_config_or_a_one_line_error(overrides):
    try:
        cfg = load_config(None, overrides)
    except ConfigError as exc:
        assert "\n" not in str(exc) and str(exc).startswith(PACKAGED_SOURCE + ": ")
    else:
        assert isinstance(cfg, Config)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.text(max_size=30), max_size=3))
def test_any_override_string_gives_a_config_or_a_one_line_error(strings):
    try:
        load_config(None, strings)
    except ConfigError as exc:
        assert "\n" not in str(exc)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(max_size=80))
def test_any_file_gives_a_config_or_a_one_line_error(tmp_path, text):
    path = tmp_path / "fuzz.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        load_config(path)
    except ConfigError as exc:
        assert "\n" not in str(exc) and str(exc).startswith(f"{path}: ")


# ---------------------------------------------------------------------------------------------------
# double support of q^d(1): the hook into copwalk.model


def swing_ankle(robot, q_rad) -> np.ndarray:
    """Swing ankle (x, z) relative to the stance ankle, written independently of copwalk.model.

    Absolute link directions are measured from the upward vertical towards +x: angle b is the unit
    vector (sin b, cos b).
    """
    q1, q2, q3, q4, q5 = q_rad
    b1 = q5  # stance shank, ankle -> knee
    b2 = q5 - q1  # stance thigh, knee -> hip
    b3 = b2 - q2 + math.pi  # torso
    b4 = b3 + q4  # swing thigh, hip -> knee
    b5 = b4 + q3  # swing shank, knee -> ankle

    def u(b):
        return np.array([math.sin(b), math.cos(b)])

    ls, lt = robot.shank.length, robot.thigh.length
    return ls * u(b1) + lt * u(b2) + lt * u(b4) + ls * u(b5)


def test_paper_q_end_is_double_support_by_independent_kinematics(paper):
    x, z = swing_ankle(paper.robot, paper.path.q_end_rad)
    assert x == pytest.approx(0.4606, abs=1e-3)  # step length
    assert abs(z) < 1e-4
    _, z_mid = swing_ankle(paper.robot, paper.path.q_mid_rad)
    assert z_mid > 0.04  # swing foot lifted at mid-step


def test_double_support_check_rejects_a_lifted_foot():
    """The check needs the model, so it runs when the Problem is built (config stays a leaf)."""
    from copwalk.problem import Problem

    assert load_config().path.q_end == PAPER_Q_END
    with pytest.raises(ConfigError) as info:
        Problem.from_config(load_config(None, ["path.q_end[0]=10"]))
    msg = str(info.value)
    assert msg.startswith(f"{PACKAGED_SOURCE}: path.q_end: not a double-support configuration: swing ankle is ")
    assert "mm off the ground" in msg and "limit 1 mm" in msg
    expected_mm = abs(swing_ankle(load_config().robot, np.radians([10, *PAPER_Q_END[1:]]))[1]) * 1e3
    assert f"{expected_mm:.3g} mm" in msg


def test_config_alone_does_not_need_the_model():
    """Loading a config imports nothing of the model: the physical checks belong to the Problem."""
    import subprocess

    code = ("import sys; from copwalk.config import load_config\n"
            "assert load_config(None, ['path.q_end[0]=10']).path.q_end[0] == 10.0\n"
            "assert not any(m.startswith(('copwalk.core', 'copwalk.problem', 'numba')) for m in sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_model_swing_ankle_height_matches_independent_kinematics(paper):
    from copwalk.core.biped import swing_foot_height
    from copwalk.problem import Problem
    from copwalk.problem.model import pack_robot

    rng = np.random.default_rng(0)
    qs = [paper.path.q_end_rad, paper.path.q_mid_rad] + [
        paper.path.q_end_rad + rng.uniform(-0.3, 0.3, 5) for _ in range(20)]
    p = pack_robot(paper.robot)
    for q in qs:
        assert swing_foot_height(p, q) == pytest.approx(swing_ankle(paper.robot, q)[1], abs=1e-12)
    with pytest.raises(ConfigError, match=r"path\.q_end: not a double-support configuration"):
        Problem.from_config(load_config(None, ["path.q_end[0]=10"]))


def test_package_re_exports_load_config_lazily():
    import subprocess

    code = "import sys, copwalk; assert 'copwalk.config' not in sys.modules; assert copwalk.load_config().control.law == 1"
    subprocess.run([sys.executable, "-c", code], check=True)
    import copwalk

    assert copwalk.load_config is load_config
    assert isinstance(copwalk.__version__, str) and copwalk.__version__


def test_the_optimize_section_is_in_the_yaml_only_when_set(paper, tmp_path):
    """Left out at its packaged default, so that every earlier config keeps its hash."""
    assert "optimize" not in to_yaml(paper)
    changed = with_overrides(paper, {"optimize.speed": 1.2})
    text = to_yaml(changed)
    assert "optimize:" in text and config_hash(changed) != config_hash(paper)
    again = load_config(write(tmp_path, text))
    assert again == changed and again.optimize.speed == 1.2
