"""Configuration: the one place where YAML becomes validated, frozen parameters.

>>> from copwalk.config import load_config, with_overrides, to_yaml, config_hash
>>> cfg = load_config()                                   # the paper (copwalk/data/paper.yaml)
>>> cfg = load_config("my.yaml", ["control.kvs=2"])       # my.yaml merged over the paper, then --set
>>> cell = with_overrides(cfg, {"cop.end": 0.15})         # a new, re-validated Config

Contract
--------
* A user file is merged over the packaged ``paper.yaml``: any key it does not give keeps the paper's
  value, so ``control: {law: 2}`` is a complete file. An empty section (``robot:``) keeps the defaults.
* Overrides are ``"dotted.key=value"`` strings (the value is read as YAML, so ``[1, 0, 0, 0, 0]``,
  ``cyclic`` and ``1e-9`` work) or a mapping ``{dotted key: value}`` (values taken as given). The last
  component may index a list: ``sim.joint_offset[0]=2``. Overrides are applied in order after the merge.
* Everything is validated once, here; any problem raises :class:`ConfigError` whose ``str`` is one
  line ``<source>: <dotted.key>: <problem>``. When the offending value came from an override the line
  ends with ``[override: key=value]``.
* Units are the file's: angles in degrees (``PathConfig.*_rad`` give radians), lengths in m, masses in
  kg, inertias in kg m^2 about the link's proximal joint, times in s.
* Numbers are stored as ``float`` (ints accepted, booleans rejected), lists as tuples. Fields that the
  chosen CoP profile does not use are reset to their empty defaults, so they never change the hash.
* :func:`to_yaml` is canonical (schema order, no comments, ``source`` excluded) and round-trips through
  :func:`load_config`; :func:`config_hash` hashes it. ``Config`` equality ignores ``source``.

YAML is read with a ``yaml.SafeLoader`` subclass (no Python object tags, exactly as safe as
``yaml.safe_load``) that adds two fixes: exponent floats without a dot (``1e-9``, a string in YAML 1.1)
are floats, and duplicate keys are an error instead of silently keeping the last one.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import hashlib
import math
import numbers
import re
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

__all__ = [
    "AnalysisConfig",
    "Config",
    "ConfigError",
    "ControlConfig",
    "CopConfig",
    "FootParams",
    "LinkError",
    "LinkParams",
    "PACKAGED_SOURCE",
    "PathConfig",
    "PlantErrorConfig",
    "RobotConfig",
    "SimConfig",
    "config_from_dict",
    "config_hash",
    "load_config",
    "to_yaml",
    "with_overrides",
]

PACKAGED_SOURCE = "<packaged paper.yaml>"
COP_PROFILES = ("linear", "piecewise_constant", "table")
DOUBLE_SUPPORT_TOL = 1e-3  # m, |swing ankle height| allowed at q^d(1)
_FOOT_TOL = 1e-12  # m, so that a CoP exactly on the heel or toe is accepted despite rounding


# ---------------------------------------------------------------------------------------------------
# the schema


@dataclass(frozen=True, slots=True)
class LinkParams:
    length: float  # m
    mass: float  # kg
    com: float  # m, from the proximal joint (hip for torso and thigh, knee for shank)
    inertia: float  # kg m^2, about the proximal joint


@dataclass(frozen=True, slots=True)
class FootParams:
    height: float  # h_p, ankle above the sole, m
    heel: float  # l_min, heel at x = -heel from the ankle, m
    toe: float  # l_max, toe at x = +toe, m


@dataclass(frozen=True, slots=True)
class RobotConfig:
    gravity: float  # m/s^2
    rotor_inertia: float  # kg m^2, hip and knee motors
    foot: FootParams
    torso: LinkParams
    thigh: LinkParams
    shank: LinkParams


@dataclass(frozen=True, slots=True)
class PathConfig:
    q_end: tuple[float, ...]  # q^d(1), deg
    dq_end: tuple[float, ...]  # dq^d(1)/ds, deg per unit s
    q_mid: tuple[float, ...]  # q^d(0.5), deg
    alpha: float  # eq. (15)

    @property
    def q_end_rad(self) -> np.ndarray:
        return np.radians(np.array(self.q_end, dtype=np.float64))

    @property
    def dq_end_rad(self) -> np.ndarray:
        return np.radians(np.array(self.dq_end, dtype=np.float64))

    @property
    def q_mid_rad(self) -> np.ndarray:
        return np.radians(np.array(self.q_mid, dtype=np.float64))


@dataclass(frozen=True, slots=True)
class CopConfig:
    """Desired CoP l^d(s), m from the stance ankle.

    ``linear``: from ``start`` at s = 0 to ``end`` at s = 1. ``piecewise_constant``: ``values[i]`` on
    the i-th of the intervals cut by the interior ``breakpoints``. ``table``: linear interpolation of
    ``l`` over the knots ``s`` (0 to 1).
    """

    profile: str
    start: float = 0.0
    end: float = 0.0
    breakpoints: tuple[float, ...] = ()
    values: tuple[float, ...] = ()
    s: tuple[float, ...] = ()
    l: tuple[float, ...] = ()  # noqa: E741 (the paper's symbol)


@dataclass(frozen=True, slots=True)
class ControlConfig:
    law: int  # 1: CoP tracked (eqs. 17-23); 2: CoP monitored (eqs. 27-31)
    kvs: float  # K_vs of eq. (28)
    target: str | float  # law 2's sdot_c: "cyclic" or a constant, 1/s
    nu: float  # eq. (19), 0 < nu < 1
    epsilon: float  # eq. (18), s


@dataclass(frozen=True, slots=True)
class LinkError:
    mass: float  # relative: plant mass = (1 + mass) * model mass
    inertia: float  # relative: plant joint inertia = (1 + inertia) * model joint inertia


@dataclass(frozen=True, slots=True)
class PlantErrorConfig:
    torso: LinkError
    thigh: LinkError
    shank: LinkError


@dataclass(frozen=True, slots=True)
class SimConfig:
    steps: int
    speed_factor: float
    joint_offset: tuple[float, ...]  # deg
    velocity_error: tuple[float, ...]  # deg/s
    rtol: float
    atol: float
    max_time: float  # s


@dataclass(frozen=True, slots=True)
class AnalysisConfig:
    grid: int
    phase_curves: int
    map_samples: int


@dataclass(frozen=True, slots=True)
class Config:
    robot: RobotConfig
    path: PathConfig
    cop: CopConfig
    control: ControlConfig
    plant_error: PlantErrorConfig
    sim: SimConfig
    analysis: AnalysisConfig
    source: str = field(default="<dict>", compare=False)

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict in schema order (lists, floats, ints, str), without ``source``."""
        return _as_plain(self)


