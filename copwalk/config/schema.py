"""The configuration schema: frozen, typed dataclasses, one per YAML section (validated by
:mod:`copwalk.config.validate`, read by :mod:`copwalk.config.loader`).

Every field is a key declared by :func:`copwalk.config.keys.key` or ``section``: its default (none:
the packaged paper.yaml gives it), unit, check, doc and ``since`` (the hash rule of keys.py). Units
are the file's: angles in degrees (``PathConfig.*_rad`` give radians), lengths in m, masses in kg,
inertias in kg m^2 about the link's proximal joint, times in s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from copwalk.config.keys import (above, at_least, at_most, both, canonical, finite_pair, key, lookup, section, tree,
                                 within)

PACKAGED_SOURCE = "<packaged paper.yaml>"
COP_PROFILES = ("linear", "piecewise_constant", "table")
# control.law's codes and titles (tests/config/test_keys.py checks them against copwalk.problem.laws)
CONTROL_LAWS = {1: "CoP tracked", 2: "CoP monitored"}
TERRAIN_DISTRIBUTIONS = ("flat", "normal", "uniform", "table")
RESTART_RULES = ("projection", "paper")
CORRECTIONS = ("none", "bezier")  # the post-impact correction of the reference (core/correction.py)
MFPT_MODELS = ("full", "reduced")  # the MFPT chain's one-step map: full-order simulations or the reduced model
PUSH_POINTS = ("hip", "torso")
PAPER_TORQUE_LIMIT = 150.0  # N m, the paper's actuators (Sect. 5.1: "maximal torque less than 150 Nm")
JOINTS = ("q1", "q2", "q3", "q4", "q5")
JOINT_NAMES = ("stance knee", "stance hip", "swing knee", "swing hip", "stance ankle")  # q1..q5, docs/model.md

# The hash rule (copwalk/config/keys.py): a key added after 0.1 gives since= and a default, and is
# left out of the canonical dict at that default, so adding it changes no existing config's hash.


@dataclass(frozen=True, slots=True)
class LinkParams:
    length: float = key(unit="m", doc="link length")
    mass: float = key(unit="kg", doc="link mass")
    com: float = key(unit="m", doc="centre of mass from the proximal joint (hip for torso and thigh, knee for shank)")
    inertia: float = key(unit="kg m^2", doc="inertia about the proximal joint")


@dataclass(frozen=True, slots=True)
class FootParams:
    height: float = key(unit="m", doc="h_p, the ankle above the sole")
    heel: float = key(unit="m", doc="l_min: the heel at x = -heel from the ankle")
    toe: float = key(unit="m", doc="l_max: the toe at x = +toe")


@dataclass(frozen=True, slots=True)
class RobotConfig:
    gravity: float = key(unit="m/s^2", doc="gravity")
    rotor_inertia: float = key(unit="kg m^2", doc="hip and knee motors, adds 1/2 I_m dq_i^2 (i = 1..4)")
    foot: FootParams = section(FootParams, doc="the stance foot")
    torso: LinkParams = section(LinkParams, doc="the torso")
    thigh: LinkParams = section(LinkParams, doc="each thigh")
    shank: LinkParams = section(LinkParams, doc="each shank")
    # per joint q1..q5, [lo, hi] or None; None: no limits (the paper publishes none for its robot)
    joint_limits: tuple[tuple[float, float] | None, ...] | None = key(
        None, unit="deg", since="2026-12-24", check=finite_pair,
        doc="range of each joint q1..q5, [lo, hi] or null (no limit); null: none on any joint")


@dataclass(frozen=True, slots=True)
class ToeRollConfig:
    """The toe-rotation sub-phase of single support (docs/toe-rotation.md): the stance foot flat on
    [0, start), rotating about its toe on [start, 1] to q_f^d(1) = ``angle``."""

    start: float = key(unit="1", doc="s_r, where the stance foot starts rotating about its toe")
    angle: float = key(unit="deg", doc="q_f^d(1), the stance foot's angle at the impact (heel up)")


@dataclass(frozen=True, slots=True)
class PathConfig:
    """The reference path q^d(s), deg: the paper's four-point form (q_end, dq_end, q_mid, alpha) or a
    Bezier form (``bezier``: 5 rows of M + 1 control points, M >= 3), one or the other
    (copwalk.problem.paths; docs/bezier.md)."""

    q_end: tuple[float, ...] | None = key(None, unit="deg", doc="q^d(1)", optional=True)
    dq_end: tuple[float, ...] | None = key(None, unit="deg", doc="dq^d(1)/ds, deg per unit s", optional=True)
    q_mid: tuple[float, ...] | None = key(None, unit="deg", doc="q^d(0.5)", optional=True)
    alpha: float | None = key(None, unit="1", doc="alpha of eq. (15)", optional=True)
    bezier: tuple[tuple[float, ...], ...] | None = key(None, unit="deg", doc="Bezier control points, 5 rows of "
                                                       "M + 1 (docs/bezier.md)", since="2026-12-24")
    complete: bool = key(True, unit="", doc="bezier: compute c_0, c_1 for impact invariance (eq. 15)",
                         since="2026-12-24")
    tolerance: float = key(1e-6, unit="deg", doc="bezier with complete false: largest residual accepted",
                           since="2026-12-24")
    toe_roll: ToeRollConfig | None = key(None, unit="", since="2026-12-24",
                                         doc="null (the foot flat all step) or {start: s_r, angle: deg}: the "
                                             "toe-rotation sub-phase (docs/toe-rotation.md)")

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

    profile: str = key(unit="", choices=COP_PROFILES, doc="the shape of l^d(s)")
    start: float = key(0.0, unit="m", doc="linear: l^d(0)")
    end: float = key(0.0, unit="m", doc="linear: l^d(1)")
    breakpoints: tuple[float, ...] = key((), unit="1", doc="piecewise_constant: the interior breakpoints in s")
    values: tuple[float, ...] = key((), unit="m", doc="piecewise_constant: l^d on each interval")
    s: tuple[float, ...] = key((), unit="1", doc="table: the knots, 0 to 1")
    l: tuple[float, ...] = key((), unit="m", doc="table: l^d at the knots")  # noqa: E741 (the paper's symbol)


@dataclass(frozen=True, slots=True)
class ControlConfig:
    law: int = key(unit="1", choices=tuple(CONTROL_LAWS),
                   doc="1: CoP tracked (eqs. 17-23); 2: CoP monitored (eqs. 27-31)")
    kvs: float = key(unit="1/s", doc="K_vs of eq. (28)")
    target: str | float = key(unit="1/s", doc="law 2's sdot_c: 'cyclic' or a constant")
    nu: float = key(unit="1", doc="eq. (19), 0 < nu < 1")
    epsilon: float = key(unit="s", doc="eq. (18)")
    correction: str = key("none", unit="", choices=CORRECTIONS, since="2026-12-24",
                          doc="post-impact correction of the reference: 'none' or 'bezier' (q^d + q_c, q_c through "
                              "the post-impact state and its velocity at s = 0, zero with two derivatives at "
                              "s = control.blend; Westervelt et al. 6.6)")
    blend: float = key(0.5, unit="1", check=both(above(0), at_most(1)), since="2026-12-24",
                       doc="s_c: the phase by which the correction has blended back into q^d, 0 < s_c <= 1")


@dataclass(frozen=True, slots=True)
class LinkError:
    mass: float = key(unit="1", doc="relative: plant mass = (1 + mass) * model mass")
    inertia: float = key(unit="1", doc="relative: plant joint inertia = (1 + inertia) * model joint inertia")


@dataclass(frozen=True, slots=True)
class PlantErrorConfig:
    torso: LinkError = section(LinkError, doc="the plant's torso")
    thigh: LinkError = section(LinkError, doc="the plant's thighs")
    shank: LinkError = section(LinkError, doc="the plant's shanks")


@dataclass(frozen=True, slots=True)
class SimConfig:
    steps: int = key(unit="1", check=at_least(1, "at least one step"), doc="steps simulated")
    speed_factor: float = key(unit="1", check=above(0), doc="initial sdot(0) = factor x cyclic sdot(0)")
    joint_offset: tuple[float, ...] = key(unit="deg", doc="initial q - q^d(0)")
    velocity_error: tuple[float, ...] = key(unit="deg/s", doc="initial dq - dq^d(0)")
    rtol: float = key(unit="1", check=above(0), doc="DOPRI5 relative tolerance")
    atol: float = key(unit="1", check=above(0), doc="DOPRI5 absolute tolerance")
    max_time: float = key(unit="s", check=above(0), doc="simulated time before giving up")
    restart: str = key("projection", unit="", choices=RESTART_RULES, since="2026-12-21",
                       doc="the impact's restart of sdot: 'projection' (least squares of dq+ on q'(0)) "
                           "or 'paper' (sdot-/alpha)")


@dataclass(frozen=True, slots=True)
class ActuatorConfig:
    """Limits of the plant's actuators: |Gamma_i| <= torque_limit on all five joints (None: no limit)."""

    torque_limit: float | None = key(None, unit="N m", check=above(0),
                                     doc="|Gamma_i| bound on all five joints; 'paper': 150 N m; null: none")


