"""The gait-design problem: decision variables, objective and constraints, with exact gradients.

Decision variables (``optimize.free``): items of q^d(1), dq^d(1)/ds and q^d(1/2) (deg), alpha, the
linear CoP profile's ends (m) and law 2's constant target (1/s). Law 1's cycle is the closed form on
the zero-dynamics table, law 2's the closed form of its free branch (copwalk.optimize.gait.law2_step)
with its CoP kept COP_MARGIN inside the foot. q^d(0) = E q^d(1) and eq. (15),
dq^d(0)/ds = alpha E Delta(q^d(1)) dq^d(1)/ds, hold by construction: the path is rebuilt from these
by :func:`copwalk.problem.reference.path_coefficients`. The solver sees x = (value - start) / scale.

Every constraint is written g(x) >= 0 (the double support at s = 1 is the one equality) and scaled to
order one; each group is checked at every point of the table on ``optimize.grid`` intervals (the
clearance on 199 interior points of s). Gradients are complex-step derivatives of the whole
evaluation (:mod:`copwalk.optimize.gait` is dtype-generic): one complex evaluation per free variable,
no finite differences anywhere.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from copwalk.config.schema import JOINT_NAMES
from copwalk.core.laws import LF_COP_ON_FOOT
from copwalk.optimize.gait import CLOSED_FORMS, ZETA_FLOOR, Evaluator, Gait, _sdot, gait_sensitivity, walked_cycle
from copwalk.problem.laws import law_of
from copwalk.problem.paths import PathError

H = 1e-30  # complex step
DS_TOL = 1e-4  # m: |swing foot height at q^d(1)| allowed (double support closed at s = 1)
CLEARANCE_SAFETY = 1e-4  # m added to the sinusoid's peak on the optimiser's points, so that it holds between them
COP_MARGIN = 2e-3  # m: law 2's CoP stays this far inside the foot, so that its free branch is the motion
LAW2_ALPHA_MIN = 1.01  # law 2's closed-form cycle needs alpha > 1 (sdot rises towards its target)
SCALES = {"path.q_end": 5.0, "path.dq_end": 20.0, "path.q_mid": 5.0, "path.alpha": 0.05, "path.bezier": 5.0,
          "cop.start": 0.02, "cop.end": 0.02, "control.target": 0.5, "path.toe_roll.start": 0.05,
          "path.toe_roll.angle": 1.0}
TOE_KEYS = ("path.toe_roll.start", "path.toe_roll.angle")  # fields of the path.toe_roll section
TOE_BOUNDS = {"start": (0.05, 0.95), "angle": (0.1, 20.0)}  # s_r inside the step; q_f^d(1) heel up, deg
FOUR_POINT_FREE = ("path.q_end", "path.dq_end", "path.q_mid", "path.alpha")
_ITEM = re.compile(r"^([a-z_.]+)(?:\[(\d+)\])?$")
# constraint groups in the order of the stacked vector
GROUPS = ("double_support", "speed", "torque", "rz", "friction", "zeta", "cop", "clearance", "impact", "cyclic",
          "joint_limits", "alpha", "j_max", "gsn_max", "basin_width")
JOINT_SCALE = np.radians(5.0)  # the joint_limits group in units of 5 deg
LAW1_ONLY = ("basin", "basin_ratio")  # objectives on law 1's basin (law 2's has no closed form here)


@dataclass(frozen=True)
class Variable:
    key: str  # "path.q_end[2]", "path.alpha"
    section: str
    name: str
    index: int | None
    scale: float
    point: int | None = None  # path.bezier[index][point]: the control point of row ``index``
    field: str | None = None  # path.toe_roll.<field>

    def get(self, cfg):
        v = getattr(getattr(cfg, self.section), self.name)
        if self.field is not None:
            return getattr(v, self.field)
        v = v[self.index] if self.index is not None else v
        return v[self.point] if self.point is not None else v


def _bezier_variables(cfg, item: str, index: list[int]) -> list[Variable]:
    """path.bezier (every row), path.bezier[i] (one row) or path.bezier[i][k]: control points c_1..c_M.
    c_0 = E c_M under path.complete, and only c_1's component along E Delta q'(1) counts (alpha), so c_0
    is never a variable and a complete path's c_1 stays free for alpha alone."""
    path = cfg.path
    if path.kind != "bezier":
        raise ValueError(f"optimize.free: {item} needs a path.bezier path (this one is the four-point form; "
                         "optimize.degree converts it)")
    M = len(path.bezier[0]) - 1
    rows = [index[0]] if index else range(5)
    points = [index[1]] if len(index) == 2 else range(1, M + 1)
    out = []
    for i in rows:
        for k in points:
            if k == 0 and path.complete:
                raise ValueError(f"optimize.free: {item}: c_0 = E c_M under path.complete (not a variable)")
            if k > M:
                raise ValueError(f"optimize.free: {item}: the path has control points 0 to {M}")
            out.append(Variable(f"path.bezier[{i}][{k}]", "path", "bezier", i, SCALES["path.bezier"], k))
    return out


