"""YAML in, validated :class:`copwalk.config.schema.Config` out: reading, merging over the packaged
``paper.yaml``, dotted overrides, and the canonical YAML and hash.

YAML is read with a ``yaml.SafeLoader`` subclass (no Python object tags, exactly as safe as
``yaml.safe_load``) that adds two fixes: exponent floats without a dot (``1e-9``, a string in YAML 1.1)
are floats, and duplicate keys are an error instead of silently keeping the last one.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import re
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from copwalk.config.schema import BEZIER_KEYS, FOUR_POINT_KEYS, _SCHEMA, PACKAGED_SOURCE, Config, related_keys
from copwalk.config.access import _describe, _Invalid, _join, _unknown_key
from copwalk.config.validate import build
from copwalk.errors import ConfigError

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


def parse_yaml(text: str, source: str):
    """Parse YAML with copwalk's loader (1e-9 floats, duplicate keys refused); one-line ConfigError."""
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        where, what = _yaml_problem(exc)
        raise ConfigError(source, where, f"YAML syntax error: {what}") from None


def read_yaml_file(path: str | Path, source: str):
    """Read and parse a YAML file with copwalk's loader; one-line ConfigError on any problem."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ConfigError(source, "", "cannot read file: not UTF-8 text") from None
    except OSError as exc:
        raise ConfigError(source, "", f"cannot read file: {exc.strerror or exc}") from None
    return parse_yaml(text, source)


@functools.lru_cache(maxsize=1)
def _packaged_text() -> str:
    return resources.files("copwalk").joinpath("data/paper.yaml").read_text(encoding="utf-8")


@functools.lru_cache(maxsize=1)
def _packaged_defaults() -> dict:
    raw = parse_yaml(_packaged_text(), PACKAGED_SOURCE)
    if not isinstance(raw, dict):
        raise ConfigError(PACKAGED_SOURCE, "", "expected a mapping at the top level")
    return raw


# ---------------------------------------------------------------------------------------------------
# merge and overrides (on raw nested dicts)


def _switch_path_kind(path: dict, given) -> None:
    """A path given in one form replaces the other form underneath it (a Bezier config merged over the
    paper's four-point defaults, or the reverse): the keys of the form not given are dropped, so that
    only a config that itself gives both is refused."""
    given = set(given)
    if "bezier" in given:
        drop = FOUR_POINT_KEYS
    elif given & set(FOUR_POINT_KEYS):
        drop = BEZIER_KEYS
    else:
        return
    for k in drop:
        if k not in given:
            path.pop(k, None)


def _merge(base: dict, over, prefix: str, schema: dict) -> dict:
    """Deep-merge ``over`` into ``base`` (in place). Unknown keys are copied (validation rejects them)."""
    if over is None:
        return base
    if not isinstance(over, Mapping):
        what = f"section {prefix!r}" if prefix else "the top level"
        keys = ", ".join(schema)
        raise _Invalid(prefix, f"expected a mapping for {what} (keys {keys}), got {_describe(over)}")
    if prefix == "path":
        _switch_path_kind(base, over)
    for k, v in over.items():
        sub = schema.get(k) if isinstance(k, str) else None
        if sub is not None:
            if not isinstance(base.get(k), dict):
                base[k] = {}
            _merge(base[k], v, _join(prefix, k), sub)
        else:
            base[k] = copy.deepcopy(v)
    return base


_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\s*-?[0-9]+\s*\])*)$")
_INDEX = re.compile(r"\[\s*(-?[0-9]+)\s*\]")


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
        index = [int(j) for j in _INDEX.findall(index)] or None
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
            if prefix == "path":
                _switch_path_kind(target, [name])
            target[name] = value
        else:
            target[name] = _set_item(target.get(name), index, value, key)


def _set_item(current, index: list[int], value, key: str):
    """``current`` (a list, or a list of lists for ``path.bezier[3][2]``) with one item replaced."""
    if not isinstance(current, (list, tuple)):
        raise _Invalid(key, f"cannot index {_describe(current)}: it is not a list")
    j = index[0]
    where = f"{key}[{j}]"
    if not -len(current) <= j < len(current):
        raise _Invalid(where, f"index out of range (the list has {len(current)} items)")
    current = list(current)
    current[j] = value if len(index) == 1 else _set_item(current[j], index[1:], value, where)
    return current


def _resolve(user, source: str, overrides=(), under: dict | None = None) -> Config:
    """Merge ``user`` over the packaged defaults (or ``under``), apply overrides, validate."""
    provenance: list[tuple[str, str]] = []
    try:
        raw = _merge(copy.deepcopy(_packaged_defaults() if under is None else under), user, "", _SCHEMA)
        for key, value, text in _parse_overrides(overrides):
            try:
                _apply_override(raw, key, value)
            except _Invalid as exc:
                raise _Invalid(exc.key, f"{exc.problem} [override: {text}]") from None
            provenance.append((key, text))
        return build(raw, source, tuple(provenance))
    except _Invalid as exc:
        problem = exc.problem
        for key, text in reversed(provenance):
            if related_keys(exc.key, key):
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
    return _resolve(read_yaml_file(path, source), source, overrides)


def config_from_dict(d: Mapping[str, Any], source: str = "<dict>", under: Config | None = None) -> Config:
    """Validate a (possibly partial) nested mapping, merged over the paper's values (or over ``under``)."""
    return _resolve(d, source, (), None if under is None else under.to_dict())


def with_overrides(cfg: Config, overrides: Iterable[str] | Mapping[str, object]) -> Config:
    """A new, re-validated Config: ``cfg`` with dotted-key overrides applied (same ``source``)."""
    return _resolve(cfg.to_dict(), cfg.source, overrides)


def to_yaml(cfg: Config) -> str:
    """Canonical YAML: schema order, flow-style lists, no comments, no ``source``."""
    try:
        return _canonical_yaml(cfg)
    except TypeError:  # an unhashable value (never in a validated Config)
        return _dump(cfg)


# PyYAML's C emitter (libyaml) where its extension is built, the faster one. The two write the
# same text but for characters beyond the Basic Multilingual Plane (libyaml escapes them), which no Config holds:
# its strings are validated choices and key names (tests/config/test_yaml_emitter.py holds the shipped configs to
# the Python emitter's text, so that no config's hash moves).
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _dump(cfg: Config) -> str:
    return yaml.dump(cfg.to_dict(), Dumper=_DUMPER, sort_keys=False, default_flow_style=None, width=1000,
                     allow_unicode=True)


# Every analysis hashes its config (the Problem cache, the result's provenance), milliseconds a config to
# emit: memoised on the frozen Config, whose equality is its YAML's (``source`` and
# ``overrides`` take part in neither; a value of -0.0 would share 0.0's entry).
_canonical_yaml = functools.lru_cache(maxsize=512)(_dump)


def config_hash(cfg: Config) -> str:
    """First 16 hex digits of the sha256 of :func:`to_yaml` (provenance; ignores ``source``)."""
    return hashlib.sha256(to_yaml(cfg).encode("utf-8")).hexdigest()[:16]