@dataclass(frozen=True, slots=True)
class TerrainConfig:
    """The height of each foothold above the previous one, h_k i.i.d. (copwalk.analysis.terrain).

    ``flat``: 0. ``normal``: N(0, sigma^2). ``uniform``: U(-sigma, sigma). ``table``: one of ``heights``
    with equal probability. ``slope`` (deg, uphill positive) adds tan(slope) x the nominal step length
    to every height. ``seed``: numpy's default_rng seed, stored with every result."""

    distribution: str = key("flat", unit="", choices=TERRAIN_DISTRIBUTIONS, doc="of the foothold heights")
    sigma: float = key(0.0, unit="m", check=both(at_least(0.0), at_most(0.2, "more is not walking ground for this robot")),
                       doc="scale of normal and uniform")
    heights: tuple[float, ...] = key((), unit="m", doc="table: the heights drawn with equal probability")
    seed: int = key(0, unit="1", check=at_least(0), doc="numpy's default_rng seed")
    slope: float = key(0.0, unit="deg", check=lambda x: None if abs(x) < 20 else "|slope| must be < 20 deg",
                       doc="uphill positive")
    friction: float | None = key(None, unit="1", check=above(0), since="2026-12-24",
                                 doc="Coulomb mu at the stance foot and the landing impulse, |R_x| <= mu R_z; "
                                     "null: no limit")
    edge: float | None = key(None, unit="1", check=both(above(0), lambda x: None if x < 1 else
                                                        f"must be < 1 (a fraction of the step length), got {x:.6g}"),
                             since="2026-12-24",
                             doc="where the height changes, from the stance ankle, in step lengths; null: midway "
                                 "between the stance toe and the nominal landing heel")


