"""The config-key contract: every field of :mod:`copwalk.config.schema` is made by :func:`key` or
:func:`section`, whose metadata is the one source of the key's default, unit, check, documentation
and place in the canonical dict (and so in :func:`copwalk.config.config_hash`).

Adding a key
------------
1. One field in its section of ``schema.py``: ``name: type = key(default, unit=..., doc=..., since=...)``,
   with ``check=`` for a bound on the value alone.
2. Its type and any check across keys in the section's builder of ``validate.py`` (which takes the
   default, the unit and ``check`` from here: a key's default is never written twice).
3. Where it is read (the ``Problem``, an analysis).
Nothing else: the canonical dict, the hash, dotted overrides, the sweep axes, the units of the stored
axes and of the plots' labels all read the schema.

The hash rule
-------------
The canonical dict was fixed with the keys of copwalk 0.1 (the sections robot, path, cop, control,
plant_error, sim and analysis, each with its first keys); result files, sweep resume and rerun
detection compare its hash. **A key or section added after that gives ``since`` (the date it was
added) and a default, and is left out of the canonical dict while it holds its default**, so adding a
key never changes the hash of a config that does not use it. A key without ``since`` belongs to the
fixed scheme and is always written; the keys of a section added later are its own scheme (written
whole when the section is not at its default). ``tests/config/test_keys.py`` fails on a field made
without this metadata, on a ``since`` without a default, on a key without ``since`` that is not in
the list of the fixed scheme and on a key the validator never reads;
``tests/config/test_config_hashes.py`` pins the shipped configs' hashes.

Units are UDUNITS-like strings as the result files store them: ``"1"`` for a dimensionless number or a
code, ``""`` for a name; ``deg`` for angles (``PathConfig.*_rad`` give radians).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

META = "copwalk.key"
NOT_KEYS = ("source", "overrides")  # fields of Config that are provenance, not keys
PAPER = dataclasses.MISSING  # no default here: the key is required, its default is the packaged paper.yaml's


@dataclass(frozen=True)
class Key:
    """What the schema says about one key (or section)."""

    unit: str  # "1": dimensionless or a code; "": a name, a section
    doc: str
    since: str | None  # date added after the hash scheme was fixed (then omitted at its default)
    check: Callable[[Any], str | None] | None = None  # the problem with a value alone, or None
    choices: tuple | None = None  # the valid values of a name
    optional: bool = False  # a fixed-scheme key another form may replace (path.q_end by path.bezier): None then

    @property
    def omitted_at_default(self) -> bool:
        return self.since is not None


def key(default=PAPER, *, unit: str, doc: str, since: str | None = None,
        check: Callable[[Any], str | None] | None = None, choices: tuple | None = None, optional: bool = False):
    """A config key: a dataclass field whose metadata is the :class:`Key`. See the hash rule above:
    a key added after copwalk 0.1 gives ``since`` and a default, and is then left out of the canonical
    dict (and the hash) while it holds that default. ``optional``: a key of the fixed scheme that a later
    form may stand in for (the four-point path keys, when ``path.bezier`` is given); its default is None
    and it is left out while None, so a config that gives it keeps its hash."""
    if since is not None and default is PAPER:
        raise TypeError("a key added after the hash scheme (since=...) needs a default to be omitted at")
    if optional and default is not None:
        raise TypeError("an optional key's default is None (left out of the canonical dict while None)")
    if isinstance(default, (list, dict, set)):
        raise TypeError("a key's default must be immutable (a tuple, not a list)")
    meta = {META: Key(unit, doc, since, check, choices, optional)}
    return field(metadata=meta) if default is PAPER else field(default=default, metadata=meta)


def section(cls, *, doc: str, since: str | None = None):
    """A section of keys (a dataclass). One added after copwalk 0.1 gives ``since``: its default is
    ``cls()`` (every key of it has a default) and it is left out of the canonical dict at it."""
    meta = {META: Key("", doc, since)}
    return field(metadata=meta) if since is None else field(default_factory=cls, metadata=meta)


def key_of(f: dataclasses.Field) -> Key:
    """The :class:`Key` of a schema field (KeyError for one made without :func:`key` / :func:`section`)."""
    return f.metadata[META]


@functools.lru_cache(maxsize=None)
def keys(cls) -> tuple[dataclasses.Field, ...]:
    """The key fields of a schema dataclass, in order (Config's provenance fields left out)."""
    return tuple(f for f in dataclasses.fields(cls) if f.name not in NOT_KEYS)


@functools.lru_cache(maxsize=None)
def field_of(cls, name: str) -> dataclasses.Field:
    """The field ``cls.name`` (every validation reads a few dozen: looked up once)."""
    return next(f for f in dataclasses.fields(cls) if f.name == name)


def has_default(f: dataclasses.Field) -> bool:
    return f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING


def default_of(f: dataclasses.Field):
    return f.default_factory() if f.default is dataclasses.MISSING else f.default


def default(cls, name: str):
    """The schema's default of ``cls.name`` (KeyError if the key has none: its default is paper.yaml's)."""
    f = field_of(cls, name)
    if not has_default(f):
        raise KeyError(f"{cls.__name__}.{name} has no default in the schema")
    return default_of(f)


def canonical(obj) -> dict[str, Any]:
    """The canonical dict of a schema dataclass: keys in field order, lists for tuples, and the keys
    omitted at their default (the hash rule) left out."""
    out = {}
    for f in keys(obj):
        v = getattr(obj, f.name)
        k = key_of(f)
        if (k.omitted_at_default and v == default_of(f)) or (k.optional and v is None):
            continue
        if dataclasses.is_dataclass(v):
            v = canonical(v)
        elif isinstance(v, tuple):
            v = [list(x) if isinstance(x, tuple) else x for x in v]
        out[f.name] = v
    return out


@functools.lru_cache(maxsize=None)
def _sections(cls) -> dict[str, type]:
    hints = typing.get_type_hints(cls)  # ~1 ms: once per class
    return {name: t for name, t in hints.items() if dataclasses.is_dataclass(t)}


def section_type(cls, name: str):
    """The dataclass of section ``cls.name``, or None for a value."""
    return _sections(cls).get(name)


def tree(cls) -> dict[str, Any]:
    """{key: sub-tree for a section, None for a value}, in field order."""
    return {f.name: (tree(sub) if (sub := section_type(cls, f.name)) else None) for f in keys(cls)}


def lookup(root, dotted: str) -> Key:
    """The :class:`Key` of a dotted key (list indices ignored: ``sim.joint_offset[2]``); KeyError if unknown."""
    cls, found = root, None
    for part in dotted.replace(" ", "").split("."):
        name = part.split("[", 1)[0]
        if cls is None:
            raise KeyError(dotted)
        f = next((f for f in keys(cls) if f.name == name), None)
        if f is None:
            raise KeyError(dotted)
        found, cls = key_of(f), section_type(cls, name)
    if found is None:
        raise KeyError(dotted)
    return found


# ---- checks of a value alone (problem text, or None) ------------------------------------------------


def _num(x: float) -> str:
    return f"{x:.6g}" if isinstance(x, float) else f"{x}"


def at_least(lo, why: str = ""):
    """x >= lo."""
    note = f" ({why})" if why else ""
    return lambda x: None if x >= lo else f"must be >= {_num(lo)}{note}, got {_num(x)}"


def above(lo, why: str = ""):
    """x > lo."""
    note = f" ({why})" if why else ""
    return lambda x: None if x > lo else f"must be > {_num(lo)}{note}, got {_num(x)}"


def at_most(hi, why: str = ""):
    """x <= hi."""
    note = f" ({why})" if why else ""
    return lambda x: None if x <= hi else f"must be <= {_num(hi)}{note}, got {_num(x)}"


def both(*checks):
    """Every check, the first problem reported."""
    return lambda x: next((p for c in checks if (p := c(x)) is not None), None)


def within(lo, hi, why: str = ""):
    """lo <= x <= hi."""
    note = f" ({why})" if why else ""
    return lambda x: None if lo <= x <= hi else f"must lie in [{_num(lo)}, {_num(hi)}]{note}, got {_num(x)}"


def finite_pair(x) -> str | None:
    """[lo, hi] with lo < hi, both finite (a range of one joint)."""
    lo, hi = x
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "the bounds must be finite (null for no limit on the joint)"
    return None if lo < hi else f"the lower bound {_num(lo)} must be below the upper bound {_num(hi)}"