def variables(cfg) -> list[Variable]:
    """The decision variables of ``cfg.optimize.free`` (whole vectors expanded into items)."""
    out: list[Variable] = []
    law2 = law_of(cfg.control.law).has(LF_COP_ON_FOOT)  # law 2: the CoP free on the foot, its target
    for item in cfg.optimize.free:
        if item.startswith("path.bezier"):
            out += [v for v in _bezier_variables(cfg, item, [int(j) for j in re.findall(r"\d+", item)])
                    if v.key not in [u.key for u in out]]
            continue
        if cfg.path.kind == "bezier" and item.split("[")[0] in FOUR_POINT_FREE:
            raise ValueError(f"optimize.free: {item} is a four-point key and this path is path.bezier: free "
                             "path.bezier (or rows path.bezier[i], points path.bezier[i][k])")
        if item in TOE_KEYS:
            if getattr(cfg.path, "toe_roll", None) is None:
                raise ValueError(f"optimize.free: {item} needs a path.toe_roll section (the foot is flat all step)")
            if item not in [u.key for u in out]:
                out.append(Variable(item, "path", "toe_roll", None, SCALES[item], field=item.split(".")[-1]))
            continue
        m = _ITEM.match(item)
        base, index = m.group(1), m.group(2)
        section, name = base.split(".")
        if section == "cop" and law2:
            raise ValueError(f"optimize.free: {item} has no effect under law 2 (the CoP is monitored, not tracked)")
        if section == "cop" and cfg.cop.profile != "linear":
            raise ValueError(f"optimize.free: {item} needs cop.profile linear (got {cfg.cop.profile})")
        if base == "control.target":
            if not law2 or isinstance(cfg.control.target, str):
                raise ValueError("optimize.free: control.target is free only under law 2 with a constant target")
        value = getattr(getattr(cfg, section), name)
        indices = [int(index)] if index is not None else (range(len(value)) if isinstance(value, tuple) else [None])
        for i in indices:
            key = f"{base}[{i}]" if i is not None else base
            if key not in [v.key for v in out]:
                out.append(Variable(key, section, name, i, SCALES[base]))
    return out


def with_values(cfg, variables_: list[Variable], values) -> "object":
    """``cfg`` with the variables set to ``values`` (no validation: complex values are meant)."""
    sections: dict[str, dict] = {}
    for var, v in zip(variables_, values):
        fields = sections.setdefault(var.section, {})
        if var.field is not None:  # path.toe_roll.<field>
            fields[var.name] = dataclasses.replace(fields.get(var.name, getattr(getattr(cfg, var.section), var.name)),
                                                   **{var.field: v})
        elif var.point is not None:  # path.bezier[i][k]
            rows = [list(r) for r in fields.get(var.name, getattr(getattr(cfg, var.section), var.name))]
            rows[var.index][var.point] = v
            fields[var.name] = tuple(tuple(r) for r in rows)
        elif var.index is None:
            fields[var.name] = v
        else:
            current = list(fields.get(var.name, getattr(getattr(cfg, var.section), var.name)))
            current[var.index] = v
            fields[var.name] = tuple(current)
    return dataclasses.replace(cfg, **{sec: dataclasses.replace(getattr(cfg, sec), **f) for sec, f in sections.items()})


def _plain(v):
    return float(v.real) if isinstance(v, complex) else float(v)


