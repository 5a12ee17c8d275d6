"""The configuration schema: frozen, typed dataclasses, one per YAML section (validated by
:mod:`copwalk.config.validate`, read by :mod:`copwalk.config.loader`).

Units are the file's: angles in degrees (``PathConfig.*_rad`` give radians), lengths in m, masses in
kg, inertias in kg m^2 about the link's proximal joint, times in s.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any

import numpy as np

PACKAGED_SOURCE = "<packaged paper.yaml>"
COP_PROFILES = ("linear", "piecewise_constant", "table")
TERRAIN_DISTRIBUTIONS = ("flat", "normal", "uniform", "table")
RESTART_RULES = ("projection", "paper")
PUSH_POINTS = ("hip", "torso")
PAPER_TORQUE_LIMIT = 150.0  # N m, the paper's actuators (Sect. 5.1: "maximal torque less than 150 Nm")

# Fields and sections marked OMIT are left out of the canonical YAML while they hold their default, so
# that the configs written before they existed keep their YAML and hash.
OMIT = {"omit_default": True}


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
    """The reference path q^d(s), deg: the paper's four-point form (q_end, dq_end, q_mid, alpha) or a
    Bezier form (``bezier``: 5 rows of M + 1 control points, M >= 3), one or the other
    (copwalk.problem.paths; docs/bezier.md)."""

    q_end: tuple[float, ...] | None = field(default=None, metadata=OMIT)  # q^d(1), deg
    dq_end: tuple[float, ...] | None = field(default=None, metadata=OMIT)  # dq^d(1)/ds, deg per unit s
    q_mid: tuple[float, ...] | None = field(default=None, metadata=OMIT)  # q^d(0.5), deg
    alpha: float | None = field(default=None, metadata=OMIT)  # eq. (15)
    bezier: tuple[tuple[float, ...], ...] | None = field(default=None, metadata=OMIT)  # control points, deg
    complete: bool = field(default=True, metadata=OMIT)  # bezier: make c_0, c_1 impact invariant (eq. 15)
    tolerance: float = field(default=1e-6, metadata=OMIT)  # bezier, complete false: largest residual, deg

    @property
    def kind(self) -> str:
        """The path type (copwalk.problem.paths): "bezier" or "four_point"."""
        return "four_point" if self.bezier is None else "bezier"

    @property
    def q_end_rad(self) -> np.ndarray:
        return np.asarray(self.q_end) * (np.pi / 180.0)  # = np.radians, which refuses complex

    @property
    def dq_end_rad(self) -> np.ndarray:
        return np.asarray(self.dq_end) * (np.pi / 180.0)  # = np.radians, which refuses complex

    @property
    def q_mid_rad(self) -> np.ndarray:
        return np.asarray(self.q_mid) * (np.pi / 180.0)  # = np.radians, which refuses complex

    @property
    def bezier_rad(self) -> np.ndarray:
        """(5, M + 1) control points, rad."""
        return np.asarray(self.bezier) * (np.pi / 180.0)


FOUR_POINT_KEYS = ("q_end", "dq_end", "q_mid", "alpha")
BEZIER_KEYS = ("bezier", "complete", "tolerance")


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
    # the impact's restart of sdot: "projection" (least squares of dq+ on q'(0)) or "paper" (sdot-/alpha)
    restart: str = field(default="projection", metadata=OMIT)


@dataclass(frozen=True, slots=True)
class ActuatorConfig:
    """Limits of the plant's actuators: |Gamma_i| <= torque_limit on all five joints (None: no limit)."""

    torque_limit: float | None = None  # N m


@dataclass(frozen=True, slots=True)
class TerrainConfig:
    """The height of each foothold above the previous one, h_k i.i.d. (copwalk.analysis.terrain).

    ``flat``: 0. ``normal``: N(0, sigma^2). ``uniform``: U(-sigma, sigma). ``table``: one of ``heights``
    with equal probability. ``slope`` (deg, uphill positive) adds tan(slope) x the nominal step length
    to every height. ``seed``: numpy's default_rng seed, stored with every result."""

    distribution: str = "flat"
    sigma: float = 0.0  # m
    heights: tuple[float, ...] = ()  # m
    seed: int = 0
    slope: float = 0.0  # deg


@dataclass(frozen=True, slots=True)
class PushConfig:
    """Push-recovery curves (copwalk.analysis.push): an impulse on ``point`` at phase s of a step on the
    cycle; survived when the walk then completes ``recovery_steps`` steps. The impulse's direction is
    (cos a, sin a) forward, a = ``angle`` (deg, upward positive); backward pushes use -x."""

    point: str = "hip"
    phases: int = 21  # s samples in [0, 1] (ends excluded by `margin`)
    margin: float = 0.02  # first and last s sampled: margin, 1 - margin
    angle: float = 0.0  # deg
    max_impulse: float = 60.0  # N s, the bisection's upper bracket
    tolerance: float = 0.1  # N s, the bisection's resolution
    recovery_steps: int = 8


@dataclass(frozen=True, slots=True)
class MfptConfig:
    """The Markov chain over sdot at the start of a step (copwalk.analysis.mfpt)."""

    bins: int = 1000  # sdot bins (500-2000)
    sdot_min: float = 0.0  # 1/s, grid range; 0: 0.4 x the cyclic sdot(0)
    sdot_max: float = 0.0  # 1/s; 0: 1.8 x the cyclic sdot(0)
    samples: int = 16  # terrain strata per bin
    mc_steps: int = 2000  # steps of each Monte Carlo walk (a walk that survives them is censored)
    section: float = 0.5  # the chain's Poincare section: this phase s of every step