@dataclass(frozen=True, slots=True)
class PushConfig:
    """Push-recovery curves (copwalk.analysis.push): an impulse on ``point`` at phase s of a step on the
    cycle; survived when the walk then completes ``recovery_steps`` steps. The impulse's direction is
    (cos a, sin a) forward, a = ``angle`` (deg, upward positive); backward pushes use -x."""

    point: str = key("hip", unit="", choices=PUSH_POINTS, doc="where the impulse acts")
    phases: int = key(21, unit="1", check=at_least(1), doc="s samples in [0, 1] (ends excluded by margin)")
    margin: float = key(0.02, unit="1", check=lambda x: None if 0 <= x < 0.5 else
                        f"must satisfy 0 <= margin < 0.5, got {x:.6g}", doc="first and last s sampled: margin, 1 - margin")
    angle: float = key(0.0, unit="deg", check=lambda x: None if abs(x) < 90 else
                       f"{x:.6g} deg: |angle| must be < 90 (a forward or backward push)", doc="upward positive")
    max_impulse: float = key(60.0, unit="N s", check=above(0), doc="the bisection's upper bracket")
    tolerance: float = key(0.1, unit="N s", check=above(0), doc="the bisection's resolution")
    recovery_steps: int = key(8, unit="1", check=at_least(1), doc="steps to complete after the push")
    duration: float = key(0.0, unit="s", check=both(at_least(0), at_most(5.0, "a push, not a steady force")),
                          since="2026-12-24",
                          doc="0: an impulse; > 0: a constant force impulse / duration acting that long")


