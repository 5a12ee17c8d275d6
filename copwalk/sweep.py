"""Parameter sweeps: a spec of axes over dotted config keys, planned into cells, run in chunks through an
injected ``map``, assembled by cell index.

>>> from copwalk.sweep import load_spec, run_sweep
>>> spec = load_spec("configs/sweeps/cop-profile.yaml")
>>> run = run_sweep(spec)                          # serial, in memory: run.result is a SweepResult
>>> run.result.grid("mean_speed")                  # (n_start, n_end) array, NaN where no cycle

Contract
--------
* A spec (``docs/sweeps.md``) names a base config, an analysis (``poincare``, ``simulate``, ``basin``)
  and axes over dotted config keys, combined as a ``product`` (C order: the last axis varies fastest)
  or ``zip``ped. Cell ``i`` is the base config with the overrides of its coordinates applied through
  :func:`copwalk.config.with_overrides`; it is validated like any config.
* Every pending cell's config is validated before any analysis runs. A cell whose config is invalid
  (say a CoP beyond the toe where a grid crosses the foot limits) is a labelled ``invalid`` cell with
  the config's one-line message; a spec in which *every* cell is invalid is refused (:class:`SweepError`).
* Failure is data: each cell gets a label from :data:`LABELS` of its analysis (``cycle``, ``no_cycle``,
  ``fell_back``, ``converged``, ...). A cell whose analysis raises (a bug) is labelled ``error`` with the
  exception's message, and the sweep goes on.
* Parallelism is injected: :func:`run_sweep` takes any ``map(fn, iterable)`` that yields ``fn(item)``
  for every item, in any order (``builtins.map``, :func:`executor_map` of a process pool,
  :func:`dask_map` of a Dask client). Chunks carry their cell indices and results are assembled by
  index, so the datasets do not depend on the map, the number of workers or the chunk size.
* Results go to a *sink* (:class:`MemorySink`, or :class:`copwalk.storage.sweep.SweepWriter` for an
  HDF5 file), written chunk by chunk as they arrive, only by the calling process.
"""

from __future__ import annotations

import builtins
import dataclasses
import difflib
import hashlib
import math
import numbers
import os
import re
import time
import traceback
from collections import OrderedDict
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from copwalk.config import Config, ConfigError, config_from_dict, config_hash, load_config, to_yaml, with_overrides

__all__ = [
    "ANALYSES",
    "Axis",
    "ChunkResult",
    "Field",
    "LABELS",
    "MemorySink",
    "SweepError",
    "SweepResult",
    "SweepRun",
    "SweepSpec",
    "auto_chunk",
    "dask_map",
    "executor_map",
    "init_worker",
    "load_spec",
    "run_sweep",
    "spec_from_dict",
    "warm",
]

ANALYSES = ("poincare", "simulate", "basin")
COMBINE = ("product", "zip")
SPEC_KEYS = ("name", "description", "base", "analysis", "axes", "combine", "steps", "converged_tol")
AXIS_KEYS = ("key", "values", "linspace", "logspace")
DEFAULT_CONVERGED_TOL = 1e-2
SATURATION_MARGIN = 1e-3  # m: a CoP this close to the heel or the toe counts as on the limit
MESSAGE_BYTES = 255  # a cell's message is cut to this many UTF-8 bytes (the file stores S256)
PENDING = -1  # status code of a cell not computed yet

_FAILURES = ("fell_back", "took_off", "cop_outside", "singular", "scuff", "max_time", "guard_missed", "not_finite")
# label vocabulary of each analysis: status code i of a cell means LABELS[analysis][i]
LABELS: dict[str, tuple[str, ...]] = {
    "poincare": ("cycle", "no_cycle", "no_step", "invalid", "error"),
    "simulate": ("completed", *_FAILURES, "no_cycle", "invalid", "error"),
    "basin": ("converged", "walking", *_FAILURES, "no_cycle", "invalid", "error"),
}
# labels that are not a result of the analysis (counted apart in summaries)
NOT_RUN = ("invalid", "error")


class SweepError(ConfigError):
    """A spec that cannot be run (every cell invalid, an analysis that is unavailable, ...)."""


# ---------------------------------------------------------------------------------------------------
# per-cell datasets of each analysis


@dataclass(frozen=True)
class Field:
    """One per-cell dataset: ``/results/<name>``, float64 (fill NaN) or int64 (fill -1)."""

    name: str
    dtype: str  # "f8" | "i8"
    units: str
    description: str
    per_step: bool = False  # (n_cells, steps) instead of (n_cells,)

    @property
    def fill(self):
        return np.nan if self.dtype == "f8" else -1


