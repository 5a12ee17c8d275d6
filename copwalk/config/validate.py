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
from collections.abc import Mapping

import numpy as np

from copwalk.config.access import (_FOOT_TOL, _checked, _describe, _fmt, _get, _integer, _Invalid, _is_real,
                                   _named, _number, _q, _real, _reals, _require, _section, _text, _unit)
from copwalk.config.keys import field_of, key_of
from copwalk.config.schema import (FOUR_POINT_KEYS, FREE_KEYS, JOINTS, PAPER_TORQUE_LIMIT, ActuatorConfig,
                                   AnalysisConfig, Config, ControlConfig, CopConfig, FootParams, LinkError, LinkParams,
                                   MfptConfig, OptimizeConfig, PathConfig, PlantErrorConfig, PushConfig, RobotConfig,
                                   SimConfig, TerrainConfig, ToeRollConfig)


# ---------------------------------------------------------------------------------------------------
# sections


def _build_link(raw, key: str) -> LinkParams:
    sec = _section(raw, key, LinkParams)
    length = _real(_get(sec, "length", key), f"{key}.length")
    mass = _real(_get(sec, "mass", key), f"{key}.mass")
    com = _real(_get(sec, "com", key), f"{key}.com")
    inertia = _real(_get(sec, "inertia", key), f"{key}.inertia")
    _require(length > 0, f"{key}.length", f"{_q(length, LinkParams, 'length')}: a link length must be > 0")
    _require(mass > 0, f"{key}.mass", f"{_q(mass, LinkParams, 'mass')}: a link mass must be > 0")
    _require(0 <= com <= length, f"{key}.com",
             f"{_q(com, LinkParams, 'com')}: the centre of mass must lie on the link, 0 <= com <= length "
             f"({_q(length, LinkParams, 'length')})")
    _require(inertia > 0, f"{key}.inertia", f"{_q(inertia, LinkParams, 'inertia')}: an inertia must be > 0")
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
    _require(height >= 0, f"{key}.height",
             f"{_q(height, FootParams, 'height')}: the ankle height h_p must be >= 0 (0: a point foot)")
    _require(heel >= 0, f"{key}.heel",
             f"{_q(heel, FootParams, 'heel')}: heel is the distance l_min behind the ankle (heel at x = -heel), "
             f"must be >= 0")
    _require(toe >= 0, f"{key}.toe", f"{_q(toe, FootParams, 'toe')}: toe is l_max in front of the ankle, must be >= 0")
    # heel = toe = 0 is a point foot (the paper's footless Rabbit, Sect. 5.1): the CoP interval [-heel, toe]
    # is the ankle alone, so law 1's l^d must be 0 there (checked by _on_foot)
    return FootParams(height, heel, toe)


def _build_robot(raw) -> RobotConfig:
    sec = _section(raw, "robot", RobotConfig)
    gravity = _real(_get(sec, "gravity", "robot"), "robot.gravity")
    rotor = _real(_get(sec, "rotor_inertia", "robot"), "robot.rotor_inertia")
    _require(gravity > 0, "robot.gravity", f"{_q(gravity, RobotConfig, 'gravity')}: gravity must be > 0")
    _require(rotor >= 0, "robot.rotor_inertia", f"must be >= 0, got {_q(rotor, RobotConfig, 'rotor_inertia')}")
    foot = _build_foot(_get(sec, "foot", "robot"), "robot.foot")
    links = {name: _build_link(_get(sec, name, "robot"), f"robot.{name}") for name in ("torso", "thigh", "shank")}
    return RobotConfig(gravity, rotor, foot, **links, joint_limits=_joint_limits(_get(sec, "joint_limits", "robot")))


def _joint_limits(v) -> tuple[tuple[float, float] | None, ...] | None:
    """null, or one [lo, hi] (deg) or null per joint q1..q5."""
    key = "robot.joint_limits"
    if v is None:
        return None
    if not isinstance(v, (list, tuple)) or len(v) != len(JOINTS):
        raise _Invalid(key, f"expected null or a list of {len(JOINTS)} items (one per joint {', '.join(JOINTS)}: "
                            f"[lo, hi] in deg, or null), got {_describe(v)}")
    out = []
    for i, pair in enumerate(v):
        item = f"{key}[{i}]"
        if pair is None:
            out.append(None)
            continue
        pair = _reals(pair, item, 2)
        problem = key_of(field_of(RobotConfig, "joint_limits")).check(pair)
        _require(problem is None, item, f"{JOINTS[i]}: {problem}")
        out.append(pair)
    return tuple(out)


