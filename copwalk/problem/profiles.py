"""The registry of CoP profiles l^d(s): each one packs its config keys into the array that the one
evaluator :func:`copwalk.core.cop.cop_at` reads (layout in :mod:`copwalk.core.cop`).

A new profile is one :func:`register` call here, its keys in :class:`copwalk.config.CopConfig` and
their validation in :mod:`copwalk.config.validate` (docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from copwalk.core.cop import MODE_CONSTANT, MODE_LINEAR
from copwalk.registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import CopConfig


@dataclass(frozen=True)
class CopProfile:
    """One kind of l^d(s)."""

    name: str  # the value of cop.profile
    keys: tuple[str, ...]  # the cop.* keys it reads
    knots: Callable[["CopConfig"], tuple[int, tuple, tuple]]  # (mode, knots, values)
    describe: Callable[["CopConfig"], str]  # one line for summaries

    def pack(self, cop: "CopConfig") -> np.ndarray:
        """The packed profile (float64, or complex128 if a value is complex)."""
        mode, knots, values = self.knots(cop)
        items = [float(mode), float(len(knots)), *knots, *values]
        dtype = np.complex128 if any(isinstance(v, complex) for v in items) else np.float64
        return np.array(items, dtype=dtype)


PROFILES: Registry = Registry("CoP profile")  # name -> CopProfile


def register(profile: CopProfile) -> CopProfile:
    return PROFILES.register(profile.name, profile)


def profile_of(cop: "CopConfig") -> CopProfile:
    return PROFILES[cop.profile]


register(CopProfile(
    "linear", ("start", "end"),
    knots=lambda c: (MODE_LINEAR, (0.0, 1.0), (c.start, c.end)),
    describe=lambda c: f"l^d linear {c.start:g} -> {c.end:g} m",
))
register(CopProfile(
    "piecewise_constant", ("breakpoints", "values"),
    knots=lambda c: (MODE_CONSTANT, c.breakpoints, c.values),
    describe=lambda c: f"l^d piecewise constant {list(c.values)} m at s = {list(c.breakpoints)}",
))
register(CopProfile(
    "table", ("s", "l"),
    knots=lambda c: (MODE_LINEAR, c.s, c.l),
    describe=lambda c: f"l^d table of {len(c.s)} points",
))
