"""Derivatives of the gait with respect to any numeric configuration key, exactly.

For a key theta, the configuration is rebuilt with theta + i h (h = 1e-30): every packed array of the
:class:`copwalk.problem.Problem` becomes complex, and every kernel (dtype-generic) carries the
derivative in the imaginary parts, with no subtraction and so no step-size error (complex-step
differentiation). On top of that, the implicit function theorem at the fixed point:

* the fixed point x*, phi(x*; theta) = x*: one Newton step in complex arithmetic from the real root,
  x* + (phi(x*) - x*) / (1 - Delta), gives dx*/dtheta = phi_theta / (1 - Delta);
* the slope Delta(theta) = phi'(x*(theta); theta): the variational equation of the zero dynamics run
  at the complex x* (so its motion with theta is included);
* the step duration and the mean speed (step length / duration) at the complex x*;
* the basin edges: law 1's closed form (conditions linear in zeta(0), at their binding s: the
  envelope theorem), law 2's by one complex Newton step on the condition that fails at the edge.

``sensitivities(cfg, keys)`` returns {key: {quantity: d quantity / d key}} in the config's units (per
degree for angles, per m, per kg ...), plus the elasticities (key / quantity) d quantity / d key.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from dataclasses import dataclass

import numpy as np

from copwalk.config import Config
from copwalk.errors import ConfigError
from copwalk.outcomes import NoCycleError, Outcome
from copwalk.problem import Problem
from copwalk.problem.laws import law_of
from copwalk.problem.profiles import profile_of
from copwalk.problem.reduced import (ZeroDynamics, complex_fixed_point, edge_newton, return_map_and_slope, search_cycle)

H = 1e-30  # the imaginary step
QUANTITIES = ("fixed_point", "slope", "mean_speed", "step_duration", "basin_min", "basin_max")
UNITS = {"fixed_point": "1/s", "slope": "", "mean_speed": "m/s", "step_duration": "s", "basin_min": "1/s",
         "basin_max": "1/s"}
# sections whose numbers never reach the reduced analysis (they are the full-order run's)
_FULL_ORDER_ONLY = ("plant_error", "sim", "analysis")
_INDEXED = re.compile(r"^(.*?)((?:\[\d+\])+)$")  # path.q_end[2], path.bezier[3][2]


def _split_key(key: str) -> tuple[str, list[int] | None]:
    m = _INDEXED.match(key.strip())
    if m is None:
        return key.strip(), None
    return m.group(1), [int(j) for j in re.findall(r"\[(\d+)\]", m.group(2))]


def _item(v, index):
    for j in index:
        v = v[j]
    return v


def _with_item(v, index, delta):
    j = index[0]
    return tuple((x + delta if len(index) == 1 else _with_item(x, index[1:], delta)) if i == j else x
                 for i, x in enumerate(v))


@dataclass(frozen=True)
class Sensitivity:
    """The derivatives of the Poincare quantities with respect to some config keys."""

    keys: tuple[str, ...]
    values: dict  # quantity -> value at the config
    derivatives: dict  # key -> {quantity: d quantity / d key}
    key_values: dict  # key -> its value

    def elasticity(self, key: str, quantity: str) -> float:
        """(key / quantity) d quantity / d key: the relative change per relative change."""
        q = self.values[quantity]
        return self.key_values[key] / q * self.derivatives[key][quantity] if q else math.nan

    def to_dict(self) -> dict:
        return {k: {q: _num(v) for q, v in d.items()} for k, d in self.derivatives.items()}


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def numeric_keys(cfg: Config) -> list[str]:
    """Every numeric key the reduced analysis reads: the robot, the path, the CoP profile's own keys,
    and law 2's K_vs and (if a number) its target."""
    keys = []
    plain = cfg.to_dict()

    def walk(node, prefix):
        for name, v in node.items():
            key = f"{prefix}.{name}" if prefix else name
            if isinstance(v, dict):
                walk(v, key)
            elif isinstance(v, list):
                for i, x in enumerate(v):
                    if isinstance(x, float):
                        keys.append(f"{key}[{i}]")
                    elif isinstance(x, list):  # path.bezier: rows of control points
                        keys.extend(f"{key}[{i}][{k}]" for k, y in enumerate(x) if isinstance(y, float))
            elif isinstance(v, float):
                keys.append(key)

    walk({k: plain[k] for k in ("robot", "path")}, "")
    for k in profile_of(cfg.cop).keys:
        v = getattr(cfg.cop, k)
        keys.extend([f"cop.{k}"] if isinstance(v, float) else [f"cop.{k}[{i}]" for i in range(len(v))])
    keys += [f"control.{k}" for k in law_of(cfg.control.law).keys  # the law's own keys (none for law 1)
             if isinstance(getattr(cfg.control, k), float)]
    return keys


def key_value(cfg: Config, key: str) -> float:
    node, last, index = _locate(cfg, key)
    v = getattr(node, last)
    return float(_item(v, index)) if index is not None else float(v)