def _toe_roll(v) -> ToeRollConfig | None:
    """null, or {start: s_r in (0, 1), angle: q_f^d(1) in (0, 90) deg}."""
    key = "path.toe_roll"
    if v is None:
        return None
    if not isinstance(v, Mapping):
        raise _Invalid(key, f"expected null or a mapping {{start: s_r, angle: deg}}, got {_describe(v)}")
    for k in v:
        _require(k in ("start", "angle"), f"{key}.{k}", "unknown key (known: start, angle)")
    for k in ("start", "angle"):
        _require(k in v, f"{key}.{k}", "missing key")
    start = _real(v["start"], f"{key}.start")
    angle = _real(v["angle"], f"{key}.angle")
    _require(0.0 < start < 1.0, f"{key}.start", f"{_fmt(start)}: s_r must be inside (0, 1)")
    _require(0.0 < angle < 90.0, f"{key}.angle", f"{_fmt(angle)}: the foot's end angle must be in (0, 90) deg")
    return ToeRollConfig(start=start, angle=angle)


def _build_path(raw) -> PathConfig:
    given = set(raw) if isinstance(raw, Mapping) else set()
    sec = _section(raw, "path", PathConfig)
    toe = _toe_roll(_get(sec, "toe_roll", "path"))
    if toe is not None:  # the path itself as without it, then its sub-phase
        return dataclasses.replace(_build_path({k: v for k, v in raw.items() if k != "toe_roll"}), toe_roll=toe)
    four = [k for k in FOUR_POINT_KEYS if _get(sec, k, "path") is not None]
    if _get(sec, "bezier", "path") is not None:
        _require(not four, "path", f"give either the four-point keys ({', '.join(FOUR_POINT_KEYS)}) or bezier, "
                                   f"not both (this config has bezier and {', '.join(four)})")
        return _build_bezier(sec)
    for k in ("complete", "tolerance"):
        _require(k not in given, f"path.{k}", "applies to a path.bezier only")
    for k in FOUR_POINT_KEYS:
        if sec[k] is None:
            raise _Invalid(f"path.{k}", "missing key (or give path.bezier instead of the four-point keys)")
    vecs = {name: _reals(sec[name], f"path.{name}", 5) for name in ("q_end", "dq_end", "q_mid")}
    alpha = _real(sec["alpha"], "path.alpha")
    _require(alpha > 0, "path.alpha", f"{_fmt(alpha)}: alpha of eq. (15) must be > 0")
    return PathConfig(alpha=alpha, **vecs)


def _build_bezier(sec: Mapping) -> PathConfig:
    rows = _get(sec, "bezier", "path")
    if not isinstance(rows, (list, tuple)) or len(rows) != 5:
        raise _Invalid("path.bezier", f"expected 5 rows (q1..q5) of control points, got {_describe(rows)}")
    ctrl = tuple(_reals(row, f"path.bezier[{i}]") for i, row in enumerate(rows))
    n = len(ctrl[0])
    _require(n >= 4, "path.bezier[0]", f"a Bezier path needs degree M >= 3 (M + 1 >= 4 control points), got {n}")
    for i, row in enumerate(ctrl):
        _require(len(row) == n, f"path.bezier[{i}]", f"{len(row)} control points where row 0 has {n}: "
                                                     "every joint has the same degree")
    complete = _get(sec, "complete", "path")
    if not isinstance(complete, (bool, np.bool_)):
        raise _Invalid("path.complete", f"expected true or false, got {_describe(complete)}")
    tol = _real(_get(sec, "tolerance", "path"), "path.tolerance")
    _require(tol > 0, "path.tolerance", f"must be > 0 deg, got {_fmt(tol)}")
    return PathConfig(bezier=ctrl, complete=bool(complete), tolerance=tol)


def _on_foot(x: float, key: str, foot: FootParams) -> None:
    _require(x >= -foot.heel - _FOOT_TOL, key,
             f"{_q(x, FootParams, 'heel')} is behind the heel ({_q(-foot.heel, FootParams, 'heel')})")
    _require(x <= foot.toe + _FOOT_TOL, key,
             f"{_q(x, FootParams, 'toe')} is beyond the toe ({_q(foot.toe, FootParams, 'toe')})")