_POINCARE_FIELDS = (
    Field("fixed_point", "f8", "1/s", "sdot_c(1), the return map's (first stable) fixed point"),
    Field("slope", "f8", "", "Delta = phi'(sdot_c(1)); |Delta| < 1: stable, 0: one-step convergence"),
    Field("basin_min", "f8", "1/s", "smallest sdot_k(1) whose next step completes"),
    Field("basin_max", "f8", "1/s", "largest sdot_k(1) whose next step completes"),
    Field("step_duration", "f8", "s", "duration of the cyclic step"),
    Field("step_length", "f8", "m", "step length of the path"),
    Field("mean_speed", "f8", "m/s", "step length / cyclic step duration"),
    Field("min_rz", "f8", "N", "smallest normal ground reaction along the cycle"),
    Field("max_friction", "f8", "", "largest |R_x / R_z| along the cycle"),
    Field("cop_min", "f8", "m", "smallest CoP position along the cycle"),
    Field("cop_max", "f8", "m", "largest CoP position along the cycle"),
    Field("max_torque", "f8", "N m", "largest |joint torque| along the cycle"),
    Field("n_fixed_points", "i8", "", "number of fixed points of the return map"),
)
_SIMULATE_FIELDS = (
    Field("outcome", "i8", "", "copwalk.outcomes.Outcome code of the run"),
    Field("steps_completed", "i8", "", "steps completed before the run ended"),
    Field("sdot0", "f8", "1/s", "initial sdot(0) = sim.speed_factor x the reduced cycle's sdot(0)"),
    Field("sdot_final", "f8", "1/s", "sdot_k(1) of the last completed step"),
    Field("sdot_end", "f8", "1/s", "sdot_k(1) of each completed step k (NaN after the run ended)", per_step=True),
    Field("cop_min", "f8", "m", "smallest CoP position of the run"),
    Field("cop_max", "f8", "m", "largest CoP position of the run"),
    Field("mean_speed", "f8", "m/s", "mean forward speed of the run"),
    Field("cop_saturation", "f8", "", "fraction of the run's time with the CoP within SATURATION_MARGIN "
          "(1 mm) of the heel or the toe"),
)
_BASIN_FIELDS = _SIMULATE_FIELDS + (
    Field("cycle_sdot1", "f8", "1/s", "sdot_c(1) of the reduced (zero-dynamics) cycle the run started from"),
    Field("cycle_slope", "f8", "", "slope of the reduced return map at sdot_c(1)"),
    Field("rel_error", "f8", "", "|sdot_final - cycle_sdot1| / cycle_sdot1"),
    Field("steps_to_converge", "i8", "", "first step k from which every |sdot_j(1) - sdot_c(1)| <= "
          "converged_tol * sdot_c(1) (-1: never within the run)"),
)
FIELDS: dict[str, tuple[Field, ...]] = {"poincare": _POINCARE_FIELDS, "simulate": _SIMULATE_FIELDS,
                                        "basin": _BASIN_FIELDS}


# ---------------------------------------------------------------------------------------------------
# the spec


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
            if not _is_real(v):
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
    steps: int | None = None  # simulate/basin: steps per run (None: each cell's sim.steps)
    converged_tol: float = DEFAULT_CONVERGED_TOL  # basin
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
    def labels(self) -> tuple[str, ...]:
        return LABELS[self.analysis]

    @property
    def fields(self) -> tuple[Field, ...]:
        return FIELDS[self.analysis]

    @property
    def step_width(self) -> int:
        """Columns of the per-step datasets (the most steps any cell can run)."""
        if self.analysis == "poincare":
            return 0
        if self.steps is not None:
            return self.steps
        swept = [v for axis in self.axes for j in range(len(axis)) for k, v in axis.overrides(j).items()
                 if k.replace(" ", "") == "sim.steps"]
        if not swept:  # every cell runs the base's sim.steps
            return self.base.sim.steps
        return max([v for v in swept if _is_int(v) and v >= 1] or [1])  # other values: invalid cells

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
        return _cell_config(self.base, self._cell_source(i), self.overrides(i))

    def _cell_source(self, i: int) -> str:
        return f"{self.source}[cell {i}]"

    def to_dict(self, identity_only: bool = False) -> dict:
        """Canonical mapping (the base config in full); ``identity_only`` drops name and description."""
        d: dict[str, Any] = {} if identity_only else {"name": self.name, "description": self.description}
        d.update(analysis=self.analysis, base=self.base.to_dict(), axes=[a.to_dict() for a in self.axes],
                 combine=self.combine)
        if self.analysis != "poincare":
            d["steps"] = self.steps
        if self.analysis == "basin":
            d["converged_tol"] = self.converged_tol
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


def _cell_config(base: Config, source: str, overrides: Mapping[str, Any]) -> Config:
    return with_overrides(dataclasses.replace(base, source=source), overrides)


def _is_real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _is_int(v) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, (bool, np.bool_))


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