def _locate(cfg: Config, key: str):
    """(the dataclass holding the key, its field name, list index or None); ConfigError if unknown."""
    dotted, index = _split_key(key)
    parts = dotted.split(".")
    node = cfg
    for depth, part in enumerate(parts):
        names = [f.name for f in dataclasses.fields(node) if f.name not in ("source", "overrides")]
        if part not in names:
            prefix = ".".join(parts[:depth])
            match = difflib.get_close_matches(part, names, n=1, cutoff=0.6)
            hint = f" (did you mean {(prefix + '.' if prefix else '') + match[0]!r}?)" if match else ""
            raise ConfigError("--sensitivity", key, f"unknown key{hint}")
        if depth < len(parts) - 1:
            node = getattr(node, part)
            if not dataclasses.is_dataclass(node):
                raise ConfigError("--sensitivity", key, f"{'.'.join(parts[:depth + 1])} is a value, not a section")
    v = getattr(node, parts[-1])
    if dataclasses.is_dataclass(v):
        raise ConfigError("--sensitivity", key, "is a section, not a number")
    if isinstance(v, tuple):
        if index is None:
            raise ConfigError("--sensitivity", key, f"is a list of {len(v)}: give one item, e.g. {key}[0]")
        item = v
        for depth, j in enumerate(index):
            if not isinstance(item, tuple):
                raise ConfigError("--sensitivity", key, "has fewer levels of lists than indices")
            if not 0 <= j < len(item):
                raise ConfigError("--sensitivity", key, f"index out of range (the list has {len(item)} items)")
            item = item[j]
        if isinstance(item, tuple):
            raise ConfigError("--sensitivity", key, f"is a list of {len(item)}: give one item, e.g. {key}[0]")
    elif index is not None:
        raise ConfigError("--sensitivity", key, "only a list value can be indexed")
    if isinstance(v, bool) or not isinstance(v if index is None else _item(v, index), (int, float)) or isinstance(v, int):
        raise ConfigError("--sensitivity", key, "is not a real number (derivatives need one)")
    return node, parts[-1], index


def perturbed(cfg: Config, key: str, delta: complex) -> Config:
    """``cfg`` with ``delta`` added to the value at ``key`` (no validation: a complex value is meant)."""
    dotted, index = _split_key(key)
    parts = dotted.split(".")

    def rebuild(node, depth):
        name = parts[depth]
        if depth == len(parts) - 1:
            v = getattr(node, name)
            if index is not None:
                v = _with_item(v, index, delta)
            else:
                v = v + delta
            return dataclasses.replace(node, **{name: v})
        return dataclasses.replace(node, **{name: rebuild(getattr(node, name), depth + 1)})

    return rebuild(cfg, 0)


def _values(zdyn: ZeroDynamics, problem: Problem, base: dict) -> dict:
    """The quantities on a (possibly complex) zero dynamics, the real searches taken from ``base``."""
    complex_run = zdyn.is_complex
    x = complex_fixed_point(zdyn) if complex_run else base["fixed_point"]
    _, slope = return_map_and_slope(zdyn, x)
    step = zdyn.step(x / zdyn.alpha_value)
    duration = step.duration
    out = {"fixed_point": x, "slope": slope, "step_duration": duration,
           "mean_speed": problem.reference.step_length / duration}
    for edge, side in (("basin_min", "lower"), ("basin_max", "upper")):
        out[edge] = edge_newton(zdyn, base[edge], side) if complex_run else base[edge]
    return out


def sensitivities(cfg: Config, keys) -> Sensitivity:
    """d quantity / d key for the Poincare quantities (QUANTITIES) and each key ("all": every key of
    :func:`numeric_keys`). Raises ConfigError for a key that is not a real number, NoCycleError
    without a cycle."""
    keys = list(keys)
    if "all" in keys:
        keys = [k for k in keys if k != "all"] + [k for k in numeric_keys(cfg) if k not in keys]
    for key in keys:
        _locate(cfg, key)
    problem = Problem.from_config(cfg)
    zdyn = problem.zero_dynamics()
    search = search_cycle(zdyn)
    if search.outcome != Outcome.CYCLE:
        raise NoCycleError("no cyclic gait: nothing to differentiate")
    base = {"fixed_point": search.fixed_point, "basin_min": search.basin_min, "basin_max": search.basin_max}
    values = {k: float(np.real(v)) for k, v in _values(zdyn, problem, base).items()}
    derivatives = {}
    for key in keys:
        if key.split(".")[0] in _FULL_ORDER_ONLY:
            derivatives[key] = {q: 0.0 for q in QUANTITIES}
            continue
        pc = Problem.build(perturbed(cfg, key, 1j * H), check=False)
        vc = _values(pc.zero_dynamics(), pc, base)
        derivatives[key] = {q: float(np.imag(vc[q])) / H for q in QUANTITIES}
    return Sensitivity(tuple(keys), values, derivatives, {k: key_value(cfg, k) for k in keys})