def _as_plain(obj) -> dict[str, Any]:
    out = {}
    for f in dataclasses.fields(obj):
        if f.name == "source":
            continue
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            v = _as_plain(v)
        elif isinstance(v, tuple):
            v = list(v)
        out[f.name] = v
    return out


def _schema_of(cls) -> dict[str, Any]:
    """{key: sub-schema for a section, None for a value}, in field order."""
    hints = typing.get_type_hints(cls)
    tree = {}
    for f in dataclasses.fields(cls):
        if f.name == "source":
            continue
        t = hints[f.name]
        tree[f.name] = _schema_of(t) if dataclasses.is_dataclass(t) else None
    return tree


_SCHEMA = _schema_of(Config)


# ---------------------------------------------------------------------------------------------------
# errors


class ConfigError(Exception):
    """A configuration problem; ``str`` is one line ``<source>: <dotted.key>: <problem>``."""

    def __init__(self, source: str, key: str, problem: str):
        super().__init__(source, key, problem)
        self.source = source
        self.key = key
        self.problem = problem

    def __str__(self) -> str:
        parts = [self.source, self.key, self.problem] if self.key else [self.source, self.problem]
        return ": ".join(" ".join(str(p).split()) for p in parts)


class _Invalid(Exception):
    """Raised by the validators; turned into a ConfigError with the source attached."""

    def __init__(self, key: str, problem: str):
        super().__init__(key, problem)
        self.key = key
        self.problem = problem