def _spaced(raw, key: str, log: bool) -> tuple:
    if not isinstance(raw, (list, tuple)) or len(raw) != 3:
        raise _Bad(key, "expected [first, last, count]")
    a, b, n = raw
    for name, v in (("first", a), ("last", b)):
        if not _is_real(v) or not math.isfinite(float(v)):
            raise _Bad(key, f"{name} must be a finite number, got {v!r}")
    if not _is_int(n) or n < 1:
        raise _Bad(key, f"count must be an integer >= 1, got {n!r}")
    if log:
        if not (a > 0 and b > 0):
            raise _Bad(key, f"logspace takes the first and last values themselves (as numpy.geomspace), "
                            f"which must be > 0; got {a!r}, {b!r}")
        xs = np.geomspace(float(a), float(b), int(n)) if n > 1 else np.array([float(a)])
    else:
        xs = np.linspace(float(a), float(b), int(n))
    # 12 significant digits: clean values in the YAML and the hashes, far below any tolerance
    xs = [float(f"{x:.12g}") for x in xs]
    if _is_int(a) and _is_int(b) and all(x == int(x) for x in xs):
        return tuple(int(x) for x in xs)
    return tuple(xs)


def _current(d: Mapping, dotted: str):
    """The base's value at ``dotted`` (``sim.joint_offset[1]`` allowed), or raise KeyError."""
    node: Any = d
    for part in dotted.split("."):
        m = re.match(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[\s*(-?[0-9]+)\s*\])?\s*$", part)
        if m is None or not isinstance(node, Mapping) or m.group(1) not in node:
            raise KeyError(dotted)
        node = node[m.group(1)]
        if m.group(2) is not None:
            j = int(m.group(2))
            if not isinstance(node, (list, tuple)) or not -len(node) <= j < len(node):
                raise KeyError(dotted)
            node = node[j]
    return node


_OVERRIDE_NOTE = re.compile(r"\s*\[override: [^\]]*\]\s*$")


def _check_key(base: Config, key: str, where: str) -> None:
    """Refuse a dotted key that is not a settable key of the config schema (nearest name suggested)."""
    base_dict = base.to_dict()
    try:
        value = _current(base_dict, key)
    except KeyError:
        value = 0.0
    try:
        with_overrides(base, {key: value})
    except ConfigError as exc:
        raise _Bad(where, f"{exc.key}: {_OVERRIDE_NOTE.sub('', exc.problem)}") from None


def _parse_axis(raw, j: int, base: Config) -> Axis:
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
        values = _spaced(raw[kind], f"{where}.{kind}", kind == "logspace")
    return Axis(keys, values)


def _parse_base(raw, source: str, folder: Path) -> Config:
    if raw is None:
        return dataclasses.replace(load_config(), source=source)
    if isinstance(raw, str):
        path = Path(raw).expanduser()
        path = path if path.is_absolute() else folder / path
        try:
            return dataclasses.replace(load_config(path), source=source)
        except ConfigError as exc:  # "<spec>: base: <base file>: <key>: <problem>"
            raise _Bad("base", str(exc)) from None
    if isinstance(raw, Mapping):
        try:
            return config_from_dict(raw, source)
        except ConfigError as exc:
            raise _Bad(f"base.{exc.key}" if exc.key else "base", exc.problem) from None
    raise _Bad("base", f"expected a path to a config file or an inline mapping, got {type(raw).__name__}")


def spec_from_dict(d: Mapping, source: str = "<dict>", folder: str | os.PathLike | None = None,
                   default_name: str = "sweep") -> SweepSpec:
    """Validate a spec mapping; ``base`` paths are relative to ``folder`` (default: the working folder)."""
    folder = Path(folder) if folder is not None else Path.cwd()
    try:
        if not isinstance(d, Mapping):
            raise _Bad("", "expected a mapping at the top level (keys " + ", ".join(SPEC_KEYS) + ")")
        for k in d:
            if k not in SPEC_KEYS:
                raise _unknown(str(k), k, SPEC_KEYS)
        name = d.get("name", default_name)
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.+-]*", name):
            raise _Bad("name", f"expected a file-name-like string (letters, digits, _ . + -), got {name!r}")
        description = d.get("description", "") or ""
        if not isinstance(description, str):
            raise _Bad("description", "expected a string")
        analysis = d.get("analysis")
        if analysis is None:
            raise _Bad("analysis", "missing key: one of " + ", ".join(ANALYSES))
        if analysis not in ANALYSES:
            match = difflib.get_close_matches(str(analysis), ANALYSES, n=1, cutoff=0.6)
            hint = f"did you mean {match[0]!r}? " if match else ""
            raise _Bad("analysis", f"unknown analysis {analysis!r} ({hint}expected one of {', '.join(ANALYSES)})")
        combine = d.get("combine", "product")
        if combine not in COMBINE:
            raise _Bad("combine", f"expected product or zip, got {combine!r}")
        steps = d.get("steps")
        if steps is not None:
            if analysis == "poincare":
                raise _Bad("steps", "only for the simulate and basin analyses")
            if not _is_int(steps) or steps < 1:
                raise _Bad("steps", f"expected an integer >= 1, got {steps!r}")
            steps = int(steps)
        tol = d.get("converged_tol")
        if tol is not None:
            if analysis != "basin":
                raise _Bad("converged_tol", "only for the basin analysis")
            if not _is_real(tol) or not 0 < float(tol) < 1:
                raise _Bad("converged_tol", f"expected a relative tolerance 0 < tol < 1, got {tol!r}")
        tol = DEFAULT_CONVERGED_TOL if tol is None else float(tol)
        base = _parse_base(d.get("base"), source, folder)
        raw_axes = d.get("axes", [])
        if raw_axes is None:
            raw_axes = []
        if not isinstance(raw_axes, list):
            raise _Bad("axes", "expected a list of {key, values | linspace | logspace}")
        axes = tuple(_parse_axis(a, j, base) for j, a in enumerate(raw_axes))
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
        return SweepSpec(name=name, base=base, analysis=analysis, axes=axes, combine=combine, steps=steps,
                         converged_tol=tol, description=description, source=source)
    except _Bad as exc:
        raise ConfigError(source, exc.key, exc.problem) from None