def _cached(store: dict, limit: int, x, compute) -> dict:
    """compute(x), memoised by the bytes of x in ``store`` (emptied past ``limit`` entries): SLSQP asks
    for the objective and the constraints, and their gradients, at the same x separately."""
    x = np.asarray(x, float)
    key = x.tobytes()
    hit = store.get(key)
    if hit is None:
        if len(store) > limit:
            store.clear()
        hit = store[key] = compute(x)
    return hit


def _width(g: Gait):
    """Law 1's basin width in sdot_k(1): the zeta(0) bounds' square roots times alpha. The upper bound
    (take-off) is negative at some infeasible trial points (no zeta(0) walks): its root is continued
    below ZETA_CONTINUE as the no-cycle case's sdot is (optimize.gait._sdot: finite, smooth, exact at
    every feasible point, whose upper bound exceeds zeta_c(0) >= ZETA_FLOOR). The lower bound is >= 0
    by construction."""
    lo, hi = g.zeta_bounds
    return g.alpha * (_sdot(hi) - np.sqrt(2.0 * lo))


# what the solver's objective is, for each optimize.objective (Design.terms; the convergence figure)
OBJECTIVE_SCALED = {
    "torque": "J / J at the start (the optimiser's closed form)",
    "slope": r"$\Delta^2$ (unscaled)",
    "gsn": "GSN / GSN of the start",
    "basin": "-(basin width) / max(1, width of the start)",
    "basin_ratio": "-ln(basin max / basin min) / max(0.1, that of the start)",
}


def joint_limits(cfg) -> list[tuple[int, str, float]]:
    """The bounds of robot.joint_limits (per joint q1..q5, [lo, hi] deg or None; None: none), as
    (joint index, "lower" | "upper", value in rad), finite ones only. Read with getattr: the key is
    the config's (copwalk.config.schema), the optimiser only uses it."""
    limits = getattr(cfg.robot, "joint_limits", None)
    out = []
    for i, pair in enumerate(limits or ()):
        if pair is None:
            continue
        for side, v in zip(("lower", "upper"), pair):
            if v is not None and math.isfinite(float(v)):
                out.append((i, side, math.radians(float(v))))
    return out


def joint_limit_label(bound) -> str:
    i, side, v = bound
    return f"joint limit q{i + 1} ({JOINT_NAMES[i]}) {'>=' if side == 'lower' else '<='} {math.degrees(v):g} deg"


def check_design(cfg) -> None:
    """Raise ValueError (one line) if ``cfg`` cannot be designed: law 2 with a non-constant target or a
    basin objective, or a free variable it lacks."""
    law, opt = cfg.control.law, cfg.optimize
    if law not in CLOSED_FORMS:
        raise ValueError(f"control.law: the optimiser covers laws 1 and 2, got {law}")
    if law_of(law).has(LF_COP_ON_FOOT):  # law 2
        if isinstance(cfg.control.target, str):
            raise ValueError(f"control.target: the optimiser's law 2 needs a constant target sdot_c (1/s), got "
                             f"{cfg.control.target!r}")
        if opt.objective in LAW1_ONLY or opt.basin_width_min is not None:
            raise ValueError(f"optimize.objective: {opt.objective if opt.objective in LAW1_ONLY else 'basin_width_min'} "
                             "is law 1's basin; under law 2 use torque or slope")
        if opt.objective == "gsn" or opt.gsn_max is not None:
            raise ValueError("optimize.objective: the reduced GSN is law 1's (law 2 re-plans its CoP at every "
                             "instant, so a CoP offset never reaches s; docs/optimize.md); under law 2 use torque or slope")
    variables(cfg)