def _join(prefix: str, name) -> str:
    return f"{prefix}.{name}" if prefix else str(name)


def _unknown_key(key: str, name, valid: Iterable[str]) -> _Invalid:
    valid = list(valid)
    match = difflib.get_close_matches(str(name), valid, n=1, cutoff=0.6)
    hint = f"did you mean {match[0]!r}?" if match else "valid keys: " + ", ".join(valid)
    return _Invalid(key, f"unknown key ({hint})")


def _describe(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, (bool, np.bool_)):
        return f"a boolean ({str(bool(v)).lower()})"
    if isinstance(v, str):
        return f"the string {v!r}"
    if isinstance(v, Mapping):
        return "a mapping"
    if isinstance(v, (list, tuple)):
        return f"a list of {len(v)}"
    if isinstance(v, numbers.Number):
        return f"{v!r}"
    return f"a {type(v).__name__}"


def _fmt(x: float) -> str:
    return f"{x:.6g}"


# ---------------------------------------------------------------------------------------------------
# YAML


class _Loader(yaml.SafeLoader):
    """SafeLoader + YAML 1.2 exponent floats (``1e-9``) + duplicate keys rejected."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:  # unhashable key: let SafeLoader report it
                    continue
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"found duplicate key {key!r}", key_node.start_mark,
                    )
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _yaml_problem(exc: yaml.YAMLError) -> tuple[str, str]:
    """(where, what) of a PyYAML error, e.g. ("line 3, column 7", "mapping values are not allowed")."""
    mark = getattr(exc, "problem_mark", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    what = getattr(exc, "problem", None) or (str(exc).splitlines() or ["invalid YAML"])[0]
    return where, what


def _parse_yaml(text: str, source: str):
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        where, what = _yaml_problem(exc)
        raise ConfigError(source, where, f"YAML syntax error: {what}") from None


def _read_file(path: str | Path, source: str):
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ConfigError(source, "", "cannot read file: not UTF-8 text") from None
    except OSError as exc:
        raise ConfigError(source, "", f"cannot read file: {exc.strerror or exc}") from None
    return _parse_yaml(text, source)


@functools.lru_cache(maxsize=1)
def _packaged_text() -> str:
    return resources.files("copwalk").joinpath("data/paper.yaml").read_text(encoding="utf-8")


@functools.lru_cache(maxsize=1)
def _packaged_defaults() -> dict:
    raw = _parse_yaml(_packaged_text(), PACKAGED_SOURCE)
    if not isinstance(raw, dict):
        raise ConfigError(PACKAGED_SOURCE, "", "expected a mapping at the top level")
    return raw


# ---------------------------------------------------------------------------------------------------
# merge and overrides (on raw nested dicts)


def _merge(base: dict, over, prefix: str, schema: dict) -> dict:
    """Deep-merge ``over`` into ``base`` (in place). Unknown keys are copied (validation rejects them)."""
    if over is None:
        return base
    if not isinstance(over, Mapping):
        what = f"section {prefix!r}" if prefix else "the top level"
        keys = ", ".join(schema)
        raise _Invalid(prefix, f"expected a mapping for {what} (keys {keys}), got {_describe(over)}")
    for k, v in over.items():
        sub = schema.get(k) if isinstance(k, str) else None
        if sub is not None:
            if not isinstance(base.get(k), dict):
                base[k] = {}
            _merge(base[k], v, _join(prefix, k), sub)
        else:
            base[k] = copy.deepcopy(v)
    return base


_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[\s*(-?[0-9]+)\s*\])?$")


def _parse_overrides(overrides) -> list[tuple[str, Any, str]]:
    """[(dotted key, value, text for messages)] from strings ``key=value`` or a mapping."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        overrides = [overrides]
    if isinstance(overrides, Mapping):
        return [(str(k).strip(), v, f"{k}={v!r}") for k, v in overrides.items()]
    out = []
    for item in overrides:
        if not isinstance(item, str):
            raise _Invalid("(override)", f"expected a 'KEY=VALUE' string, got {_describe(item)}")
        text = item.strip()
        key, eq, value_text = text.partition("=")
        key = key.strip()
        if not eq:
            raise _Invalid(key or "(override)",
                           f"malformed override: expected KEY=VALUE, e.g. control.kvs=2 [override: {text}]")
        if not key:
            raise _Invalid("(override)", f"malformed override: the key before '=' is empty [override: {text}]")
        try:
            value = yaml.load(value_text, Loader=_Loader)  # noqa: S506
        except yaml.YAMLError as exc:
            raise _Invalid(key, f"cannot parse the value {value_text.strip()!r} as YAML: "
                                f"{_yaml_problem(exc)[1]} [override: {text}]") from None
        out.append((key, value, text))
    return out