def load_spec(path: str | os.PathLike) -> SweepSpec:
    """Read and validate a sweep spec YAML file (one-line :class:`ConfigError` on any problem)."""
    from copwalk.config import read_yaml_file  # the config loader's YAML: 1e-9 floats, duplicate keys refused

    path = Path(path)
    raw = read_yaml_file(path, str(path))
    if raw is None:
        raw = {}
    return spec_from_dict(raw, str(path), path.parent, default_name=path.stem)


def spec_from_yaml(text: str, source: str = "<stored spec>") -> SweepSpec:
    """Read back :meth:`SweepSpec.to_yaml` (as stored in a sweep file)."""
    from copwalk.config import parse_yaml

    return spec_from_dict(parse_yaml(text, source), source)


# ---------------------------------------------------------------------------------------------------
# results


@dataclass
class SweepResult:
    """The per-cell datasets of a sweep (in memory or read back by :func:`copwalk.storage.sweep.read_sweep`)."""

    name: str
    analysis: str
    combine: str
    axes: tuple[Axis, ...]
    shape: tuple[int, ...]
    labels: tuple[str, ...]
    status: np.ndarray  # int8 (n,), index into labels, -1 pending
    done: np.ndarray  # bool (n,)
    config_hash: np.ndarray  # (n,) str, "" for invalid or pending cells
    message: np.ndarray  # (n,) str, the error or invalid message ("" otherwise)
    coords: np.ndarray  # (n, n_axes) int32
    data: dict[str, np.ndarray]
    fields: tuple[Field, ...]
    spec_yaml: str = ""
    spec_hash: str = ""
    config_yaml: str = ""  # the base config
    source: str = "<memory>"

    @classmethod
    def empty(cls, spec: SweepSpec) -> "SweepResult":
        n, width = spec.n_cells, spec.step_width
        data = {}
        for f in spec.fields:
            shape = (n, width) if f.per_step else (n,)
            data[f.name] = np.full(shape, f.fill, dtype=f.dtype)
        return cls(name=spec.name, analysis=spec.analysis, combine=spec.combine, axes=spec.axes,
                   shape=spec.shape, labels=spec.labels, status=np.full(n, PENDING, dtype=np.int8),
                   done=np.zeros(n, dtype=bool), config_hash=np.full(n, "", dtype=object),
                   message=np.full(n, "", dtype=object), coords=spec.all_coords(), data=data,
                   fields=spec.fields, spec_yaml=spec.to_yaml(), spec_hash=spec.spec_hash,
                   config_yaml=to_yaml(spec.base))

    def apply(self, chunk: "ChunkResult") -> None:
        """Assemble a chunk's cells by index."""
        idx = chunk.indices
        self.status[idx] = chunk.status
        self.config_hash[idx] = chunk.hashes
        self.message[idx] = chunk.messages
        for name, arr in chunk.values.items():
            self.data[name][idx] = arr
        self.done[idx] = True

    @property
    def n_cells(self) -> int:
        return int(self.status.shape[0])

    @property
    def n_done(self) -> int:
        return int(self.done.sum())

    @property
    def complete(self) -> bool:
        return bool(self.done.all())

    @property
    def spec(self) -> SweepSpec:
        return spec_from_yaml(self.spec_yaml, self.source)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def label(self, i: int) -> str:
        code = int(self.status[i])
        return "pending" if code < 0 else self.labels[code]

    def label_array(self) -> np.ndarray:
        """(n,) label of each cell as str ('pending' where not computed)."""
        names = np.array([*self.labels, "pending"], dtype=object)
        return names[np.where(self.status < 0, len(self.labels), self.status)]

    def counts(self) -> dict[str, int]:
        """{label: number of cells}, in vocabulary order, labels with no cell left out."""
        out = {}
        for code, name in enumerate(self.labels):
            n = int((self.status == code).sum())
            if n:
                out[name] = n
        pending = int((self.status < 0).sum())
        if pending:
            out["pending"] = pending
        return out

    def axis_values(self, j: int) -> np.ndarray:
        """(n,) the value of axis ``j`` at each cell (float64 if numeric, else object)."""
        num = self.axes[j].numeric()
        vals = num if num is not None else np.array(self.axes[j].values, dtype=object)
        return vals[self.coords[:, j]]

    def grid(self, name: str) -> np.ndarray:
        """A per-cell dataset (or ``"status"``) shaped like the grid (product: one dimension per axis)."""
        arr = self.status if name == "status" else self.data[name]
        return arr.reshape(self.shape + arr.shape[1:])

    def summary(self) -> dict:
        counts = self.counts()
        return {"name": self.name, "analysis": self.analysis, "cells": self.n_cells, "done": self.n_done,
                "shape": list(self.shape), "axes": [a.name for a in self.axes], "counts": counts,
                "invalid": counts.get("invalid", 0), "errors": counts.get("error", 0),
                "spec_hash": self.spec_hash}