@dataclass(frozen=True, slots=True)
class MfptConfig:
    """The Markov chain over sdot at the start of a step (copwalk.analysis.mfpt)."""

    bins: int = key(1000, unit="1", check=lambda x: None if 10 <= x <= 20000 else
                    f"must be between 10 and 20000, got {x}", doc="sdot bins (500-2000)")
    sdot_min: float = key(0.0, unit="1/s", check=at_least(0, "0: automatic"), doc="grid range; 0: 0.4 x the cyclic sdot(0)")
    sdot_max: float = key(0.0, unit="1/s", check=at_least(0, "0: automatic"), doc="0: 1.8 x the cyclic sdot(0)")
    samples: int = key(16, unit="1", check=at_least(1), doc="terrain strata per bin")
    mc_steps: int = key(2000, unit="1", check=at_least(1),
                        doc="steps of each Monte Carlo walk (a walk that survives them is censored)")
    section: float = key(0.5, unit="1", check=within(0.05, 0.85, "before a touch-down can end the step"),
                         doc="the chain's Poincare section: this phase s of every step")
    model: str = key("full", unit="", choices=MFPT_MODELS, since="2026-12-24",
                     doc="the chain's one-step map: full-order simulations or the reduced model (needs "
                         "control.correction=bezier and control.blend <= mfpt.section)")


@dataclass(frozen=True, slots=True)
class AnalysisConfig:
    grid: int = key(unit="1", check=at_least(50), doc="s intervals of the zero-dynamics tables")
    phase_curves: int = key(unit="1", check=at_least(1), doc="phase-plane curves stored")
    map_samples: int = key(unit="1", check=at_least(2), doc="return-map samples across the basin")


# copwalk optimize: what is minimised (basin: its width in sdot_k(1) maximised; basin_ratio: basin_max / basin_min)
OBJECTIVES = ("torque", "basin", "basin_ratio", "slope", "gsn")
FREE_KEYS = ("path.q_end", "path.dq_end", "path.q_mid", "path.alpha", "path.bezier", "cop.start", "cop.end",
             "control.target", "path.toe_roll.start", "path.toe_roll.angle")
_POSITIVE, _BOUND = above(0), lambda x: None if x is None or x > 0 else f"{x}: a bound must be > 0"