def _apply_override(raw: dict, dotted: str, value) -> None:
    parts = dotted.split(".")
    node: dict | None = _SCHEMA
    target = raw
    prefix = ""
    for i, part in enumerate(parts):
        m = _PART.match(part.strip())
        if m is None:
            raise _Invalid(dotted, "malformed key: expected dotted names such as control.kvs, "
                                   "optionally indexed on the last one (sim.joint_offset[0])")
        name, index = m.groups()
        key = _join(prefix, name)
        if node is None:
            raise _Invalid(prefix, f"is a value, not a section: cannot set {dotted!r}")
        if name not in node:
            raise _unknown_key(key, name, node)
        sub = node[name]
        last = i == len(parts) - 1
        if index is not None and (not last or sub is not None):
            raise _Invalid(key, "only a list value can be indexed, as the last key component")
        if not last:
            if sub is not None and not isinstance(target.get(name), dict):
                target[name] = {}
            target = target.get(name) if sub is not None else None
            node, prefix = sub, key
            continue
        if sub is not None:  # a whole section given as a mapping: merge into it
            if not isinstance(target.get(name), dict):
                target[name] = {}
            _merge(target[name], value, key, sub)
        elif index is None:
            target[name] = value
        else:
            current = target.get(name)
            if not isinstance(current, (list, tuple)):
                raise _Invalid(key, f"cannot index {_describe(current)}: it is not a list")
            j = int(index)
            if not -len(current) <= j < len(current):
                raise _Invalid(f"{key}[{index}]", f"index out of range (the list has {len(current)} items)")
            current = list(current)
            current[j] = value
            target[name] = current


def _related(error_key: str, override_key: str) -> bool:
    a, b = error_key.replace(" ", ""), override_key.replace(" ", "")
    return any(x == y or x.startswith(y + ".") or x.startswith(y + "[") for x, y in ((a, b), (b, a)))


# ---------------------------------------------------------------------------------------------------
# typed access


def _section(raw, key: str, cls) -> Mapping:
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise _Invalid(key, f"expected a mapping, got {_describe(raw)}")
    valid = [f.name for f in dataclasses.fields(cls) if f.name != "source"]
    for k in raw:
        if k not in valid:
            raise _unknown_key(_join(key, k), k, valid)
    return raw


_MISSING = object()


def _get(sec: Mapping, name: str, key: str, default=_MISSING):
    if name in sec:
        return sec[name]
    if default is _MISSING:
        raise _Invalid(_join(key, name), "missing key")
    return default


def _is_real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _real(v, key: str) -> float:
    if not _is_real(v):
        raise _Invalid(key, f"expected a number, got {_describe(v)}")
    x = float(v)
    if not math.isfinite(x):
        raise _Invalid(key, f"expected a finite number, got {x}")
    return x


def _integer(v, key: str) -> int:
    if not isinstance(v, numbers.Integral) or isinstance(v, (bool, np.bool_)):
        raise _Invalid(key, f"expected an integer, got {_describe(v)}")
    return int(v)