@dataclass
class ChunkResult:
    """The computed cells of one chunk: indices, status codes, per-cell hashes, messages and values."""

    indices: np.ndarray  # int64 (k,), increasing
    status: np.ndarray  # int8 (k,)
    hashes: list[str]
    messages: list[str]
    values: dict[str, np.ndarray]  # every field of the analysis, (k,) or (k, steps)
    seconds: float = 0.0  # compute time of the chunk's cells in the worker
    cell_seconds: np.ndarray = field(default_factory=lambda: np.zeros(0))


class MemorySink:
    """Collects the chunks into a :class:`SweepResult` (no file)."""

    def __init__(self, spec: SweepSpec):
        self.spec = spec
        self._result = SweepResult.empty(spec)
        self.fresh = True

    def pending(self) -> np.ndarray:
        return np.flatnonzero(~self._result.done)

    def begin(self) -> None:
        pass

    def write(self, chunk: ChunkResult) -> None:
        self._result.apply(chunk)

    def result(self) -> SweepResult:
        return self._result


# ---------------------------------------------------------------------------------------------------
# cells (run in the workers)


def init_worker(analysis: str | None = None) -> None:
    """Pool initializer: one numba (and BLAS) thread per worker, set before numba is imported in the
    process; then import the modules of ``analysis`` so that the first chunk does not pay for it."""
    os.environ["NUMBA_NUM_THREADS"] = "1"
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")
    if analysis is not None:
        import copwalk.analysis.poincare  # noqa: F401

        if analysis != "poincare":
            import copwalk.analysis.simulate  # noqa: F401


def _message(text: str) -> str:
    """One line, at most MESSAGE_BYTES of UTF-8 (never cutting a character)."""
    text = " ".join(str(text).split())
    raw = text.encode("utf-8")
    if len(raw) <= MESSAGE_BYTES:
        return text
    return raw[: MESSAGE_BYTES - 3].decode("utf-8", "ignore") + "..."


def _describe_exception(exc: BaseException) -> str:
    frames = traceback.extract_tb(exc.__traceback__)
    where = ""
    if frames:
        last = frames[-1]
        where = f" (at {Path(last.filename).name}:{last.lineno} in {last.name})"
    return _message(f"{type(exc).__name__}: {exc}{where}")


def validate_chunk(task) -> list[tuple[int, Config | None, str, str, str]]:
    """[(index, config or None, config hash, label '' | 'invalid' | 'error', message)] for a chunk."""
    base, source, cells = task
    out = []
    for i, overrides in cells:
        try:
            cfg = _cell_config(base, f"{source}[cell {i}]", overrides)
            from copwalk.problem import Problem

            Problem.from_config(cfg)  # the physical checks (an admissible path) make a cell valid too
            out.append((i, cfg, config_hash(cfg), "", ""))
        except ConfigError as exc:  # stored without the source, so the file does not depend on where the spec is
            out.append((i, None, "", "invalid", _message(f"{exc.key}: {exc.problem}" if exc.key else exc.problem)))
        except Exception as exc:  # noqa: BLE001 (a bug in validation: recorded, the sweep goes on)
            out.append((i, None, "", "error", _describe_exception(exc)))
    return out


@dataclass(frozen=True)
class ComputeTask:
    analysis: str
    steps: int | None
    converged_tol: float
    width: int
    cells: tuple  # ((index, Config, hash), ...)