@dataclass(frozen=True, slots=True)
class AnalysisConfig:
    grid: int
    phase_curves: int
    map_samples: int


# copwalk optimize: what is minimised (basin: its width in sdot_k(1) maximised; basin_ratio: basin_max / basin_min)
OBJECTIVES = ("torque", "basin", "basin_ratio", "slope", "gsn")
FREE_KEYS = ("path.q_end", "path.dq_end", "path.q_mid", "path.alpha", "cop.start", "cop.end", "control.target")


@dataclass(frozen=True, slots=True)
class OptimizeConfig:
    """Gait design (``copwalk optimize``, docs/optimize.md)."""

    objective: str  # one of OBJECTIVES
    free: tuple[str, ...]  # decision variables: keys of FREE_KEYS, whole (path.q_end) or one item (path.q_end[2])
    speed: float | None  # required mean speed, m/s (None: the starting gait's own)
    speed_tol: float  # |mean speed - speed| allowed, m/s
    clearance: float  # peak of the sinusoid the swing foot stays above, m
    torque_limit: float  # |Gamma_i| bound, N m
    rz_margin: float  # R_z above this, N
    mu: float  # friction coefficient: |R_x / R_z| <= mu (also at the impact)
    rho_max: float  # |Delta| bound of the cyclic gait
    j_max: float | None  # bound on J (N^2 m s) when the objective is another one (None: none)
    gsn_max: float | None  # bound on the reduced cycle's gait sensitivity norm when it is not the objective
    basin_width_min: float | None  # law 1: bound from below on the basin's width in sdot_k(1), 1/s
    max_change: float  # deg: each free angle of q^d(1), q^d(1/2) stays within this of its start value
    grid: int  # s intervals of the tables inside the optimisation (the result is re-analysed on analysis.grid)
    max_iter: int  # SLSQP iterations per start
    starts: int  # starts: the config's gait, then starts - 1 random perturbations of it
    perturb: float  # deg: size of those perturbations (uniform in [-perturb, perturb] on every free angle)
    seed: int  # of the perturbations


@dataclass(frozen=True, slots=True)
class Config:
    robot: RobotConfig
    path: PathConfig
    cop: CopConfig
    control: ControlConfig
    plant_error: PlantErrorConfig
    sim: SimConfig
    analysis: AnalysisConfig
    optimize: OptimizeConfig
    actuators: ActuatorConfig = field(default_factory=ActuatorConfig, metadata=OMIT)
    terrain: TerrainConfig = field(default_factory=TerrainConfig, metadata=OMIT)
    push: PushConfig = field(default_factory=PushConfig, metadata=OMIT)
    mfpt: MfptConfig = field(default_factory=MfptConfig, metadata=OMIT)
    source: str = field(default="<dict>", compare=False)
    # the overrides applied, as (dotted key, "key=value"), so that a later check can name them
    overrides: tuple = field(default=(), compare=False, repr=False)

    def error(self, key: str, problem: str):
        """A :class:`copwalk.errors.ConfigError` about this config: its source, the dotted key and,
        where an override set that key, the override (the same line the loader gives)."""
        from copwalk.errors import ConfigError

        for okey, text in reversed(self.overrides):
            if related_keys(key, okey):
                problem = f"{problem} [override: {text}]"
                break
        return ConfigError(self.source, key, problem)

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict in schema order (lists, floats, ints, str), without ``source``.

        The ``optimize`` section is left out when it is the packaged default: it never reaches an
        analysis, and so configs, result files and sweep files of earlier versions keep their hashes."""
        out = _as_plain(self)
        from copwalk.config.loader import default_optimize

        if self.optimize == default_optimize():
            del out["optimize"]
        return out


def _as_plain(obj) -> dict[str, Any]:
    out = {}
    for f in dataclasses.fields(obj):
        if f.name in ("source", "overrides"):
            continue
        v = getattr(obj, f.name)
        if f.metadata.get("omit_default") and v == _default_of(f):
            continue
        if dataclasses.is_dataclass(v):
            v = _as_plain(v)
        elif isinstance(v, tuple):
            v = [list(x) if isinstance(x, tuple) else x for x in v]  # path.bezier: rows of control points
        out[f.name] = v
    return out


def _default_of(f: dataclasses.Field):
    return f.default_factory() if f.default is dataclasses.MISSING else f.default


def _schema_of(cls) -> dict[str, Any]:
    """{key: sub-schema for a section, None for a value}, in field order."""
    hints = typing.get_type_hints(cls)
    tree = {}
    for f in dataclasses.fields(cls):
        if f.name in ("source", "overrides"):
            continue
        t = hints[f.name]
        tree[f.name] = _schema_of(t) if dataclasses.is_dataclass(t) else None
    return tree


_SCHEMA = _schema_of(Config)



def related_keys(error_key: str, override_key: str) -> bool:
    """Whether one dotted key is the other or lies inside it (``path`` and ``path.q_end[0]``)."""
    a, b = error_key.replace(" ", ""), override_key.replace(" ", "")
    return any(x == y or x.startswith(y + ".") or x.startswith(y + "[") for x, y in ((a, b), (b, a)))