def _text(v, key: str) -> str:
    if not isinstance(v, str):
        raise _Invalid(key, f"expected a string, got {_describe(v)}")
    return v


def _reals(v, key: str, n: int | None = None) -> tuple[float, ...]:
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if not isinstance(v, (list, tuple)):
        want = f"a list of {n} numbers" if n is not None else "a list of numbers"
        raise _Invalid(key, f"expected {want}, got {_describe(v)}")
    if n is not None and len(v) != n:
        raise _Invalid(key, f"expected a list of exactly {n} numbers, got {len(v)}")
    return tuple(_real(x, f"{key}[{i}]") for i, x in enumerate(v))


def _require(ok: bool, key: str, problem: str) -> None:
    if not ok:
        raise _Invalid(key, problem)


# ---------------------------------------------------------------------------------------------------
# sections


def _build_link(raw, key: str) -> LinkParams:
    sec = _section(raw, key, LinkParams)
    length = _real(_get(sec, "length", key), f"{key}.length")
    mass = _real(_get(sec, "mass", key), f"{key}.mass")
    com = _real(_get(sec, "com", key), f"{key}.com")
    inertia = _real(_get(sec, "inertia", key), f"{key}.inertia")
    _require(length > 0, f"{key}.length", f"{_fmt(length)} m: a link length must be > 0")
    _require(mass > 0, f"{key}.mass", f"{_fmt(mass)} kg: a link mass must be > 0")
    _require(0 <= com <= length, f"{key}.com",
             f"{_fmt(com)} m: the centre of mass must lie on the link, 0 <= com <= length ({_fmt(length)} m)")
    _require(inertia > 0, f"{key}.inertia", f"{_fmt(inertia)} kg m^2: an inertia must be > 0")
    mc2 = mass * com**2
    _require(inertia >= mc2, f"{key}.inertia",
             f"{_fmt(inertia)} kg m^2 about the joint is less than mass*com^2 = {mc2:.3g} kg m^2 "
             f"(the inertia about the centre of mass would be negative)")
    return LinkParams(length, mass, com, inertia)


def _build_foot(raw, key: str) -> FootParams:
    sec = _section(raw, key, FootParams)
    height = _real(_get(sec, "height", key), f"{key}.height")
    heel = _real(_get(sec, "heel", key), f"{key}.heel")
    toe = _real(_get(sec, "toe", key), f"{key}.toe")
    _require(height > 0, f"{key}.height", f"{_fmt(height)} m: the ankle height h_p must be > 0")
    _require(heel >= 0, f"{key}.heel",
             f"{_fmt(heel)} m: heel is the distance l_min behind the ankle (heel at x = -heel), must be >= 0")
    _require(toe > 0, f"{key}.toe", f"{_fmt(toe)} m: toe is l_max in front of the ankle, must be > 0")
    # heel >= 0 and toe > 0 already make the CoP interval [-heel, toe] non-empty (length heel + toe > 0)
    return FootParams(height, heel, toe)


def _build_robot(raw) -> RobotConfig:
    sec = _section(raw, "robot", RobotConfig)
    gravity = _real(_get(sec, "gravity", "robot"), "robot.gravity")
    rotor = _real(_get(sec, "rotor_inertia", "robot"), "robot.rotor_inertia")
    _require(gravity > 0, "robot.gravity", f"{_fmt(gravity)} m/s^2: gravity must be > 0")
    _require(rotor >= 0, "robot.rotor_inertia", f"must be >= 0, got {_fmt(rotor)} kg m^2")
    foot = _build_foot(_get(sec, "foot", "robot"), "robot.foot")
    links = {name: _build_link(_get(sec, name, "robot"), f"robot.{name}") for name in ("torso", "thigh", "shank")}
    return RobotConfig(gravity, rotor, foot, **links)