@dataclass(frozen=True, slots=True)
class OptimizeConfig:
    """Gait design (``copwalk optimize``, docs/optimize.md)."""

    objective: str = key("torque", unit="", choices=OBJECTIVES,
                         doc="torque: J = (1/d) int |Gamma|^2 dt; basin: widest law-1 basin in sdot_k(1); basin_ratio: "
                             "largest basin_max/basin_min; slope: smallest |Delta|; gsn: smallest gait sensitivity norm")
    free: tuple[str, ...] = key(("path.q_end", "path.dq_end", "path.q_mid", "path.alpha"), unit="",
                                doc="decision variables: keys of FREE_KEYS, whole (path.q_end) or one item (path.q_end[2])")
    speed: float | None = key(None, unit="m/s", doc="required mean speed (null: the starting gait's own)")
    speed_tol: float = key(0.005, unit="m/s", check=_POSITIVE, doc="|mean speed - speed| allowed")
    clearance: float = key(0.05, unit="m", check=at_least(0),
                           doc="the swing foot stays above clearance sin(pi s) (paper Sect. 5.1)")
    torque_limit: float = key(150.0, unit="N m", check=_POSITIVE, doc="|Gamma_i| bound")
    rz_margin: float = key(20.0, unit="N", check=at_least(0), doc="R_z above this along the step")
    mu: float = key(0.7, unit="1", check=_POSITIVE, doc="friction: |R_x / R_z| <= mu along the step and at the impact")
    rho_max: float = key(0.95, unit="1", check=lambda x: _POSITIVE(x) or (None if x < 1 else
                         f"must be < 1 (a stable gait), got {x:.6g}"), doc="|Delta| bound of the cyclic gait")
    j_max: float | None = key(None, unit="N^2 m s", check=lambda x: None if x is None or x > 0 else
                              f"{x}: a bound on J must be > 0", doc="J bound when the objective is another one (null: none)")
    gsn_max: float | None = key(None, unit="1", check=_BOUND,
                                doc="bound on the reduced cycle's gait sensitivity norm (per m of CoP offset) "
                                    "when it is not the objective (null: none)")
    basin_width_min: float | None = key(None, unit="1/s", check=_BOUND,
                                        doc="law 1: bound from below on the basin's width in sdot_k(1) (null: none)")
    max_change: float = key(20.0, unit="deg", check=_POSITIVE,
                            doc="each free angle of q^d(1), q^d(1/2) stays within this of its start value")
    grid: int = key(200, unit="1", check=at_least(20),
                    doc="s intervals of the tables inside the optimisation (the result is re-analysed on analysis.grid)")
    max_iter: int = key(300, unit="1", check=at_least(0), doc="SLSQP iterations per start")
    starts: int = key(1, unit="1", check=at_least(1),
                      doc="the config's gait, then starts - 1 random perturbations of it")
    perturb: float = key(2.0, unit="deg", check=at_least(0),
                         doc="size of those perturbations (uniform in [-perturb, perturb] on every free angle)")
    seed: int = key(0, unit="1", check=at_least(0), doc="of the perturbations")
    degree: int | None = key(None, unit="1", since="2026-12-24",
                             doc="design a Bezier path of this degree (>= the start's), raised one degree at a "
                                 "time from the start's path, each optimum the next start (null: the path's own form)")


@dataclass(frozen=True, slots=True)
class Config:
    robot: RobotConfig = section(RobotConfig, doc="the robot's model (Sect. 2.1, 5.1)")
    path: PathConfig = section(PathConfig, doc="the reference path q^d(s) (Sect. 3)")
    cop: CopConfig = section(CopConfig, doc="the desired CoP l^d(s)")
    control: ControlConfig = section(ControlConfig, doc="the control law")
    plant_error: PlantErrorConfig = section(PlantErrorConfig, doc="the simulated robot's errors")
    sim: SimConfig = section(SimConfig, doc="full-order simulations")
    analysis: AnalysisConfig = section(AnalysisConfig, doc="resolution of the reduced analyses")
    optimize: OptimizeConfig = section(OptimizeConfig, since="2026-12-21", doc="gait design (copwalk optimize)")
    actuators: ActuatorConfig = section(ActuatorConfig, since="2026-12-21", doc="the plant's actuator limits")
    terrain: TerrainConfig = section(TerrainConfig, since="2026-12-21", doc="uneven ground")
    push: PushConfig = section(PushConfig, since="2026-12-21", doc="push-recovery curves")
    mfpt: MfptConfig = section(MfptConfig, since="2026-12-21", doc="the mean first-passage time")
    source: str = dataclasses.field(default="<dict>", compare=False)
    # the overrides applied, as (dotted key, "key=value"), so that a later check can name them
    overrides: tuple = dataclasses.field(default=(), compare=False, repr=False)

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
        """Plain nested dict in schema order (lists, floats, ints, str), without ``source``; the keys
        and sections added after 0.1 are left out at their default (copwalk/config/keys.py, the hash
        rule), so configs, result files and sweep files of earlier versions keep their hashes."""
        return canonical(self)


_SCHEMA = tree(Config)


def unit_of(dotted: str) -> str:
    """The unit of a dotted config key as the schema gives it (``cop.end`` -> ``m``, a relative model
    error -> ``1``, a name or a section -> ``""``); KeyError for a key the schema does not have."""
    return lookup(Config, dotted).unit


def related_keys(error_key: str, override_key: str) -> bool:
    """Whether one dotted key is the other or lies inside it (``path`` and ``path.q_end[0]``)."""
    a, b = error_key.replace(" ", ""), override_key.replace(" ", "")
    return any(x == y or x.startswith(y + ".") or x.startswith(y + "[") for x, y in ((a, b), (b, a)))
