"""The config-key contract (copwalk/config/keys.py): every schema field carries its Key, the hash rule
(a key added after 0.1 is omitted at its default), defaults read from the schema by the validators,
one unit table, and the codes and names the config accepts matching the registries."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml

from copwalk.config import ConfigError, config_hash, load_config, to_yaml, unit_of, with_overrides
from copwalk.config import keys as K
from copwalk.config import schema
from copwalk.config.schema import Config

# The keys of the fixed hash scheme: always in the canonical dict when their section is. A new key
# belongs in none of these lists: it gives since= (and a default) and is left out at its default, so
# no existing config's hash changes. Adding a name here changes every hash of its section.
FIXED_SCHEME = (
    "robot", "robot.gravity", "robot.rotor_inertia", "robot.foot", "robot.foot.height", "robot.foot.heel",
    "robot.foot.toe", *(f"robot.{link}.{k}" for link in ("torso", "thigh", "shank")
                        for k in ("", "length", "mass", "com", "inertia")),
    "path", "path.q_end", "path.dq_end", "path.q_mid", "path.alpha",
    "cop", "cop.profile", "cop.start", "cop.end", "cop.breakpoints", "cop.values", "cop.s", "cop.l",
    "control", "control.law", "control.kvs", "control.target", "control.nu", "control.epsilon",
    "plant_error", *(f"plant_error.{link}.{k}" for link in ("torso", "thigh", "shank") for k in ("", "mass", "inertia")),
    "sim", "sim.steps", "sim.speed_factor", "sim.joint_offset", "sim.velocity_error", "sim.rtol", "sim.atol",
    "sim.max_time", "analysis", "analysis.grid", "analysis.phase_curves", "analysis.map_samples",
)
# the sections added after 0.1 (omitted whole at their default); their first keys are their own scheme
LATER_SECTIONS = {
    "optimize": ("objective", "free", "speed", "speed_tol", "clearance", "torque_limit", "rz_margin", "mu", "rho_max",
                 "j_max", "gsn_max", "basin_width_min", "max_change", "grid", "max_iter", "starts", "perturb", "seed"),
    "actuators": ("torque_limit",),
    "terrain": ("distribution", "sigma", "heights", "seed", "slope"),
    "push": ("point", "phases", "margin", "angle", "max_impulse", "tolerance", "recovery_steps"),
    "mfpt": ("bins", "sdot_min", "sdot_max", "samples", "mc_steps", "section"),
}


def walk(cls=Config, prefix=""):
    """(dotted key, field, owning class) for every key of the schema, depth first."""
    for f in K.keys(cls):
        dotted = f"{prefix}{f.name}".rstrip(".")
        yield dotted, f, cls
        sub = K.section_type(cls, f.name)
        if sub is not None:
            yield from walk(sub, dotted + ".")


ALL = list(walk())


def _without_since(keys):
    return {k for k, f, _ in keys if K.key_of(f).since is None}


@pytest.mark.parametrize("dotted, f, cls", ALL, ids=[k for k, _, _ in ALL])
def test_every_field_is_a_declared_key(dotted, f, cls):
    k = f.metadata.get(K.META)
    assert isinstance(k, K.Key), f"{cls.__name__}.{f.name}: made without copwalk.config.keys.key / section"
    assert k.doc, dotted
    assert isinstance(k.unit, str), dotted
    if k.since is not None:  # the hash rule: omitted at its default, so it must have one
        assert K.has_default(f), dotted
        assert len(k.since) == 10 and k.since > "2026-01-01", dotted  # a date, YYYY-MM-DD
    if K.has_default(f) and k.check is not None and K.section_type(cls, f.name) is None:
        default = K.default_of(f)
        if default is not None and not isinstance(default, tuple):
            assert k.check(default) is None, f"{dotted}: its default {default!r} fails its own check"
    if k.choices is not None and K.has_default(f):
        assert K.default_of(f) in k.choices, dotted


def test_the_fixed_scheme_is_frozen_and_later_keys_give_since():
    plain = {k for k in _without_since(ALL)}
    fixed = {k.rstrip(".") for k in FIXED_SCHEME}
    later = {s for s in LATER_SECTIONS} | {f"{s}.{k}" for s, names in LATER_SECTIONS.items() for k in names}
    assert not (plain - fixed - later), f"keys without since= outside the fixed scheme: {sorted(plain - fixed - later)}"
    assert not (fixed - plain), f"fixed-scheme keys now with since= or gone: {sorted(fixed - plain)}"
    for s in LATER_SECTIONS:
        assert s not in plain, f"section {s} was added after 0.1: it needs since="
    for dotted in ("sim.restart", "robot.joint_limits"):  # added later to a fixed section
        assert K.lookup(Config, dotted).since is not None, dotted


def test_a_key_with_since_is_left_out_at_its_default():
    @dataclasses.dataclass(frozen=True)
    class Section:
        a: float = K.key(unit="m", doc="first")
        b: float = K.key(1.0, unit="m", doc="of the scheme, with a default: always written")
        c: float = K.key(2.0, unit="m", doc="added later", since="2026-12-24")

    assert K.canonical(Section(0.5)) == {"a": 0.5, "b": 1.0}
    assert K.canonical(Section(0.5, c=3.0)) == {"a": 0.5, "b": 1.0, "c": 3.0}
    with pytest.raises(TypeError, match="needs a default"):
        K.key(unit="m", doc="later but required", since="2026-12-24")
    with pytest.raises(TypeError, match="immutable"):
        K.key([0.0], unit="m", doc="a list")


def test_every_key_at_its_default_leaves_the_paper_hash():
    paper = load_config()
    text = to_yaml(paper)
    for dotted, f, _ in ALL:
        if K.key_of(f).since is not None:
            assert f"{dotted.rsplit('.', 1)[-1]}:" not in text, dotted
    assert config_hash(paper) == "0064ec41ec1dc4cf"  # the 0.1 hash (tests/config/test_config_hashes.py: all)


def test_the_validators_take_the_defaults_from_the_schema(monkeypatch):
    paper = load_config()
    for name in ("optimize", "actuators", "terrain", "push", "mfpt"):
        sec = getattr(paper, name)
        assert sec == type(sec)(), name  # the packaged config gives none of these: all from the schema
    assert paper.sim.restart == K.default(schema.SimConfig, "restart")
    assert paper.robot.joint_limits is None
    # a default changed in the schema alone changes what the validator builds
    phases = next(f for f in dataclasses.fields(schema.PushConfig) if f.name == "phases")
    monkeypatch.setattr(phases, "default", 7)
    assert load_config().push.phases == 7


def test_an_unknown_top_level_key_named_like_a_provenance_field_is_refused(tmp_path):
    path = tmp_path / "c.yaml"
    for name in K.NOT_KEYS:
        path.write_text(f"{name}: x\n")
        with pytest.raises(ConfigError, match=f"{name}: unknown key"):
            load_config(path)


def test_units_come_from_the_schema_for_every_key():
    from copwalk.plots.sweep import key_unit
    from copwalk.storage.labels import key_units

    for dotted, f, _ in ALL:
        unit = K.key_of(f).unit
        assert unit_of(dotted) == key_units(dotted) == unit
        shown = key_unit(dotted)
        assert shown == ("–" if unit == "1" else unit.replace("^2", "²")), dotted
    assert key_units("sim.joint_offset[2]") == "deg" and key_units("robot.torso.mass") == "kg"
    assert key_units("plant_error.torso.mass") == "1" and key_units("cop.s") == "1" and key_units("cop.l") == "m"
    assert key_units("nothing.here") == key_unit("nothing.here") == ""
    with pytest.raises(KeyError):
        unit_of("robot.torso.weight")


def test_codes_and_names_match_the_registries():
    from copwalk.problem.laws import LAWS
    from copwalk.problem.profiles import PROFILES

    assert {code: law.title for code, law in LAWS.items()} == schema.CONTROL_LAWS
    assert tuple(PROFILES) == schema.COP_PROFILES
    control = {f.name for f in dataclasses.fields(schema.ControlConfig)}
    cop = {f.name for f in dataclasses.fields(schema.CopConfig)}
    for law in LAWS.values():
        assert set(law.keys) <= control, law
    for profile in PROFILES.values():
        assert set(profile.keys) <= cop, profile
    # an unregistered code is refused where the law is looked up (the registry sits above config)
    from copwalk.problem import Problem

    with pytest.raises(ConfigError, match=r"3 is not a control law: expected 1 \(CoP tracked\), 2 \(CoP monitored\)"):
        Problem.build(load_config(overrides=["control.law=3"]))
    with pytest.raises(ConfigError, match=r"control.law: 0 is not a control law"):
        load_config(overrides=["control.law=0"])


# ---- robot.joint_limits ------------------------------------------------------------------------


def test_joint_limits_validate_round_trip_and_reach_the_problem(tmp_path):
    from copwalk.problem import Problem

    limits = [[-30, 60], None, [0, 90.5], None, [-45, 45]]
    cfg = load_config(overrides={"robot.joint_limits": limits})
    assert cfg.robot.joint_limits == ((-30.0, 60.0), None, (0.0, 90.5), None, (-45.0, 45.0))
    assert config_hash(cfg) != config_hash(load_config())
    path = tmp_path / "c.yaml"
    path.write_text(to_yaml(cfg))
    assert yaml.safe_load(path.read_text())["robot"]["joint_limits"] == [[-30.0, 60.0], None, [0.0, 90.5], None,
                                                                         [-45.0, 45.0]]
    again = load_config(path)
    assert again == cfg and config_hash(again) == config_hash(cfg)
    assert with_overrides(cfg, ["robot.joint_limits=null"]) == load_config()
    got = Problem.build(cfg).joint_limits
    assert got.shape == (5, 2) and got.dtype == np.float64
    deg = math.pi / 180.0  # the schema's degrees to radians (PathConfig.*_rad), bit for bit
    np.testing.assert_array_equal(got[0], [-30.0 * deg, 60.0 * deg])
    assert (got[1] == [-np.inf, np.inf]).all() and got[2, 1] == 90.5 * deg
    assert (Problem.build(load_config()).joint_limits == np.tile([-np.inf, np.inf], (5, 1))).all()


@pytest.mark.parametrize("value, key, fragment", [
    ("[[0, 1]]", "robot.joint_limits", "a list of 5 items (one per joint q1, q2, q3, q4, q5"),
    ("[0, 1, 2, 3, 4]", "robot.joint_limits[0]", "expected a list of 2 numbers, got 0"),
    ("[null, [10, 5], null, null, null]", "robot.joint_limits[1]", "q2: the lower bound 10 must be below the upper bound 5"),
    ("[null, null, [1, 1], null, null]", "robot.joint_limits[2]", "q3: the lower bound 1 must be below"),
    ("[null, null, null, [0, .inf], null]", "robot.joint_limits[3][1]", "expected a finite number"),
    ("[null, null, null, null, [0, x]]", "robot.joint_limits[4][1]", "expected a number, got the string 'x'"),
    ("paper", "robot.joint_limits", "expected null or a list of 5"),
])
def test_bad_joint_limits_are_one_line_naming_the_item(value, key, fragment):
    with pytest.raises(ConfigError) as info:
        load_config(overrides=[f"robot.joint_limits={value}"])
    text = str(info.value)
    assert "\n" not in text and f": {key}: " in text and fragment in text, text


def test_the_validators_take_checks_and_units_from_the_schema(monkeypatch):
    import types

    grid = K.field_of(schema.AnalysisConfig, "grid")
    strict = dataclasses.replace(K.key_of(grid), check=K.at_least(60))
    assert load_config(overrides=["analysis.grid=55"]).analysis.grid == 55
    monkeypatch.setattr(grid, "metadata", types.MappingProxyType({K.META: strict}))
    with pytest.raises(ConfigError, match="analysis.grid: must be >= 60, got 55"):
        load_config(overrides=["analysis.grid=55"])
    # a problem ending on the value carries the key's unit
    for override, text in (("push.max_impulse=-1", "push.max_impulse: must be > 0, got -1 N s"),
                           ("terrain.sigma=0.5", "terrain.sigma: must be <= 0.2 (more is not walking ground for this "
                                                 "robot), got 0.5 m"),
                           ("robot.torso.length=0", "robot.torso.length: 0 m: a link length must be > 0")):
        with pytest.raises(ConfigError) as info:
            load_config(overrides=[override])
        assert text in str(info.value)


def test_the_validator_reads_every_key_of_the_schema(monkeypatch):
    # a key declared in schema.py but never read by its section's builder would be accepted and dropped
    from copwalk.config import access, validate

    read = set()
    real_get = validate._get

    def spy(sec, name, key, *default):
        read.add(access._join(key, name))
        return real_get(sec, name, key, *default)

    monkeypatch.setattr(validate, "_get", spy)
    monkeypatch.setattr(access, "_get", spy)  # the typed readers (_number, _named) live there
    load_config()
    load_config(overrides=["cop.profile=table", "cop.s=[0, 1]", "cop.l=[0, 0.1]"])
    load_config(overrides=["cop.profile=piecewise_constant", "cop.breakpoints=[0.5]", "cop.values=[0, 0.1]"])
    load_config(overrides=["actuators.torque_limit=100"])
    load_config(overrides=["path.bezier=[[0, 1, 2, 3], [0, 1, 2, 3], [0, 1, 2, 3], [0, 1, 2, 3], [0, 1, 2, 3]]"])
    assert {k for k, _, _ in ALL} - read == set()