def _poincare_cell(cfg: Config, task: ComputeTask) -> tuple[str, dict]:
    from copwalk.analysis.poincare import analyse
    from copwalk.outcomes import NoCycleError

    try:
        r = analyse(cfg)
    except NoCycleError:
        return "no_cycle", {}
    vals = {f.name: getattr(r, f.name) for f in _POINCARE_FIELDS if f.name != "n_fixed_points"}
    vals["n_fixed_points"] = len(r.fixed_points)
    return r.status, vals


def _simulate_values(sim, width: int, cfg: Config) -> dict:
    sdot_end = np.asarray(sim.sdot_end, dtype=np.float64).ravel()
    row = np.full(width, np.nan)
    row[: min(width, sdot_end.size)] = sdot_end[:width]
    saturation = math.nan
    t = np.asarray(sim.t, dtype=np.float64)
    if t.size > 1 and t[-1] > t[0]:  # time-weighted, each recorded point holding until the next
        cop = np.asarray(sim.cop, dtype=np.float64)[:-1]
        foot = cfg.robot.foot
        on_limit = (cop <= -foot.heel + SATURATION_MARGIN) | (cop >= foot.toe - SATURATION_MARGIN)
        dt = np.diff(t)
        saturation = float(dt[on_limit].sum() / dt.sum())
    return {"outcome": int(sim.outcome), "steps_completed": int(sim.steps_completed), "sdot0": float(sim.sdot0),
            "sdot_final": float(sdot_end[-1]) if sdot_end.size else math.nan, "sdot_end": row,
            "cop_min": float(sim.cop_min), "cop_max": float(sim.cop_max), "mean_speed": float(sim.mean_speed),
            "cop_saturation": saturation}


def _simulate_cell(cfg: Config, task: ComputeTask) -> tuple[str, dict]:
    from copwalk.analysis.simulate import simulate
    from copwalk.outcomes import NoCycleError

    try:
        sim = simulate(cfg, steps=task.steps, record=True)  # the time series give the CoP saturation
    except NoCycleError:
        return "no_cycle", {}
    return sim.outcome.label, _simulate_values(sim, task.width, cfg)


_REDUCED: OrderedDict = OrderedDict()  # per worker: reduced cycle of recent configs (basin cells share it)
_REDUCED_SIZE = 64


def _reduced_cycle(cfg: Config) -> tuple[float, float]:
    """(sdot_c(1), slope) of the zero dynamics of ``cfg``; NoCycleError propagates; NaN if no cycle."""
    from copwalk.analysis.poincare import analyse

    key = (cfg.robot, cfg.path, cfg.cop, cfg.control, cfg.plant_error, cfg.analysis)  # all but sim
    if key in _REDUCED:
        _REDUCED.move_to_end(key)
        return _REDUCED[key]
    r = analyse(cfg)
    value = (float(r.fixed_point), float(r.slope))
    _REDUCED[key] = value
    if len(_REDUCED) > _REDUCED_SIZE:
        _REDUCED.popitem(last=False)
    return value


def _basin_cell(cfg: Config, task: ComputeTask) -> tuple[str, dict]:
    from copwalk.analysis.simulate import simulate
    from copwalk.outcomes import NoCycleError, Outcome

    try:
        sim = simulate(cfg, steps=task.steps, record=True)
        _, slope = _reduced_cycle(cfg) if sim.outcome != Outcome.NO_CYCLE else (math.nan, math.nan)
    except NoCycleError:
        return "no_cycle", {}
    vals = _simulate_values(sim, task.width, cfg)
    cycle = float(sim.cycle_sdot_end)  # the reduced cycle the run was started from
    vals.update(cycle_sdot1=cycle, cycle_slope=slope)
    if sim.outcome != Outcome.COMPLETED:
        return sim.outcome.label, vals
    sdot_end = np.asarray(sim.sdot_end, dtype=np.float64).ravel()
    converged = False
    if math.isfinite(cycle) and sdot_end.size:
        within = np.abs(sdot_end - cycle) <= task.converged_tol * cycle
        vals["rel_error"] = abs(float(sdot_end[-1]) - cycle) / cycle
        if within[-1]:
            k = len(within) - 1
            while k > 0 and within[k - 1]:
                k -= 1
            vals["steps_to_converge"] = k + 1
            converged = True
    return ("converged" if converged else "walking"), vals


_CELLS: dict[str, Callable[[Config, ComputeTask], tuple[str, dict]]] = {
    "poincare": _poincare_cell, "simulate": _simulate_cell, "basin": _basin_cell,
}