def _build_path(raw) -> PathConfig:
    sec = _section(raw, "path", PathConfig)
    vecs = {name: _reals(_get(sec, name, "path"), f"path.{name}", 5) for name in ("q_end", "dq_end", "q_mid")}
    alpha = _real(_get(sec, "alpha", "path"), "path.alpha")
    _require(alpha > 0, "path.alpha", f"{_fmt(alpha)}: alpha of eq. (15) must be > 0")
    return PathConfig(alpha=alpha, **vecs)


def _on_foot(x: float, key: str, foot: FootParams) -> None:
    _require(x >= -foot.heel - _FOOT_TOL, key, f"{_fmt(x)} m is behind the heel ({_fmt(-foot.heel)} m)")
    _require(x <= foot.toe + _FOOT_TOL, key, f"{_fmt(x)} m is beyond the toe ({_fmt(foot.toe)} m)")


def _increasing(xs: tuple[float, ...], key: str, what: str) -> None:
    for i in range(1, len(xs)):
        _require(xs[i] > xs[i - 1], f"{key}[{i}]",
                 f"{_fmt(xs[i])} is not greater than the previous {what} {_fmt(xs[i - 1])}: "
                 f"{key} must be strictly increasing")


def _build_cop(raw, foot: FootParams) -> CopConfig:
    sec = _section(raw, "cop", CopConfig)
    profile = _text(_get(sec, "profile", "cop"), "cop.profile")
    if profile not in COP_PROFILES:
        match = difflib.get_close_matches(profile, COP_PROFILES, n=1, cutoff=0.6)
        hint = f"did you mean {match[0]!r}? " if match else ""
        raise _Invalid("cop.profile",
                       f"unknown profile {profile!r} ({hint}expected one of {', '.join(COP_PROFILES)})")
    start = _real(_get(sec, "start", "cop", 0.0), "cop.start")
    end = _real(_get(sec, "end", "cop", 0.0), "cop.end")
    lists = {name: _reals(_get(sec, name, "cop", ()), f"cop.{name}") for name in ("breakpoints", "values", "s", "l")}
    if profile == "linear":
        # l^d is linear in s, so both ends on the foot means all of it is
        _on_foot(start, "cop.start", foot)
        _on_foot(end, "cop.end", foot)
        return CopConfig(profile, start=start, end=end)
    if profile == "piecewise_constant":
        bps, vals = lists["breakpoints"], lists["values"]
        for i, b in enumerate(bps):
            _require(0 < b < 1, f"cop.breakpoints[{i}]", f"{_fmt(b)} is not strictly inside (0, 1)")
        _increasing(bps, "cop.breakpoints", "breakpoint")
        _require(len(vals) == len(bps) + 1, "cop.values",
                 f"expected {len(bps) + 1} values (one more than the {len(bps)} breakpoints), got {len(vals)}")
        for i, x in enumerate(vals):
            _on_foot(x, f"cop.values[{i}]", foot)
        return CopConfig(profile, breakpoints=bps, values=vals)
    s, l = lists["s"], lists["l"]  # noqa: E741
    _require(len(s) >= 2, "cop.s", f"expected at least 2 knots, got {len(s)}")
    _require(s[0] == 0.0, "cop.s[0]", f"the table must start at s = 0, got {_fmt(s[0])}")
    _require(s[-1] == 1.0, f"cop.s[{len(s) - 1}]", f"the table must end at s = 1, got {_fmt(s[-1])}")
    _increasing(s, "cop.s", "knot")
    _require(len(l) == len(s), "cop.l", f"expected {len(s)} values (one per knot of cop.s), got {len(l)}")
    for i, x in enumerate(l):
        _on_foot(x, f"cop.l[{i}]", foot)
    return CopConfig(profile, s=s, l=l)


