"""A walking problem: one :class:`Problem` per configuration, built once and shared by every analysis.

>>> from copwalk import load_config
>>> from copwalk.problem import Problem
>>> problem = Problem.from_config(load_config())     # cached by the config's hash
>>> problem.pc, problem.pp                            # controller's model and plant (copwalk.core.biped.P_*)
>>> problem.reference.coeffs, problem.cop, problem.lp # path, packed CoP profile, packed law
>>> problem.zero_dynamics().step(1.9)                 # the reduced model on analysis.grid
>>> problem.initial_state()                           # where a full-order simulation starts

The Problem is the boundary between the configuration and the numerics: it packs every array the
kernels read (layouts in :mod:`copwalk.core`), asks the registries of control laws
(:mod:`copwalk.problem.laws`) and CoP profiles (:mod:`copwalk.problem.profiles`), and runs the physical
admissibility checks that need the robot's model (double support at q^d(1), the swing foot above the
ground, a valid impact), raising :class:`ProblemError`, a one-line :class:`copwalk.errors.ConfigError`.
The closed loop's fixed choices that are not configuration keys are the constants below.
"""

from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from copwalk.config import Config, config_hash
from copwalk.core import closed_loop as cl
from copwalk.core.biped import P_LMAX, P_LMIN
from copwalk.core.path import path_point
from copwalk.errors import ConfigError
from copwalk.outcomes import NoCycleError
from copwalk.problem.laws import ControlLaw, UnknownLaw, law_of
from copwalk.problem import phases
from copwalk.problem.model import pack_robot, value_dtype
from copwalk.problem.profiles import CopProfile, profile_of
from copwalk.problem.reduced import CycleSearch, ZeroDynamics, search_cycle, tabulate
from copwalk.problem.reference import PathError, ReferencePath, build_reference

# choices of the closed loop that are not configuration keys (docs/simulation.md)
DELTA = 1e-4  # rad: sign(x)|x|^a regularised as x (x^2 + DELTA^2)^((a-1)/2)
# a touch-down on the landing's level before this s was a scuff (issue 12's rule); 0: off, the sole's
# geometry against the ground ahead decides (copwalk.core.footing). Kept in the control vector so that a
# comparison with the old edges is one with_ctrl(K_SCUFF_S=0.9) away.
SCUFF_S = 0.0
MISSED_S = 1.2  # no impact by this s: guard missed
COP_TOL = 1e-6  # m: the CoP may exceed the foot by this much (law 2 puts it exactly on the edge)
SING_TOL = 1e-6  # |D| / (|N0 + l Nl| |q'|) of eq. (22) below which law 1 is singular
MAX_STEPS = 5_000_000  # integrator steps per run before giving up (NOT_FINITE)
CACHE_SIZE = 64  # problems kept by Problem.from_config


def edge_position(pc, step_length: float, edge: float | None) -> float:
    """Where the ground's height changes, ahead of the stance ankle (m): ``edge`` step lengths, or by
    default midway between the stance toe (l_max) and the nominal landing heel (step length - l_min),
    where both feet are on their footholds with the largest margin (for this robot 0.100 m each)."""
    if edge is not None:
        return edge * step_length
    return 0.5 * (float(np.real(pc[P_LMAX])) + step_length - float(np.real(pc[P_LMIN])))