def compute_chunk(task: ComputeTask) -> ChunkResult:
    """Run a chunk of cells (top-level, so process pools and Dask can pickle it)."""
    fields = FIELDS[task.analysis]
    labels = LABELS[task.analysis]
    k = len(task.cells)
    values = {f.name: np.full((k, task.width) if f.per_step else (k,), f.fill, dtype=f.dtype) for f in fields}
    status = np.empty(k, dtype=np.int8)
    hashes, messages = [], []
    cell_seconds = np.empty(k)
    cell = _CELLS[task.analysis]
    for n, (i, cfg, h) in enumerate(task.cells):
        t0 = time.perf_counter()
        msg = ""
        try:
            label, vals = cell(cfg, task)
            if label not in labels:
                raise ValueError(f"the {task.analysis} analysis returned the label {label!r}, which is not one "
                                 f"of {', '.join(labels)}")
            for name, v in vals.items():
                values[name][n] = v
        except Exception as exc:  # noqa: BLE001 (a bug: recorded with its message, the sweep goes on)
            label = "error"
            msg = _describe_exception(exc)
            for f in fields:  # nothing half-written for a cell that raised
                values[f.name][n] = f.fill
        cell_seconds[n] = time.perf_counter() - t0
        status[n] = labels.index(label)
        hashes.append(h)
        messages.append(msg)
    return ChunkResult(np.array([c[0] for c in task.cells], dtype=np.int64), status, hashes, messages, values,
                       float(cell_seconds.sum()), cell_seconds)


def _not_run_chunk(spec: SweepSpec, rows: list[tuple[int, str, str]]) -> ChunkResult:
    """Invalid (or validation-error) cells as a chunk: label and message, every value at its fill."""
    rows = sorted(rows)
    k = len(rows)
    width = spec.step_width
    values = {f.name: np.full((k, width) if f.per_step else (k,), f.fill, dtype=f.dtype) for f in spec.fields}
    return ChunkResult(np.array([r[0] for r in rows], dtype=np.int64),
                       np.array([spec.labels.index(r[1]) for r in rows], dtype=np.int8),
                       [""] * k, [r[2] for r in rows], values)


# ---------------------------------------------------------------------------------------------------
# running


def executor_map(executor) -> Callable[[Callable, Iterable], Iterator]:
    """A map over a ``concurrent.futures`` executor that yields results as they complete."""
    from concurrent.futures import as_completed

    def _map(fn, items):
        futures = [executor.submit(fn, item) for item in items]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    return _map


def dask_map(client) -> Callable[[Callable, Iterable], Iterator]:
    """A map over a ``dask.distributed.Client`` that yields results as they complete."""
    from distributed import as_completed

    def _map(fn, items):
        futures = client.map(fn, list(items), pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)

    return _map


def warm(spec: SweepSpec) -> float:
    """Compile (or load from numba's cache) every kernel the analysis uses, in this process, before any
    worker starts (numba issue 4807); returns the measured seconds of one base cell (for chunk sizes)."""
    base = spec.base
    cells: list[Config] = []
    for law in (1, 2):
        try:
            cells.append(with_overrides(base, {"control.law": law}))
        except ConfigError:
            pass
    task = ComputeTask(spec.analysis, min(spec.steps or base.sim.steps, 2), spec.converged_tol,
                       max(spec.step_width, 1), ())
    if spec.analysis != "poincare":
        try:
            import copwalk.analysis.simulate  # noqa: F401
        except ImportError as exc:
            raise SweepError(spec.source, "analysis", f"{spec.analysis} needs copwalk.analysis.simulate, which cannot be "
                                                      f"imported: {exc}") from None
    cell = _CELLS[spec.analysis]
    for cfg in cells:  # first calls: compilation or cache load
        try:
            cell(cfg, task)
        except Exception:  # noqa: BLE001 (the cells themselves will report it)
            pass
    _REDUCED.clear()
    t0 = time.perf_counter()
    try:
        cell(base, task)
    except Exception:  # noqa: BLE001
        pass
    seconds = time.perf_counter() - t0
    _REDUCED.clear()
    if spec.analysis != "poincare":  # timed on at most 2 steps; a run of N steps costs about N/2 times more
        seconds *= max(spec.steps or base.sim.steps, 2) / min(spec.steps or base.sim.steps, 2)
    return seconds


def auto_chunk(n: int, workers: int, cell_seconds: float, target_seconds: float = 0.5) -> int:
    """Cells per chunk: about ``target_seconds`` of work (so the per-chunk cost is small beside it), but
    at least 4 chunks per worker so that the load balances and the progress moves."""
    if n <= 0:
        return 1
    by_time = max(1, math.ceil(target_seconds / max(cell_seconds, 1e-4)))
    by_balance = max(1, math.ceil(n / (4 * max(workers, 1))))
    return int(min(by_time, by_balance, 2000))


def _chunks(items: list, size: int) -> list[list]:
    return [items[k:k + size] for k in range(0, len(items), size)]