class Design:
    """Objective and constraints of ``cfg.optimize`` around the start ``cfg``, in scaled variables."""

    def __init__(self, cfg, speed: float | None = None, j_scale: float | None = None):
        check_design(cfg)
        self.cfg = cfg
        self.opt = cfg.optimize
        self.vars = variables(cfg)
        self.x0_values = np.array([float(v.get(cfg)) for v in self.vars])
        self.scales = np.array([v.scale for v in self.vars])
        self.evaluator = Evaluator(cfg, self.opt.grid)
        g0 = self.evaluator.gait(cfg)
        self.start = g0
        self.mg = float(self.evaluator.p[1] * self.evaluator.p[0])
        if speed is None and self.opt.speed is None:  # the speed the starting gait walks at
            walked = walked_cycle(cfg, g0, self.opt.grid)
            if walked is None:
                raise ValueError("the starting gait walks no cycle (its CoP leaves the foot and the saturated "
                                 "motion has none) to take the mean speed from: give --speed or optimize.speed")
            speed = _plain(walked.speed)
        self.speed = float(speed if speed is not None else self.opt.speed)
        self.j_scale = float(j_scale if j_scale is not None else _plain(g0.J))
        self.gsn_scale = max(float(np.real(gait_sensitivity(g0)["gsn"])), 1e-6) if self.opt.objective == "gsn" else 1.0
        b = g0.basin
        self.width_scale = max(float(np.real(b[1] - b[0])), 1.0) if all(map(math.isfinite, np.real(b))) else 1.0
        self.ratio_scale = max(float(np.log(np.real(b[1] / b[0]))), 0.1) if all(map(math.isfinite, np.real(b))) else 1.0
        self._values: dict[bytes, dict] = {}
        self._grads: dict[bytes, dict] = {}
        self.joint_bounds = joint_limits(cfg)
        self.alpha_min = alpha_min = LAW2_ALPHA_MIN if law_of(cfg.control.law).has(LF_COP_ON_FOOT) else 0.5
        self.bezier = cfg.path.kind == "bezier"  # alpha follows from c_1 (paths.complete_bezier): a constraint
        foot = cfg.robot.foot
        self.foot = (foot.heel, foot.toe)
        box = self.opt.max_change
        self.bounds = [((-foot.heel - v0) / s, (foot.toe - v0) / s) if v.section == "cop" else
                       ((alpha_min - v0) / s, (4.0 - v0) / s) if v.name == "alpha" else
                       ((0.1 - v0) / s, None) if v.name == "target" else
                       tuple((b - v0) / s for b in TOE_BOUNDS[v.field]) if v.field is not None else
                       (-box / s, box / s) if v.name in ("q_end", "q_mid", "bezier") else (None, None)
                       for v, v0, s in zip(self.vars, self.x0_values, self.scales)]

    # ---- values -------------------------------------------------------------------------------
    def values(self, x) -> np.ndarray:
        return self.x0_values + self.scales * np.asarray(x)

    def config(self, x):
        """The config of x (real floats)."""
        return with_values(self.cfg, self.vars, [float(v) for v in self.values(x)])

    def gait(self, x) -> Gait:
        return self.evaluator.gait(self.config(x))

    def _raw(self, values) -> tuple:
        """(objective, constraint groups) of the config with these values. A trial point whose path cannot
        be built (a Bezier c_1 turned against the impact direction: alpha <= 0, copwalk.problem.paths) is
        infeasible by every group, at a worse objective than the start's: SLSQP's line search steps back
        instead of the run ending in an exception."""
        try:
            g = self.evaluator.gait(with_values(self.cfg, self.vars, list(values)))
        except PathError:
            f0, groups0 = self._start_terms
            zero = 0.0 * np.asarray(values)[0]  # the values' dtype (complex under the complex step)
            return abs(f0) + 1.0 + zero, {k: -np.ones_like(np.real(v)) + zero for k, v in groups0.items()}
        return self.terms(g)

    @cached_property
    def _start_terms(self) -> tuple:
        f, groups = self.terms(self.start)
        return float(np.real(f)), groups

    def terms(self, g: Gait, safe: bool = True) -> tuple:
        """(objective, constraint groups) of a gait. ``safe``: with the optimiser's margins, which make its
        constraints on the table's points hold between them (CLEARANCE_SAFETY, COP_MARGIN); without them
        the groups are the constraints themselves (the re-check on a finer grid)."""
        safety = CLEARANCE_SAFETY if safe else 0.0
        cop_margin = COP_MARGIN if safe else 0.0
        opt = self.opt
        tau2 = opt.torque_limit ** 2
        mg = self.mg
        sinus = (opt.clearance + safety) * np.sin(np.pi * g.clearance_s)
        ix, iz = g.impulse[0], g.impulse[1]
        inorm = np.sqrt(ix * ix + iz * iz)  # |I| (analytic, so that the complex step differentiates it)
        groups = {
            "double_support": np.array([DS_TOL - g.impact_height, DS_TOL + g.impact_height]) / DS_TOL,
            "speed": np.array([opt.speed_tol - (g.speed - self.speed), opt.speed_tol + (g.speed - self.speed)])
            / opt.speed_tol,
            "torque": ((tau2 - g.torque * g.torque) / tau2).ravel(),
            "rz": (g.rz - opt.rz_margin) / mg,
            "friction": (opt.mu ** 2 * g.rz * g.rz - g.rx * g.rx) / mg ** 2,
            "zeta": g.zeta - ZETA_FLOOR,
            "clearance": (g.swing_height - sinus) / max(opt.clearance, 0.01),
            "impact": np.array([iz / inorm, (opt.mu ** 2 * iz * iz - ix * ix) / inorm ** 2, g.old_foot_vz]),
            "cyclic": np.array([opt.rho_max ** 2 - g.slope * g.slope]),
        }
        if self.joint_bounds:  # q^d(s) within robot.joint_limits at s = 0, the clearance points and s = 1
            groups["joint_limits"] = np.concatenate([(g.joints[:, i] - v if side == "lower" else v - g.joints[:, i])
                                                     for i, side, v in self.joint_bounds]) / JOINT_SCALE
        if self.bezier:
            groups["alpha"] = np.array([(g.alpha - self.alpha_min) / SCALES["path.alpha"]])
        if law_of(g.law).has(LF_COP_ON_FOOT):  # the CoP law 2 asks for, inside the foot: then its free branch is the motion
            heel, toe = self.foot
            groups["cop"] = np.concatenate([g.cop + heel - cop_margin, toe - cop_margin - g.cop]) / 0.01
        if opt.j_max is not None and opt.objective != "torque":
            groups["j_max"] = np.array([(opt.j_max - g.J) / opt.j_max])
        gsn = gait_sensitivity(g)["gsn"] if opt.objective == "gsn" or opt.gsn_max is not None else None
        if opt.gsn_max is not None and opt.objective != "gsn":
            groups["gsn_max"] = np.array([(opt.gsn_max - gsn) / opt.gsn_max])
        width = _width(g) if opt.objective == "basin" or opt.basin_width_min is not None else None
        if opt.basin_width_min is not None and opt.objective != "basin":
            groups["basin_width"] = np.array([(width - opt.basin_width_min) / opt.basin_width_min])
        if opt.objective == "torque":
            f = g.J / self.j_scale
        elif opt.objective == "slope":
            f = g.slope * g.slope
        elif opt.objective == "gsn":
            f = gsn / self.gsn_scale
        elif opt.objective == "basin":  # maximise its width in sdot_k(1) (the zeta bounds' square roots times alpha)
            f = -width / self.width_scale
        else:  # basin_ratio: maximise ln(basin_max / basin_min), which alpha does not scale
            lo, hi = g.zeta_bounds
            f = -0.5 * np.log(hi / lo) / self.ratio_scale
        return f, groups

    def evaluate(self, x) -> dict:
        """Values at x (cached): f, c (inequalities >= 0) and the groups."""
        return _cached(self._values, 16, x, self._evaluate)

    def _evaluate(self, x) -> dict:
        f, groups = self._raw(self.values(x))
        return {"f": float(np.real(f)), "c": np.concatenate([np.real(groups[k]) for k in GROUPS if k in groups]),
                "groups": {k: np.real(v) for k, v in groups.items()}}

    def gradient(self, x) -> dict:
        """Exact gradients at x (cached): df and dc, one complex-step evaluation per variable."""
        return _cached(self._grads, 4, x, self._gradient)

    def _gradient(self, x) -> dict:
        values = self.values(x)
        n = len(values)
        df = np.zeros(n)
        dc = None
        for j in range(n):
            v = values.astype(complex)
            v[j] += 1j * H
            fj, gj = self._raw(v)
            df[j] = np.imag(fj) / H * self.scales[j]
            col = np.concatenate([np.imag(gj[k]) for k in GROUPS if k in gj]) / H * self.scales[j]
            if dc is None:
                dc = np.zeros((len(col), n))
            dc[:, j] = col
        return {"df": df, "dc": dc}

    def violations(self, x) -> dict:
        """The largest violation of each constraint group at x (0 when met), in the group's scaled units."""
        ev = self.evaluate(x)
        out = {k: float(max(0.0, -np.min(v))) for k, v in ev["groups"].items()}
        return out