def _build_control(raw) -> ControlConfig:
    sec = _section(raw, "control", ControlConfig)
    law = _integer(_get(sec, "law", "control"), "control.law")
    _require(law in (1, 2), "control.law", f"{law} is not a control law: expected 1 (CoP tracked) or 2 (CoP monitored)")
    kvs = _real(_get(sec, "kvs", "control"), "control.kvs")
    _require(kvs >= 0, "control.kvs", f"{_fmt(kvs)}: K_vs must be >= 0")
    target = _get(sec, "target", "control")
    if isinstance(target, str):
        _require(target == "cyclic", "control.target", f"expected 'cyclic' or a positive number, got {target!r}")
    else:
        if not _is_real(target):
            raise _Invalid("control.target", f"expected 'cyclic' or a positive number, got {_describe(target)}")
        target = _real(target, "control.target")
        _require(target > 0, "control.target", f"{_fmt(target)} 1/s: a target sdot_c must be > 0")
    nu = _real(_get(sec, "nu", "control"), "control.nu")
    _require(0 < nu < 1, "control.nu", f"{_fmt(nu)}: nu of eq. (19) must satisfy 0 < nu < 1")
    epsilon = _real(_get(sec, "epsilon", "control"), "control.epsilon")
    _require(epsilon > 0, "control.epsilon", f"{_fmt(epsilon)} s: epsilon of eq. (18) must be > 0")
    return ControlConfig(law, kvs, target, nu, epsilon)


def _build_plant_error(raw, robot: RobotConfig) -> PlantErrorConfig:
    sec = _section(raw, "plant_error", PlantErrorConfig)
    errors = {}
    for name in ("torso", "thigh", "shank"):
        key = f"plant_error.{name}"
        sub = _section(_get(sec, name, "plant_error"), key, LinkError)
        e_m = _real(_get(sub, "mass", key), f"{key}.mass")
        e_i = _real(_get(sub, "inertia", key), f"{key}.inertia")
        _require(e_m > -1, f"{key}.mass", f"{_fmt(e_m)}: a relative error must be > -1 (plant mass (1{e_m:+g})*m <= 0)")
        _require(e_i > -1, f"{key}.inertia", f"{_fmt(e_i)}: a relative error must be > -1 (plant inertia <= 0)")
        link = getattr(robot, name)
        inertia, mc2 = (1 + e_i) * link.inertia, (1 + e_m) * link.mass * link.com**2
        if inertia < mc2:
            need = mc2 / link.inertia - 1
            raise _Invalid(
                f"{key}.inertia",
                f"the plant's {name} inertia about the joint (1{e_i:+g})*{_fmt(link.inertia)} = {inertia:.3g} kg m^2 "
                f"is less than its mass*com^2 = (1{e_m:+g})*{_fmt(link.mass)}*{_fmt(link.com)}^2 = {mc2:.3g} kg m^2 "
                f"(negative inertia about the centre of mass); with mass error {e_m:g} the inertia error "
                f"must be >= {need:.4g}",
            )
        errors[name] = LinkError(e_m, e_i)
    return PlantErrorConfig(**errors)


def _build_sim(raw) -> SimConfig:
    sec = _section(raw, "sim", SimConfig)
    steps = _integer(_get(sec, "steps", "sim"), "sim.steps")
    _require(steps >= 1, "sim.steps", f"must be >= 1 (at least one step), got {steps}")
    speed = _real(_get(sec, "speed_factor", "sim"), "sim.speed_factor")
    _require(speed > 0, "sim.speed_factor", f"must be > 0, got {_fmt(speed)}")
    offset = _reals(_get(sec, "joint_offset", "sim"), "sim.joint_offset", 5)
    verr = _reals(_get(sec, "velocity_error", "sim"), "sim.velocity_error", 5)
    tols = {}
    for name in ("rtol", "atol", "max_time"):
        x = _real(_get(sec, name, "sim"), f"sim.{name}")
        _require(x > 0, f"sim.{name}", f"must be > 0, got {_fmt(x)}")
        tols[name] = x
    return SimConfig(steps, speed, offset, verr, **tols)


def _build_analysis(raw) -> AnalysisConfig:
    sec = _section(raw, "analysis", AnalysisConfig)
    out = {}
    for name, least in (("grid", 50), ("phase_curves", 1), ("map_samples", 2)):
        n = _integer(_get(sec, name, "analysis"), f"analysis.{name}")
        _require(n >= least, f"analysis.{name}", f"must be >= {least}, got {n}")
        out[name] = n
    return AnalysisConfig(**out)


