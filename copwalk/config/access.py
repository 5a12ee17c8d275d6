"""Typed access to a raw configuration mapping, for :mod:`copwalk.config.validate`: the one-line
problem (:class:`_Invalid`, a dotted key and its problem), the schema's defaults filled in, numbers,
lists and names read with the key's unit and check (copwalk/config/keys.py)."""

from __future__ import annotations

import difflib
import functools
import math
import numbers
from collections.abc import Iterable, Mapping

import numpy as np

from copwalk.config.keys import default_of, field_of, has_default, key_of, keys, section_type

_FOOT_TOL = 1e-12  # m, so that a CoP exactly on the heel or toe is accepted despite rounding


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
# typed access


def _section(raw, key: str, cls) -> Mapping:
    """The mapping of section ``cls`` with the schema's defaults filled in (a section with a default
    as None: its builder fills its own); unknown keys refused."""
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise _Invalid(key, f"expected a mapping, got {_describe(raw)}")
    valid, with_default = _layout(cls)
    for k in raw:
        if k not in valid:
            raise _unknown_key(_join(key, k), k, valid)
    filled = {f.name: None if sub else default_of(f) for f, sub in with_default if f.name not in raw}
    return {**raw, **filled} if filled else raw


@functools.lru_cache(maxsize=None)
def _layout(cls):
    """(the key names, (field, is a section) of the keys with a default) of a schema class."""
    fields = keys(cls)
    return [f.name for f in fields], tuple((f, section_type(cls, f.name) is not None) for f in fields if has_default(f))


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


@functools.lru_cache(maxsize=None)
def _unit(cls, name: str) -> str:
    return key_of(field_of(cls, name)).unit


def _q(x: float, cls, name: str) -> str:
    """``x`` with the schema's unit of ``cls.name``: "0.4 m"."""
    unit = _unit(cls, name)
    return f"{_fmt(x)} {unit}" if unit not in ("", "1") else _fmt(x)


def _checked(cls, name: str, x, key: str):
    """``x`` after the schema's check of ``cls.name`` (copwalk.config.keys.key's ``check``); a problem
    ending on the value ("..., got 5") gets the key's unit."""
    check = key_of(field_of(cls, name)).check
    problem = check(x) if check is not None and x is not None else None
    if problem is not None and isinstance(x, float) and problem.endswith(f"got {_fmt(x)}"):
        problem = problem[: -len(_fmt(x))] + _q(x, cls, name)
    _require(problem is None, key, problem or "")
    return x


def _named(sec: Mapping, cls, name: str, prefix: str, what: str = "value") -> str:
    """A name among the schema's ``choices`` of ``cls.name``."""
    return _choice(_get(sec, name, prefix), _join(prefix, name), key_of(field_of(cls, name)).choices, what)


def _number(sec: Mapping, cls, name: str, prefix: str, kind=None):
    """A real (or, for an int field, an integer) key, checked by the schema."""
    kind = kind or (_integer if field_of(cls, name).type == "int" else _real)
    key = _join(prefix, name)
    return _checked(cls, name, kind(_get(sec, name, prefix), key), key)


def _choice(v, key: str, choices: tuple[str, ...], what: str = "value") -> str:
    v = _text(v, key)
    if v not in choices:
        match = difflib.get_close_matches(v, choices, n=1, cutoff=0.6)
        hint = f"did you mean {match[0]!r}? " if match else ""
        raise _Invalid(key, f"unknown {what} {v!r} ({hint}expected one of {', '.join(choices)})")
    return v