def _increasing(xs: tuple[float, ...], key: str, what: str) -> None:
    for i in range(1, len(xs)):
        _require(xs[i] > xs[i - 1], f"{key}[{i}]",
                 f"{_fmt(xs[i])} is not greater than the previous {what} {_fmt(xs[i - 1])}: "
                 f"{key} must be strictly increasing")


def _build_cop(raw, foot: FootParams) -> CopConfig:
    sec = _section(raw, "cop", CopConfig)
    profile = _text(_get(sec, "profile", "cop"), "cop.profile")
    profiles = key_of(field_of(CopConfig, "profile")).choices
    if profile not in profiles:
        match = difflib.get_close_matches(profile, profiles, n=1, cutoff=0.6)
        hint = f"did you mean {match[0]!r}? " if match else ""
        raise _Invalid("cop.profile", f"unknown profile {profile!r} ({hint}expected one of {', '.join(profiles)})")
    start = _real(_get(sec, "start", "cop"), "cop.start")
    end = _real(_get(sec, "end", "cop"), "cop.end")
    lists = {name: _reals(_get(sec, name, "cop"), f"cop.{name}") for name in ("breakpoints", "values", "s", "l")}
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
        _require(target > 0, "control.target", f"{_q(target, ControlConfig, 'target')}: a target sdot_c must be > 0")
    nu = _real(_get(sec, "nu", "control"), "control.nu")
    _require(0 < nu < 1, "control.nu", f"{_fmt(nu)}: nu of eq. (19) must satisfy 0 < nu < 1")
    epsilon = _real(_get(sec, "epsilon", "control"), "control.epsilon")
    _require(epsilon > 0, "control.epsilon", f"{_q(epsilon, ControlConfig, 'epsilon')}: epsilon of eq. (18) must be > 0")
    return ControlConfig(law, kvs, target, nu, epsilon, correction=_named(sec, ControlConfig, "correction", "control"),
                         blend=_number(sec, ControlConfig, "blend", "control"))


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
    steps = _number(sec, SimConfig, "steps", "sim")
    speed = _number(sec, SimConfig, "speed_factor", "sim")
    offset = _reals(_get(sec, "joint_offset", "sim"), "sim.joint_offset", 5)
    verr = _reals(_get(sec, "velocity_error", "sim"), "sim.velocity_error", 5)
    tols = {name: _number(sec, SimConfig, name, "sim") for name in ("rtol", "atol", "max_time")}
    return SimConfig(steps, speed, offset, verr, **tols, restart=_named(sec, SimConfig, "restart", "sim"))


def _build_actuators(raw) -> ActuatorConfig:
    sec = _section(raw, "actuators", ActuatorConfig)
    key = "actuators.torque_limit"
    v = _get(sec, "torque_limit", "actuators")
    if v is None or (isinstance(v, str) and v.lower() == "none"):
        return ActuatorConfig(None)
    if isinstance(v, str):
        unit = _unit(ActuatorConfig, "torque_limit")
        _require(v == "paper", key,
                 f"expected a number ({unit}), 'paper' ({PAPER_TORQUE_LIMIT:g} {unit}) or null, got {v!r}")
        return ActuatorConfig(PAPER_TORQUE_LIMIT)
    return ActuatorConfig(_checked(ActuatorConfig, "torque_limit", _real(v, key), key))


def _build_terrain(raw) -> TerrainConfig:
    sec = _section(raw, "terrain", TerrainConfig)
    dist = _named(sec, TerrainConfig, "distribution", "terrain")
    sigma = _number(sec, TerrainConfig, "sigma", "terrain")
    heights = _reals(_get(sec, "heights", "terrain"), "terrain.heights")
    if dist == "table":
        _require(len(heights) >= 1, "terrain.heights", "the table distribution needs at least one height")
    seed = _number(sec, TerrainConfig, "seed", "terrain")
    slope = _number(sec, TerrainConfig, "slope", "terrain")
    friction = _number(sec, TerrainConfig, "friction", "terrain", _optional_real)
    edge = _number(sec, TerrainConfig, "edge", "terrain", _optional_real)
    return TerrainConfig(dist, sigma, heights, seed, slope, friction, edge)


def _build_push(raw) -> PushConfig:
    sec = _section(raw, "push", PushConfig)
    point = _named(sec, PushConfig, "point", "push")
    vals = {name: _number(sec, PushConfig, name, "push")
            for name in ("phases", "margin", "angle", "max_impulse", "tolerance", "recovery_steps", "duration")}
    _require(vals["tolerance"] < vals["max_impulse"], "push.tolerance", "must be smaller than push.max_impulse")
    return PushConfig(point, **vals)