class ProblemError(ConfigError):
    """A configuration that validates but is not a walking problem (``str``: one line naming the key)."""


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything the kernels need for one configuration, packed once."""

    config: Config
    pc: np.ndarray  # the controller's model (copwalk.core.biped.P_*)
    pp: np.ndarray  # the plant: the model with plant_error applied
    reference: ReferencePath
    cop: np.ndarray  # packed l^d(s) (copwalk.core.cop)
    profile: CopProfile
    law: ControlLaw
    ctrl: np.ndarray  # control vector (copwalk.core.closed_loop.K_*)

    # ---- building ------------------------------------------------------------------------------
    @classmethod
    def from_config(cls, cfg: Config) -> "Problem":
        """The problem of ``cfg``, from the cache when a config of the same hash was built before."""
        key = config_hash(cfg)
        hit = _CACHE.get(key)
        if hit is not None:
            _CACHE.move_to_end(key)
            return hit
        problem = cls.build(cfg)
        _CACHE[key] = problem
        if len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
        return problem

    @classmethod
    def build(cls, cfg: Config, check: bool = True) -> "Problem":
        """Pack ``cfg`` (uncached; a config with a complex value gives complex arrays)."""
        # one dtype for every array: complex128 when a value of the config is complex (complex-step
        # derivatives, copwalk.analysis.sensitivity), so that the kernels never mix the two
        dtype = value_dtype(cfg.robot, cfg.plant_error, cfg.path, cfg.cop, cfg.control)
        pc = phases.pack(pack_robot(cfg.robot).astype(dtype), cfg.path)  # P_TOE_*: the sub-phases' kernels' data
        pp = phases.pack(pack_robot(cfg.robot, cfg.plant_error).astype(dtype), cfg.path)
        profile = profile_of(cfg.cop)
        cop = profile.pack(cfg.cop).astype(dtype)
        try:
            reference = build_reference(pc, cfg.path, cop, check=check)
        except PathError as exc:
            err = cfg.error(exc.key, exc.problem)
            raise ProblemError(err.source, err.key, err.problem) from None
        try:
            law = law_of(cfg.control.law)
        except UnknownLaw as exc:
            err = cfg.error("control.law", str(exc))
            raise ProblemError(err.source, err.key, err.problem) from None
        nominal = bool(np.array_equal(pc, pp))
        ctrl = cl.control_vector(cfg.control.epsilon, cfg.control.nu, DELTA, float(np.real(reference.impact_height)),
                                 SCUFF_S, MISSED_S, COP_TOL, SING_TOL, nominal, MAX_STEPS,
                                 torque_limit=cfg.actuators.torque_limit, friction=cfg.terrain.friction,
                                 edge_x=edge_position(pc, float(np.real(reference.step_length)), cfg.terrain.edge),
                                 correction=1.0 if cfg.control.correction == "bezier" else 0.0,
                                 blend=cfg.control.blend)
        return cls(cfg, pc, pp, reference, cop, profile, law, ctrl)

    def sibling(self, law: int) -> "Problem":
        """The same problem under another control law."""
        if law == self.law.code:
            return self
        # every law reads a subset of the control keys, so the config stays valid
        cfg = dataclasses.replace(self.config, control=dataclasses.replace(self.config.control, law=law))
        if self.pc.dtype.kind == "c":  # complex-step runs are never cached
            return type(self).build(cfg, check=False)
        return type(self).from_config(cfg)

    def with_ctrl(self, **values) -> "Problem":
        """A copy with control-vector entries changed, e.g. ``with_ctrl(K_IMPACT_H=-0.05)``."""
        ctrl = self.ctrl.copy()
        for key, value in values.items():
            ctrl[getattr(cl, key)] = value
        return dataclasses.replace(self, ctrl=ctrl)

    # ---- the control law -----------------------------------------------------------------------
    @cached_property
    def _packed_law(self) -> tuple[np.ndarray, str, float]:
        return self.law.pack(self)

    @property
    def lp(self) -> np.ndarray:
        """Packed law parameters (copwalk.core.laws); raises NoCycleError for law 2's cyclic target
        when law 1 has no cycle."""
        return self._packed_law[0]

    @property
    def closed_loop_lp(self) -> np.ndarray:
        """:attr:`lp` for the full-order closed loop (every registered law brings its closed-loop hooks,
        copwalk.core.laws.LawKernels, so this is :attr:`lp`)."""
        if getattr(self.config.path, "toe_roll", None) is not None:  # the numba loop has no contact modes
            err = self.config.error("path.toe_roll", "the full-order plant does not take the toe-rotation sub-phase "
                                    "yet in this analysis: copwalk poincare (reduced and --full-order) and "
                                    "copwalk simulate run it (the contact-mode simulator; docs/toe-contact.md)")
            raise ProblemError(err.source, err.key, err.problem)
        return self.lp

    @property
    def target(self) -> str:
        """Law 2's target: 'cyclic', a constant, or 'none'."""
        return self._packed_law[1]

    @property
    def target_fit_error(self) -> float:
        """Largest relative error of law 2's smooth cyclic target at the law-1 cycle it fits."""
        return self._packed_law[2]

    # ---- the reduced model -----------------------------------------------------------------------
    @property
    def alpha(self) -> float:
        return float(np.real(self.reference.alpha))

    @property
    def restart(self) -> float:
        """The impact's restart rule for the kernels: 0 (RESTART_PROJECT, the documented projection of
        dq+ on q'(0)) or alpha (the paper's sdot+ = sdot-/alpha), from ``sim.restart``."""
        return self.alpha if self.config.sim.restart == "paper" else 0.0

    @property
    def joint_limits(self) -> np.ndarray:
        """(5, 2) float64, rad: the [lo, hi] of each joint q1..q5 from ``robot.joint_limits``, -inf and
        +inf for a joint without limits (all of them by default: the paper publishes none)."""
        out = np.tile([-np.inf, np.inf], (5, 1))
        for i, pair in enumerate(self.config.robot.joint_limits or ()):
            if pair is not None:
                out[i] = np.asarray(pair, dtype=np.float64) * (np.pi / 180.0)
        return out

    @property
    def nominal(self) -> bool:
        return bool(self.ctrl[cl.K_NOMINAL] == 1.0)

    def zero_dynamics(self, grid: int | None = None) -> ZeroDynamics:
        """The tabulated zero dynamics of this problem's law (default grid: analysis.grid)."""
        grid = int(grid or self.config.analysis.grid)
        cache = self.__dict__.setdefault("_tables", {})
        if grid not in cache:
            cache[grid] = tabulate(self.pc, self.reference, self.cop, self.lp, grid, self.target)
        return cache[grid]

    @cached_property
    def cycle(self) -> CycleSearch:
        """The reduced cycle (no basin) of this problem's law on analysis.grid."""
        return search_cycle(self.zero_dynamics(), basin=False)

    # ---- the full-order start ----------------------------------------------------------------------
    def state(self, q, dq, s: float = 0.0) -> np.ndarray:
        """A full state (q, dq, s, sdot) with sdot the least-squares projection of dq on q'(s)."""
        x = np.zeros(cl.N_X)
        x[cl.X_Q : cl.X_Q + 5] = q
        x[cl.X_DQ : cl.X_DQ + 5] = dq
        x[cl.X_S] = s
        _, d1, _ = path_point(self.reference.coeffs, float(s))
        x[cl.X_SD] = float(d1 @ np.asarray(dq, float) / (d1 @ d1))
        return x

    def initial_state(self) -> np.ndarray:
        """On the path at s = 0 with sdot(0) = sim.speed_factor x the reduced cycle's sdot(0), plus
        sim.joint_offset and sim.velocity_error. Raises NoCycleError without a reduced cycle."""
        fixed_point = self.cycle.fixed_point
        if not math.isfinite(fixed_point):
            raise NoCycleError(f"law {self.law.code}: the reduced return map has no fixed point, so the initial "
                               "sdot(0) = sim.speed_factor x cyclic sdot(0) is undefined")
        sim = self.config.sim
        sdot0 = sim.speed_factor * fixed_point / self.alpha
        q0, d1, _ = self.reference.point(0.0)
        x0 = np.zeros(cl.N_X)
        x0[cl.X_Q : cl.X_Q + 5] = q0 + np.radians(sim.joint_offset)
        x0[cl.X_DQ : cl.X_DQ + 5] = d1 * sdot0 + np.radians(sim.velocity_error)
        x0[cl.X_SD] = sdot0
        return x0


_CACHE: "OrderedDict[str, Problem]" = OrderedDict()