@dataclass
class SweepRun:
    """What :func:`run_sweep` returns: the result and how the run went."""

    result: SweepResult
    n_cells: int
    n_todo: int  # cells that were pending when the run started
    n_invalid_new: int  # cells found invalid by this run
    first_invalid: str  # "cell i: message" of the first of them ("" if none)
    workers: int
    chunk_size: int
    n_chunks: int
    validate_seconds: float
    compute_seconds: float  # wall time of the compute phase
    cell_seconds: float  # sum over the computed cells of their own compute time (in the workers)
    wall_seconds: float
    cell_times: np.ndarray = field(default_factory=lambda: np.zeros(0))  # per computed cell, arrival order

    @property
    def overhead(self) -> float:
        """Cost of scheduling, transfer and writing per cell, relative to the cells' own compute time:
        (workers x compute-phase wall time - sum of cell times) / sum of cell times."""
        if self.cell_seconds <= 0:
            return math.nan
        return (self.workers * self.compute_seconds - self.cell_seconds) / self.cell_seconds


def run_sweep(spec: SweepSpec, sink=None, *, map: Callable = builtins.map, workers: int = 1,  # noqa: A002
              chunk_size: int | None = None, cell_seconds: float | None = None,
              progress: Callable[[str, int, int], None] | None = None) -> SweepRun:
    """Validate the pending cells of ``spec``, then compute them in chunks through ``map``.

    ``sink``: where results go (default a :class:`MemorySink`); its ``pending()`` says which cells to run
    (a resumed file: only the missing ones). ``workers`` only sizes the chunks (:func:`auto_chunk`, with
    ``cell_seconds`` from :func:`warm` if given). ``progress(phase, done, total)`` is called as chunks
    arrive, phase ``"validate"`` or ``"compute"``. Raises :class:`SweepError` if every cell of a fresh
    sweep is invalid.
    """
    t_start = time.perf_counter()
    sink = sink if sink is not None else MemorySink(spec)
    todo = [int(i) for i in sink.pending()]
    report = progress or (lambda phase, done, total: None)

    # 1. validate every pending cell before any work (in chunks through the same map)
    vsize = max(1, min(200, math.ceil(len(todo) / (4 * max(workers, 1))))) if todo else 1
    vtasks = [(spec.base, spec.source, [(i, spec.overrides(i)) for i in part]) for part in _chunks(todo, vsize)]
    runnable: list[tuple[int, Config, str]] = []
    not_run: list[tuple[int, str, str]] = []
    report("validate", 0, len(todo))
    seen = 0
    for out in map(validate_chunk, vtasks):
        for i, cfg, h, label, msg in out:
            if cfg is None:
                not_run.append((i, label, msg))
            else:
                runnable.append((i, cfg, h))
        seen += len(out)
        report("validate", seen, len(todo))
    runnable.sort(key=lambda c: c[0])
    not_run.sort()
    t_valid = time.perf_counter()
    if todo and not runnable and len(todo) == spec.n_cells:
        i, _, msg = not_run[0]
        raise SweepError(spec.source, "axes", f"every one of the {spec.n_cells} cells is invalid, "
                                              f"first (cell {i}): {msg}")
    first_invalid = next((f"cell {i}: {m}" for i, lab, m in not_run if lab == "invalid"), "")
    n_invalid = sum(1 for r in not_run if r[1] == "invalid")

    # 2. compute the runnable cells in chunks; write each chunk as it arrives
    sink.begin()
    if not_run:
        sink.write(_not_run_chunk(spec, not_run))
    if chunk_size is None:
        chunk_size = auto_chunk(len(runnable), workers, cell_seconds if cell_seconds else 0.03)
    width = max(spec.step_width, 1) if spec.analysis != "poincare" else 0
    tasks = [ComputeTask(spec.analysis, spec.steps, spec.converged_tol, width, tuple(part))
             for part in _chunks(runnable, chunk_size)]
    done = len(not_run)
    report("compute", done, len(todo))
    t_compute = time.perf_counter()
    cell_sum = 0.0
    times = []
    for chunk in map(compute_chunk, tasks):
        sink.write(chunk)
        cell_sum += chunk.seconds
        times.append(chunk.cell_seconds)
        done += len(chunk.indices)
        report("compute", done, len(todo))
    t_end = time.perf_counter()
    return SweepRun(result=sink.result(), n_cells=spec.n_cells, n_todo=len(todo), n_invalid_new=n_invalid,
                    first_invalid=first_invalid, workers=max(workers, 1), chunk_size=chunk_size,
                    n_chunks=len(tasks),
                    validate_seconds=t_valid - t_start, compute_seconds=t_end - t_compute,
                    cell_seconds=cell_sum, wall_seconds=t_end - t_start,
                    cell_times=np.concatenate(times) if times else np.zeros(0))
