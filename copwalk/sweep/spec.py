"""Sweep specs: a base config, a cell type (``analysis``) and axes over dotted config keys, validated into
a :class:`SweepSpec` that plans its cells (docs/sweeps.md).

A spec names a base config, an analysis (a cell type of :mod:`copwalk.sweep.registry`) and axes over
dotted config keys, combined as a ``product`` (C order: the last axis varies fastest) or ``zip``ped.
Cell ``i`` is the base config with the overrides of its coordinates applied through
:func:`copwalk.config.with_overrides`; it is validated like any config. The other top-level keys are
the options of the cell type (``steps``, ``converged_tol``); every error is one line naming the key.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from copwalk.config import Config, ConfigError, config_from_dict, load_config, with_overrides
from copwalk.sweep.registry import CELLS, CellType, Field, is_int, is_real, option_names, owners

COMBINE = ("product", "zip")
BASE_KEYS = ("name", "description", "base", "analysis", "axes", "combine")
AXIS_KEYS = ("key", "values", "linspace", "logspace")


def spec_keys() -> tuple[str, ...]:
    """The valid top-level keys: the spec's own, then every cell type's options."""
    return BASE_KEYS + option_names()


class SweepError(ConfigError):
    """A spec that cannot be run (every cell invalid, an analysis that is unavailable, ...)."""


@dataclass(frozen=True)
class Axis:
    """Values of one or several dotted keys moved together (``keys``; one value per key, or one for all)."""

    keys: tuple[str, ...]
    values: tuple  # canonical Python values (float, int, str, bool, list, dict)

    @property
    def name(self) -> str:
        return "+".join(self.keys)

    def __len__(self) -> int:
        return len(self.values)

    def overrides(self, j: int) -> dict[str, Any]:
        v = self.values[j]
        if len(self.keys) > 1 and isinstance(v, (list, tuple)) and len(v) == len(self.keys):
            return dict(zip(self.keys, v))
        return {k: v for k in self.keys}

    def numeric(self) -> np.ndarray | None:
        """The values as float64 if they are all real scalars (the first key's for split values)."""
        out = []
        for v in self.values:
            if len(self.keys) > 1 and isinstance(v, (list, tuple)) and len(v) == len(self.keys):
                v = v[0]
            if not is_real(v):
                return None
            out.append(float(v))
        return np.array(out, dtype=np.float64)

    def to_dict(self) -> dict:
        return {"key": self.keys[0] if len(self.keys) == 1 else list(self.keys), "values": list(self.values)}



@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep spec (:func:`load_spec`); ``base`` is the resolved base config."""

    name: str
    base: Config
    analysis: str
    axes: tuple[Axis, ...]
    combine: str = "product"
    options: tuple[tuple[str, Any], ...] = ()  # (name, value) of every option of the cell type, in its order
    description: str = ""
    source: str = "<dict>"

    @property
    def shape(self) -> tuple[int, ...]:
        if not self.axes:
            return ()
        if self.combine == "zip":
            return (len(self.axes[0]),)
        return tuple(len(a) for a in self.axes)

    @property
    def n_cells(self) -> int:
        return int(math.prod(self.shape))

    @property
    def cell_type(self) -> CellType:
        return CELLS[self.analysis]

    @property
    def labels(self) -> tuple[str, ...]:
        return self.cell_type.labels

    @property
    def fields(self) -> tuple[Field, ...]:
        return self.cell_type.fields

    def option(self, name: str):
        """The value of one option of the cell type (``steps``, ``converged_tol``)."""
        return dict(self.options)[name]

    @property
    def step_width(self) -> int:
        """Columns of the per-step datasets (the most steps any cell can run; 0 without such datasets)."""
        width = self.cell_type.width
        return width(self) if width is not None else 0

    def coords(self, i: int) -> tuple[int, ...]:
        if not self.axes:
            return ()
        if self.combine == "zip":
            return (i,) * len(self.axes)
        return tuple(int(c) for c in np.unravel_index(i, self.shape))

    def all_coords(self) -> np.ndarray:
        """(n_cells, n_axes) int32 coordinate of every cell on every axis."""
        n, m = self.n_cells, len(self.axes)
        if m == 0:
            return np.zeros((n, 0), dtype=np.int32)
        if self.combine == "zip":
            return np.repeat(np.arange(n, dtype=np.int32)[:, None], m, axis=1)
        return np.stack(np.unravel_index(np.arange(n), self.shape), axis=1).astype(np.int32)

    def overrides(self, i: int) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for axis, j in zip(self.axes, self.coords(i)):
            out.update(axis.overrides(j))
        return out

    def cell_config(self, i: int) -> Config:
        """Cell ``i``'s config (raises ConfigError naming the spec and the cell)."""
        return apply_overrides(self.base, self._cell_source(i), self.overrides(i))

    def _cell_source(self, i: int) -> str:
        return f"{self.source}[cell {i}]"

    def to_dict(self, identity_only: bool = False) -> dict:
        """Canonical mapping (the base config in full); ``identity_only`` drops name and description."""
        d: dict[str, Any] = {} if identity_only else {"name": self.name, "description": self.description}
        d.update(analysis=self.analysis, base=self.base.to_dict(), axes=[a.to_dict() for a in self.axes],
                 combine=self.combine)
        d.update(self.options)
        return d

    def to_yaml(self) -> str:
        """Canonical YAML; :func:`spec_from_yaml` reads it back."""
        return _dump(self.to_dict())

    @property
    def spec_hash(self) -> str:
        """First 16 hex digits of the sha256 of the canonical YAML without name and description."""
        return hashlib.sha256(_dump(self.to_dict(identity_only=True)).encode()).hexdigest()[:16]


def _dump(d) -> str:
    return yaml.safe_dump(d, sort_keys=False, default_flow_style=None, width=1000, allow_unicode=True)


def apply_overrides(base: Config, source: str, overrides: Mapping[str, Any]) -> Config:
    """``base`` with a cell's overrides, its errors naming ``source`` (the spec and the cell)."""
    return with_overrides(dataclasses.replace(base, source=source), overrides)


class _Bad(Exception):
    def __init__(self, key: str, problem: str):
        super().__init__(key, problem)
        self.key, self.problem = key, problem


def _unknown(key: str, name, valid) -> _Bad:
    match = difflib.get_close_matches(str(name), list(valid), n=1, cutoff=0.6)
    hint = f"did you mean {match[0]!r}?" if match else "valid keys: " + ", ".join(valid)
    return _Bad(key, f"unknown key ({hint})")


def _plain(v):
    """YAML-safe canonical value: numpy scalars and tuples become Python floats, ints and lists."""
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    return v


def _spaced(raw, key: str, log: bool, max_values: int | None = None) -> tuple:
    if not isinstance(raw, (list, tuple)) or len(raw) != 3:
        raise _Bad(key, "expected [first, last, count]")
    a, b, n = raw
    for name, v in (("first", a), ("last", b)):
        if not is_real(v) or not math.isfinite(float(v)):
            raise _Bad(key, f"{name} must be a finite number, got {v!r}")
    if not is_int(n) or n < 1:
        raise _Bad(key, f"count must be an integer >= 1, got {n!r}")
    if max_values is not None and n > max_values:  # refused before numpy allocates the values
        raise _Bad(key, f"count {n:,} is above the limit of {max_values:,} cells (raise it with --max-cells N)")
    if log:
        if not (a > 0 and b > 0):
            raise _Bad(key, f"logspace takes the first and last values themselves (as numpy.geomspace), "
                            f"which must be > 0; got {a!r}, {b!r}")
        xs = np.geomspace(float(a), float(b), int(n)) if n > 1 else np.array([float(a)])
    else:
        xs = np.linspace(float(a), float(b), int(n))
    # 12 significant digits: clean values in the YAML and the hashes, far below any tolerance
    xs = [float(f"{x:.12g}") for x in xs]
    if is_int(a) and is_int(b) and all(x == int(x) for x in xs):
        return tuple(int(x) for x in xs)
    return tuple(xs)


def _current(cfg: Config, dotted: str):
    """The base's value at ``dotted`` (``sim.joint_offset[1]`` allowed), or raise KeyError.

    Read from the Config itself: its canonical dict leaves out the keys at an omitted default
    (``sim.restart``, the ``actuators`` section), whose value is still a valid one to try."""
    node: Any = cfg
    for part in dotted.split("."):  # indices may repeat: path.bezier[3][2]
        m = re.match(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*((?:\[\s*-?[0-9]+\s*\])*)\s*$", part)
        names = {f.name for f in dataclasses.fields(node)} if dataclasses.is_dataclass(node) else ()
        if m is None or m.group(1) not in names or m.group(1) in ("source", "overrides"):
            raise KeyError(dotted)
        node = getattr(node, m.group(1))
        for j in map(int, re.findall(r"-?[0-9]+", m.group(2))):
            if not isinstance(node, tuple) or not -len(node) <= j < len(node):
                raise KeyError(dotted)
            node = node[j]
    return dataclasses.asdict(node) if dataclasses.is_dataclass(node) else node


_OVERRIDE_NOTE = re.compile(r"\s*\[override: [^\]]*\]\s*$")


def _check_key(base: Config, key: str, where: str) -> None:
    """Refuse a dotted key that is not a settable key of the config schema (nearest name suggested)."""
    try:
        value = _current(base, key)
    except KeyError:
        value = 0.0
    try:
        with_overrides(base, {key: value})
    except ConfigError as exc:
        raise _Bad(where, f"{exc.key}: {_OVERRIDE_NOTE.sub('', exc.problem)}") from None


def _parse_axis(raw, j: int, base: Config, max_values: int | None = None) -> Axis:
    where = f"axes[{j}]"
    if not isinstance(raw, Mapping):
        raise _Bad(where, "expected a mapping {key: dotted.key, values: [...]} (or linspace/logspace)")
    for k in raw:
        if k not in AXIS_KEYS:
            raise _unknown(f"{where}.{k}", k, AXIS_KEYS)
    if "key" not in raw:
        raise _Bad(f"{where}.key", "missing key (the dotted config key this axis sets, e.g. cop.end)")
    keys = raw["key"]
    keys = [keys] if isinstance(keys, str) else keys
    if not isinstance(keys, list) or not keys or not all(isinstance(k, str) and k.strip() for k in keys):
        raise _Bad(f"{where}.key", "expected a dotted key such as cop.end, or a non-empty list of them")
    keys = tuple(k.strip() for k in keys)
    if len(set(keys)) != len(keys):
        raise _Bad(f"{where}.key", "a key is listed twice")
    for k in keys:
        _check_key(base, k, f"{where}.key")
    given = [k for k in ("values", "linspace", "logspace") if k in raw]
    if len(given) != 1:
        raise _Bad(where, "give exactly one of values, linspace or logspace"
                   + (f" (got {', '.join(given)})" if given else ""))
    kind = given[0]
    if kind == "values":
        values = raw["values"]
        if not isinstance(values, list) or not values:
            raise _Bad(f"{where}.values", "expected a non-empty list")
        values = tuple(_plain(v) for v in values)
    else:
        values = _spaced(raw[kind], f"{where}.{kind}", kind == "logspace", max_values)
    return Axis(keys, values)


def _registered_law(cfg: Config, where: str) -> Config:
    """``cfg`` if its control.law is a registered law's code (copwalk.problem.laws), else a one-line error
    (the config validator cannot ask the registry: config is below problem)."""
    from copwalk.problem.laws import UnknownLaw, law_of

    try:
        law_of(cfg.control.law)
    except UnknownLaw as exc:
        raise _Bad(where, str(exc)) from None
    return cfg


def _parse_base(raw, source: str, folder: Path, under: Config | None = None) -> Config:
    where = "base.control.law" if isinstance(raw, Mapping) else "base: control.law"
    return _registered_law(_parse_base_config(raw, source, folder, under), where)


def _parse_base_config(raw, source: str, folder: Path, under: Config | None = None) -> Config:
    if raw is None:
        return dataclasses.replace(load_config() if under is None else under, source=source)
    if isinstance(raw, str):
        if under is not None:
            raise _Bad("base", f"names the file {raw}, and a CONFIG was given too: give one of them")
        path = Path(raw).expanduser()
        path = path if path.is_absolute() else folder / path
        try:
            return dataclasses.replace(load_config(path), source=source)
        except ConfigError as exc:  # "<spec>: base: <base file>: <key>: <problem>"
            raise _Bad("base", str(exc)) from None
    if isinstance(raw, Mapping):
        try:
            return config_from_dict(raw, source, under)
        except ConfigError as exc:
            raise _Bad(f"base.{exc.key}" if exc.key else "base", exc.problem) from None
    raise _Bad("base", f"expected a path to a config file or an inline mapping, got {type(raw).__name__}")



def _parse_options(d: Mapping, cell: CellType) -> tuple[tuple[str, Any], ...]:
    """The cell type's options (absent or null: the default); another cell type's option is refused."""
    values = {}
    for name in option_names():
        raw, opt = d.get(name), cell.option(name)
        if raw is not None and opt is None:
            takers = owners(name)
            raise _Bad(name, f"only for the {' and '.join(takers)} analys{'es' if len(takers) > 1 else 'is'}")
        if opt is not None and raw is None:
            values[name] = opt.default
        elif opt is not None:
            try:
                values[name] = opt.parse(raw)
            except ValueError as exc:
                raise _Bad(name, str(exc)) from None
    return tuple((opt.name, values[opt.name]) for opt in cell.options)


def spec_from_dict(d: Mapping, source: str = "<dict>", folder: str | os.PathLike | None = None,
                   default_name: str = "sweep", under: Config | None = None,
                   max_values: int | None = None) -> SweepSpec:
    """Validate a spec mapping; ``base`` paths are relative to ``folder`` (default: the working folder).

    ``under``: the config the spec's ``base`` is merged over (``copwalk sweep SPEC CONFIG --set``;
    default the packaged paper.yaml). ``max_values``: refuse a linspace/logspace count above it before
    its values are made."""
    folder = Path(folder) if folder is not None else Path.cwd()
    try:
        keys = spec_keys()
        if not isinstance(d, Mapping):
            raise _Bad("", "expected a mapping at the top level (keys " + ", ".join(keys) + ")")
        for k in d:
            if k not in keys:
                raise _unknown(str(k), k, keys)
        name = d.get("name", default_name)
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.+-]*", name):
            raise _Bad("name", f"expected a file-name-like string (letters, digits, _ . + -), got {name!r}")
        description = d.get("description", "") or ""
        if not isinstance(description, str):
            raise _Bad("description", "expected a string")
        analysis = d.get("analysis")
        analyses = tuple(CELLS)
        if analysis is None:
            raise _Bad("analysis", "missing key: one of " + ", ".join(analyses))
        if analysis not in analyses:
            match = difflib.get_close_matches(str(analysis), analyses, n=1, cutoff=0.6)
            hint = f"did you mean {match[0]!r}? " if match else ""
            raise _Bad("analysis", f"unknown analysis {analysis!r} ({hint}expected one of {', '.join(analyses)})")
        combine = d.get("combine", "product")
        if combine not in COMBINE:
            raise _Bad("combine", f"expected product or zip, got {combine!r}")
        options = _parse_options(d, CELLS[analysis])
        base = _parse_base(d.get("base"), source, folder, under)
        raw_axes = d.get("axes", [])
        if raw_axes is None:
            raw_axes = []
        if not isinstance(raw_axes, list):
            raise _Bad("axes", "expected a list of {key, values | linspace | logspace}")
        axes = tuple(_parse_axis(a, j, base, max_values) for j, a in enumerate(raw_axes))
        seen: dict[str, int] = {}
        for j, axis in enumerate(axes):
            for k in axis.keys:
                k0 = k.replace(" ", "")
                if k0 in seen:
                    raise _Bad(f"axes[{j}].key", f"{k} is already swept by axes[{seen[k0]}]")
                seen[k0] = j
        if combine == "zip" and axes:
            n0 = len(axes[0])
            for j, axis in enumerate(axes):
                if len(axis) != n0:
                    raise _Bad(f"axes[{j}]", f"combine: zip needs axes of equal length: {len(axis)} values, "
                                             f"axes[0] has {n0}")
        return SweepSpec(name=name, base=base, analysis=analysis, axes=axes, combine=combine, options=options,
                         description=description, source=source)
    except _Bad as exc:
        raise ConfigError(source, exc.key, exc.problem) from None


def load_spec(path: str | os.PathLike, under: Config | None = None, max_values: int | None = None) -> SweepSpec:
    """Read and validate a sweep spec YAML file (one-line :class:`ConfigError` on any problem)."""
    from copwalk.config import read_yaml_file  # the config loader's YAML: 1e-9 floats, duplicate keys refused

    path = Path(path)
    raw = read_yaml_file(path, str(path))
    if raw is None:
        raw = {}
    return spec_from_dict(raw, str(path), path.parent, default_name=path.stem, under=under, max_values=max_values)


def spec_from_yaml(text: str, source: str = "<stored spec>") -> SweepSpec:
    """Read back :meth:`SweepSpec.to_yaml` (as stored in a sweep file)."""
    from copwalk.config import parse_yaml

    return spec_from_dict(parse_yaml(text, source), source)