def _build(raw: Mapping, source: str) -> Config:
    top = _section(raw, "", Config)
    robot = _build_robot(_get(top, "robot", ""))
    cfg = Config(
        robot=robot,
        path=_build_path(_get(top, "path", "")),
        cop=_build_cop(_get(top, "cop", ""), robot.foot),
        control=_build_control(_get(top, "control", "")),
        plant_error=_build_plant_error(_get(top, "plant_error", ""), robot),
        sim=_build_sim(_get(top, "sim", "")),
        analysis=_build_analysis(_get(top, "analysis", "")),
        source=source,
    )
    _check_double_support(cfg)
    return cfg


def _check_double_support(cfg: Config) -> None:
    """q^d(1) must put both feet on the ground (needs the kinematics of copwalk.model)."""
    try:
        from copwalk.model import swing_ankle_height
    except ImportError:  # the model is not available yet: skip
        return
    h = float(swing_ankle_height(cfg.robot, cfg.path.q_end_rad))
    if not abs(h) <= DOUBLE_SUPPORT_TOL:
        side = "above" if h > 0 else "below"
        raise _Invalid("path.q_end", f"not a double-support configuration: swing ankle is {abs(h) * 1e3:.3g} mm "
                                     f"off the ground ({side} it; limit {DOUBLE_SUPPORT_TOL * 1e3:g} mm)")
    # the whole step: swing foot above the ground, admissible impact, l^d on the foot (Sect. 3.1)
    from copwalk.reference import PathError, build_reference

    try:
        build_reference(cfg)
    except PathError as exc:
        raise _Invalid(exc.key, exc.problem) from None


def _resolve(user, source: str, overrides=()) -> Config:
    """Merge ``user`` over the packaged defaults, apply overrides, validate."""
    provenance: list[tuple[str, str]] = []
    try:
        raw = _merge(copy.deepcopy(_packaged_defaults()), user, "", _SCHEMA)
        for key, value, text in _parse_overrides(overrides):
            try:
                _apply_override(raw, key, value)
            except _Invalid as exc:
                raise _Invalid(exc.key, f"{exc.problem} [override: {text}]") from None
            provenance.append((key, text))
        return _build(raw, source)
    except _Invalid as exc:
        problem = exc.problem
        for key, text in reversed(provenance):
            if _related(exc.key, key):
                problem = f"{problem} [override: {text}]"
                break
        raise ConfigError(source, exc.key, problem) from None


# ---------------------------------------------------------------------------------------------------
# public API


def load_config(path: str | Path | None = None,
                overrides: Iterable[str] | Mapping[str, object] = ()) -> Config:
    """Load ``path`` (None: the packaged paper.yaml) merged over the paper's values, apply overrides."""
    if path is None:
        return _resolve({}, PACKAGED_SOURCE, overrides)
    source = str(path)
    return _resolve(_read_file(path, source), source, overrides)


def config_from_dict(d: Mapping[str, Any], source: str = "<dict>") -> Config:
    """Validate a (possibly partial) nested mapping, merged over the paper's values."""
    return _resolve(d, source)


def with_overrides(cfg: Config, overrides: Iterable[str] | Mapping[str, object]) -> Config:
    """A new, re-validated Config: ``cfg`` with dotted-key overrides applied (same ``source``)."""
    return _resolve(cfg.to_dict(), cfg.source, overrides)


def to_yaml(cfg: Config) -> str:
    """Canonical YAML: schema order, flow-style lists, no comments, no ``source``."""
    return yaml.safe_dump(cfg.to_dict(), sort_keys=False, default_flow_style=None, width=1000,
                          allow_unicode=True)


def config_hash(cfg: Config) -> str:
    """First 16 hex digits of the sha256 of :func:`to_yaml` (provenance; ignores ``source``)."""
    return hashlib.sha256(to_yaml(cfg).encode("utf-8")).hexdigest()[:16]