def _build_mfpt(raw) -> MfptConfig:
    sec = _section(raw, "mfpt", MfptConfig)
    vals = {name: _number(sec, MfptConfig, name, "mfpt")
            for name in ("bins", "sdot_min", "sdot_max", "samples", "mc_steps", "section")}
    lo, hi = vals["sdot_min"], vals["sdot_max"]
    if lo > 0 and hi > 0:
        _require(hi > lo, "mfpt.sdot_max", f"{_q(hi, MfptConfig, 'sdot_max')} must exceed mfpt.sdot_min {_fmt(lo)}")
    return MfptConfig(**vals, model=_named(sec, MfptConfig, "model", "mfpt"))


def _build_analysis(raw) -> AnalysisConfig:
    sec = _section(raw, "analysis", AnalysisConfig)
    return AnalysisConfig(**{name: _number(sec, AnalysisConfig, name, "analysis")
                             for name in ("grid", "phase_curves", "map_samples")})


def _optional_real(v, key: str) -> float | None:
    return None if v is None else _real(v, key)


def _free_key(item, key: str) -> str:
    import re

    text = _text(item, key).strip()
    m = re.match(r"^([a-z_.]+)((?:\[\d+\])*)$", text)
    base = m.group(1) if m else text
    if base not in FREE_KEYS:
        match = difflib.get_close_matches(base, FREE_KEYS, n=1, cutoff=0.6)
        hint = f"did you mean {match[0]!r}? " if match else ""
        raise _Invalid(key, f"{text!r} is not a decision variable ({hint}expected one of {', '.join(FREE_KEYS)})")
    index = [int(j) for j in re.findall(r"\d+", m.group(2))] if m else []
    if base == "path.bezier":
        _require(len(index) <= 2 and (not index or index[0] < 5), key,
                 f"{text!r}: path.bezier, a row path.bezier[i] (i < 5) or a control point path.bezier[i][k]")
    elif index:
        _require(base in ("path.q_end", "path.dq_end", "path.q_mid") and len(index) == 1 and index[0] < 5, key,
                 f"{text!r}: only path.q_end, path.dq_end and path.q_mid have items, [0] to [4]")
    return text


def _build_optimize(raw) -> OptimizeConfig:
    sec = _section(raw, "optimize", OptimizeConfig)
    key = "optimize"
    objective = _named(sec, OptimizeConfig, "objective", key, "objective")
    free = _get(sec, "free", key)
    if not isinstance(free, (list, tuple)) or not free:
        raise _Invalid("optimize.free", f"expected a non-empty list of keys, got {_describe(free)}")
    free = tuple(_free_key(item, f"optimize.free[{i}]") for i, item in enumerate(free))
    for i, item in enumerate(free):
        _require(item not in free[:i], f"optimize.free[{i}]", f"{item!r} is listed twice")
    speed = _number(sec, OptimizeConfig, "speed", key, _optional_real)
    _require(speed is None or speed > 0, "optimize.speed",
             f"{speed} {_unit(OptimizeConfig, 'speed')}: a required speed must be > 0")
    vals = {name: _number(sec, OptimizeConfig, name, key, _optional_real)
            for name in ("j_max", "gsn_max", "basin_width_min")}
    for name in ("speed_tol", "clearance", "torque_limit", "rz_margin", "mu", "rho_max", "max_change", "perturb",
                 "grid", "max_iter", "starts", "seed"):
        vals[name] = _number(sec, OptimizeConfig, name, key)
    degree = _get(sec, "degree", key)
    if degree is not None:
        degree = _integer(degree, "optimize.degree")
        _require(3 <= degree <= 12, "optimize.degree", f"a Bezier degree from 3 to 12, got {degree}")
    return OptimizeConfig(objective=objective, free=free, speed=speed, degree=degree, **vals)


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
        optimize=_build_optimize(_get(top, "optimize", "")),
        actuators=_build_actuators(_get(top, "actuators", "")),
        terrain=_build_terrain(_get(top, "terrain", "")),
        push=_build_push(_get(top, "push", "")),
        mfpt=_build_mfpt(_get(top, "mfpt", "")),
        source=source,
        overrides=overrides,
    )
    return cfg
