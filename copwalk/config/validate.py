"""Validation of the raw, merged configuration mapping into the frozen :mod:`copwalk.config.schema`.

Every problem raises :class:`_Invalid` (dotted key, problem); :mod:`copwalk.config.loader` attaches
the source and the override that caused it. Only what a config can say about itself is checked here
(types, ranges, the CoP on the foot); what needs the robot's model (a double support at q^d(1), the
swing foot above the ground, a valid impact) is checked when the :class:`copwalk.problem.Problem` is
built.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import numbers
from collections.abc import Iterable, Mapping

import numpy as np

from copwalk.config.schema import (COP_PROFILES, FREE_KEYS, OBJECTIVES, PAPER_TORQUE_LIMIT, PUSH_POINTS, RESTART_RULES,
                                   TERRAIN_DISTRIBUTIONS, ActuatorConfig, AnalysisConfig, Config, ControlConfig,
                                   CopConfig, FootParams, LinkError, LinkParams, MfptConfig, OptimizeConfig, PathConfig,
                                   PlantErrorConfig, PushConfig, RobotConfig, SimConfig, TerrainConfig)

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
    _require(height >= 0, f"{key}.height", f"{_fmt(height)} m: the ankle height h_p must be >= 0 (0: a point foot)")
    _require(heel >= 0, f"{key}.heel",
             f"{_fmt(heel)} m: heel is the distance l_min behind the ankle (heel at x = -heel), must be >= 0")
    _require(toe >= 0, f"{key}.toe", f"{_fmt(toe)} m: toe is l_max in front of the ankle, must be >= 0")
    # heel = toe = 0 is a point foot (the paper's footless Rabbit, Sect. 5.1): the CoP interval [-heel, toe]
    # is the ankle alone, so law 1's l^d must be 0 there (checked by _on_foot)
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
    # a registered code (copwalk.problem.laws): checked where the law is looked up, Problem.build
    _require(law >= 1, "control.law", f"{law} is not a control law: expected a registered law's code, 1 or more")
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
    restart = _choice(_get(sec, "restart", "sim", "projection"), "sim.restart", RESTART_RULES)
    return SimConfig(steps, speed, offset, verr, **tols, restart=restart)


def _choice(v, key: str, choices: tuple[str, ...]) -> str:
    v = _text(v, key)
    if v not in choices:
        match = difflib.get_close_matches(v, choices, n=1, cutoff=0.6)
        hint = f"did you mean {match[0]!r}? " if match else ""
        raise _Invalid(key, f"unknown value {v!r} ({hint}expected one of {', '.join(choices)})")
    return v


def _build_actuators(raw) -> ActuatorConfig:
    sec = _section(raw, "actuators", ActuatorConfig)
    key = "actuators.torque_limit"
    v = _get(sec, "torque_limit", "actuators", None)
    if v is None or (isinstance(v, str) and v.lower() == "none"):
        return ActuatorConfig(None)
    if isinstance(v, str):
        _require(v == "paper", key, f"expected a number (N m), 'paper' ({PAPER_TORQUE_LIMIT:g} N m) or null, got {v!r}")
        return ActuatorConfig(PAPER_TORQUE_LIMIT)
    x = _real(v, key)
    _require(x > 0, key, f"{_fmt(x)} N m: a torque limit must be > 0 (null for none)")
    return ActuatorConfig(x)


def _build_terrain(raw) -> TerrainConfig:
    sec = _section(raw, "terrain", TerrainConfig)
    dist = _choice(_get(sec, "distribution", "terrain", "flat"), "terrain.distribution", TERRAIN_DISTRIBUTIONS)
    sigma = _real(_get(sec, "sigma", "terrain", 0.0), "terrain.sigma")
    _require(sigma >= 0, "terrain.sigma", f"{_fmt(sigma)} m: sigma must be >= 0")
    _require(sigma <= 0.2, "terrain.sigma", f"{_fmt(sigma)} m: more than 0.2 m is not walking ground for this robot")
    heights = _reals(_get(sec, "heights", "terrain", ()), "terrain.heights")
    if dist == "table":
        _require(len(heights) >= 1, "terrain.heights", "the table distribution needs at least one height")
    seed = _integer(_get(sec, "seed", "terrain", 0), "terrain.seed")
    _require(seed >= 0, "terrain.seed", f"must be >= 0, got {seed}")
    slope = _real(_get(sec, "slope", "terrain", 0.0), "terrain.slope")
    _require(abs(slope) < 20, "terrain.slope", f"{_fmt(slope)} deg: |slope| must be < 20 deg")
    return TerrainConfig(dist, sigma, heights, seed, slope)


def _build_push(raw) -> PushConfig:
    sec = _section(raw, "push", PushConfig)
    d = PushConfig()
    point = _choice(_get(sec, "point", "push", d.point), "push.point", PUSH_POINTS)
    phases = _integer(_get(sec, "phases", "push", d.phases), "push.phases")
    _require(phases >= 1, "push.phases", f"must be >= 1, got {phases}")
    margin = _real(_get(sec, "margin", "push", d.margin), "push.margin")
    _require(0 <= margin < 0.5, "push.margin", f"must satisfy 0 <= margin < 0.5, got {_fmt(margin)}")
    angle = _real(_get(sec, "angle", "push", d.angle), "push.angle")
    _require(abs(angle) < 90, "push.angle", f"{_fmt(angle)} deg: |angle| must be < 90 (a forward or backward push)")
    vals = {}
    for name in ("max_impulse", "tolerance"):
        x = _real(_get(sec, name, "push", getattr(d, name)), f"push.{name}")
        _require(x > 0, f"push.{name}", f"must be > 0, got {_fmt(x)} N s")
        vals[name] = x
    _require(vals["tolerance"] < vals["max_impulse"], "push.tolerance", "must be smaller than push.max_impulse")
    rec = _integer(_get(sec, "recovery_steps", "push", d.recovery_steps), "push.recovery_steps")
    _require(rec >= 1, "push.recovery_steps", f"must be >= 1, got {rec}")
    return PushConfig(point, phases, margin, angle, vals["max_impulse"], vals["tolerance"], rec)


def _build_mfpt(raw) -> MfptConfig:
    sec = _section(raw, "mfpt", MfptConfig)
    d = MfptConfig()
    bins = _integer(_get(sec, "bins", "mfpt", d.bins), "mfpt.bins")
    _require(10 <= bins <= 20000, "mfpt.bins", f"must be between 10 and 20000, got {bins}")
    lo = _real(_get(sec, "sdot_min", "mfpt", d.sdot_min), "mfpt.sdot_min")
    hi = _real(_get(sec, "sdot_max", "mfpt", d.sdot_max), "mfpt.sdot_max")
    _require(lo >= 0, "mfpt.sdot_min", f"must be >= 0 (0: automatic), got {_fmt(lo)}")
    _require(hi >= 0, "mfpt.sdot_max", f"must be >= 0 (0: automatic), got {_fmt(hi)}")
    if lo > 0 and hi > 0:
        _require(hi > lo, "mfpt.sdot_max", f"{_fmt(hi)} 1/s must exceed mfpt.sdot_min {_fmt(lo)}")
    samples = _integer(_get(sec, "samples", "mfpt", d.samples), "mfpt.samples")
    _require(samples >= 1, "mfpt.samples", f"must be >= 1, got {samples}")
    mc = _integer(_get(sec, "mc_steps", "mfpt", d.mc_steps), "mfpt.mc_steps")
    _require(mc >= 1, "mfpt.mc_steps", f"must be >= 1, got {mc}")
    section = _real(_get(sec, "section", "mfpt", d.section), "mfpt.section")
    _require(0.05 <= section <= 0.85, "mfpt.section", f"must lie in [0.05, 0.85] (before a touch-down can end the "
             f"step), got {_fmt(section)}")
    return MfptConfig(bins, lo, hi, samples, mc, section)


def _build_analysis(raw) -> AnalysisConfig:
    sec = _section(raw, "analysis", AnalysisConfig)
    out = {}
    for name, least in (("grid", 50), ("phase_curves", 1), ("map_samples", 2)):
        n = _integer(_get(sec, name, "analysis"), f"analysis.{name}")
        _require(n >= least, f"analysis.{name}", f"must be >= {least}, got {n}")
        out[name] = n
    return AnalysisConfig(**out)


def _optional_real(v, key: str) -> float | None:
    return None if v is None else _real(v, key)


def _free_key(item, key: str) -> str:
    import re

    text = _text(item, key).strip()
    m = re.match(r"^([a-z_.]+)(?:\[(\d+)\])?$", text)
    base = m.group(1) if m else text
    if base not in FREE_KEYS:
        match = difflib.get_close_matches(base, FREE_KEYS, n=1, cutoff=0.6)
        hint = f"did you mean {match[0]!r}? " if match else ""
        raise _Invalid(key, f"{text!r} is not a decision variable ({hint}expected one of {', '.join(FREE_KEYS)})")
    if m and m.group(2) is not None:
        _require(base in ("path.q_end", "path.dq_end", "path.q_mid") and int(m.group(2)) < 5, key,
                 f"{text!r}: only path.q_end, path.dq_end and path.q_mid have items, [0] to [4]")
    return text


def _build_optimize(raw) -> OptimizeConfig:
    sec = _section(raw, "optimize", OptimizeConfig)
    key = "optimize"
    objective = _text(_get(sec, "objective", key), "optimize.objective")
    _require(objective in OBJECTIVES, "optimize.objective",
             f"unknown objective {objective!r} (expected one of {', '.join(OBJECTIVES)})")
    free = _get(sec, "free", key)
    if not isinstance(free, (list, tuple)) or not free:
        raise _Invalid("optimize.free", f"expected a non-empty list of keys, got {_describe(free)}")
    free = tuple(_free_key(item, f"optimize.free[{i}]") for i, item in enumerate(free))
    for i, item in enumerate(free):
        _require(item not in free[:i], f"optimize.free[{i}]", f"{item!r} is listed twice")
    speed = _optional_real(_get(sec, "speed", key), "optimize.speed")
    _require(speed is None or speed > 0, "optimize.speed", f"{speed} m/s: a required speed must be > 0")
    j_max = _optional_real(_get(sec, "j_max", key), "optimize.j_max")
    _require(j_max is None or j_max > 0, "optimize.j_max", f"{j_max}: a bound on J must be > 0")
    bounds = {}
    for name in ("gsn_max", "basin_width_min"):
        x = _optional_real(_get(sec, name, key), f"optimize.{name}")
        _require(x is None or x > 0, f"optimize.{name}", f"{x}: a bound must be > 0")
        bounds[name] = x
    vals = {}
    for name in ("speed_tol", "clearance", "torque_limit", "rz_margin", "mu", "rho_max", "max_change", "perturb"):
        x = _real(_get(sec, name, key), f"optimize.{name}")
        positive = name in ("speed_tol", "torque_limit", "mu", "rho_max", "max_change")
        _require(x > 0 if positive else x >= 0, f"optimize.{name}", f"must be {'> 0' if positive else '>= 0'}, got {_fmt(x)}")
        vals[name] = x
    _require(vals["rho_max"] < 1, "optimize.rho_max", f"must be < 1 (a stable gait), got {_fmt(vals['rho_max'])}")
    ints = {}
    for name, least in (("grid", 20), ("max_iter", 0), ("starts", 1), ("seed", 0)):
        n = _integer(_get(sec, name, key), f"optimize.{name}")
        _require(n >= least, f"optimize.{name}", f"must be >= {least}, got {n}")
        ints[name] = n
    return OptimizeConfig(objective=objective, free=free, speed=speed, j_max=j_max, **bounds, **vals, **ints)


def _optimize_or_default(top: Mapping) -> OptimizeConfig:
    """The optimize section; a mapping without one (a Config.to_dict() at the default) gets the default."""
    if "optimize" not in top:
        from copwalk.config.loader import default_optimize

        return default_optimize()
    return _build_optimize(top["optimize"])


def build(raw: Mapping, source: str, overrides: tuple = ()) -> Config:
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
        optimize=_optimize_or_default(top),
        actuators=_build_actuators(_get(top, "actuators", "", None)),
        terrain=_build_terrain(_get(top, "terrain", "", None)),
        push=_build_push(_get(top, "push", "", None)),
        mfpt=_build_mfpt(_get(top, "mfpt", "", None)),
        source=source,
        overrides=overrides,
    )
    return cfg
