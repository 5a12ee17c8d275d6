"""The biped's dynamic and impact models (paper Sect. 2) as a small Python API over the jitted core.

>>> from copwalk import load_config
>>> from copwalk.problem.model import Biped
>>> robot = Biped.from_config(load_config())
>>> robot.mass_matrix(q)            # M(q) of eq. (2)
>>> robot.impact(q, dq_minus)       # relabelled dq+ of eq. (12), impulse I_R2 of eq. (13)

The controller's model and the simulated plant are two parameter vectors built by :func:`pack_robot`
from the same config (the plant with ``plant_error`` applied), so model-error studies need no other
code path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from copwalk.core import biped as core
from copwalk.core import impact as core_impact

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import Config, PlantErrorConfig, RobotConfig

# link order of the core: stance shank, stance thigh, torso, swing thigh, swing shank
_LINK_KEYS = ("shank", "thigh", "torso", "thigh", "shank")


def pack_robot(robot: "RobotConfig", plant_error: "PlantErrorConfig | None" = None) -> np.ndarray:
    """Flat parameter vector of the core (offsets ``copwalk.core.biped.P_*``), float64, or complex128
    when a value of the sections is complex (complex-step derivatives).

    With ``plant_error``, each link's mass is scaled by (1 + mass error) and its inertia about the
    joint by (1 + inertia error): the simulated robot of Sect. 6.
    """
    p = np.zeros(core.P_SIZE, dtype=value_dtype(robot, plant_error))
    p[core.P_G] = robot.gravity
    p[core.P_HP] = robot.foot.height
    p[core.P_LMIN] = robot.foot.heel
    p[core.P_LMAX] = robot.foot.toe
    p[core.P_ROTOR] = robot.rotor_inertia
    for i, key in enumerate(_LINK_KEYS):
        link = getattr(robot, key)
        mass_scale = inertia_scale = 1.0
        if plant_error is not None:
            err = getattr(plant_error, key)
            mass_scale += err.mass
            inertia_scale += err.inertia
        p[core.P_LEN + i] = link.length
        p[core.P_LINK_MASS + i] = link.mass * mass_scale
        p[core.P_COM + i] = link.com
        p[core.P_INERTIA + i] = link.inertia * inertia_scale
    return core.derived_parameters(p)


def value_dtype(*sections) -> np.dtype:
    """complex128 if any number in the (nested) config sections is complex, else float64."""

    def has_complex(obj) -> bool:
        if isinstance(obj, complex):
            return True
        if isinstance(obj, tuple):
            return any(has_complex(v) for v in obj)
        if hasattr(obj, "__dataclass_fields__"):
            return any(has_complex(getattr(obj, f)) for f in obj.__dataclass_fields__)
        return False

    return np.dtype(np.complex128 if any(has_complex(s) for s in sections if s is not None) else np.float64)


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of the impact model (12)-(13) at one configuration."""

    q_plus: np.ndarray  # relabelled configuration E q
    dq_plus: np.ndarray  # relabelled velocity E Delta(q) dq-
    impulse: np.ndarray  # I_R2 on the new stance foot (x, z), N s
    old_stance_velocity: np.ndarray  # velocity of the leaving ankle just after impact, m/s


class Biped:
    """One robot: a parameter vector and the model of Sect. 2 evaluated on it."""

    def __init__(self, params: np.ndarray):
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        if self.params.shape != (core.P_SIZE,):
            raise ValueError(f"parameter vector must have {core.P_SIZE} entries")

    @classmethod
    def from_config(cls, config: "Config", plant: bool = False) -> "Biped":
        """The controller's nominal model, or with ``plant=True`` the simulated robot with errors."""
        return cls(pack_robot(config.robot, config.plant_error if plant else None))

    # -- shorthands for the parameter vector --
    @property
    def mass(self) -> float:
        return float(self.params[core.P_MASS])

    @property
    def gravity(self) -> float:
        return float(self.params[core.P_G])

    @property
    def foot(self) -> tuple[float, float, float]:
        """(h_p, l_min, l_max)."""
        p = self.params
        return float(p[core.P_HP]), float(p[core.P_LMIN]), float(p[core.P_LMAX])

    # -- model --
    @staticmethod
    def _vec(x) -> np.ndarray:
        return np.ascontiguousarray(x, dtype=np.float64)

    def mass_matrix(self, q) -> np.ndarray:
        """M(q) of eq. (2)."""
        return core.mass_matrix(self.params, self._vec(q))

    def bias(self, q, dq) -> np.ndarray:
        """h(q, dq) of eq. (2)."""
        return core.bias_forces(self.params, self._vec(q), self._vec(dq))

    def com(self, q) -> np.ndarray:
        """Centre of mass (x_g, z_g) of eq. (6) relative to the stance ankle."""
        return core.com_position(self.params, self._vec(q))

    def com_terms(self, q, dq):
        """(f, df/dq, dq^T d2f/dq2 dq) of eqs. (6) and (8)."""
        return core.com_terms(self.params, self._vec(q), self._vec(dq))

    def angular_momentum(self, q, dq) -> float:
        """sigma_A = N(q) dq of eq. (4), the angular momentum about the stance ankle (forward positive)."""
        return float(self.mass_matrix(q)[4] @ self._vec(dq))

    def cop_coefficients(self, q, dq):
        """(N0, Nl, h0, hl) of eq. (11)."""
        M, h, _, jac, quad = core.dynamics_terms(self.params, self._vec(q), self._vec(dq))
        return core.cop_coefficients(self.params, M, h, jac, quad)

    def forward_dynamics(self, q, dq, torque) -> np.ndarray:
        """ddq for the torques Gamma (eq. 2)."""
        return core.forward_dynamics(self.params, self._vec(q), self._vec(dq), self._vec(torque))

    def inverse_dynamics(self, q, dq, ddq) -> np.ndarray:
        """Gamma = M ddq + h (eq. 2)."""
        return self.mass_matrix(q) @ self._vec(ddq) + self.bias(q, dq)

    def ground_reaction(self, q, dq, ddq) -> np.ndarray:
        """R = (R_x, R_z) of eqs. (7)-(8)."""
        _, jac, quad = self.com_terms(q, dq)
        return core.ground_reaction(self.params, jac, quad, self._vec(ddq))

    def cop(self, q, dq, ddq) -> float:
        """Horizontal CoP position l given by the dynamics, eq. (11)."""
        return float(core.cop_position(self.params, self._vec(q), self._vec(dq), self._vec(ddq))[0])

    def joint_positions(self, q) -> np.ndarray:
        """(6, 2): stance ankle, stance knee, hip, head, swing knee, swing ankle."""
        return core.joint_positions(self.params, self._vec(q))

    def swing_foot_height(self, q) -> float:
        return float(core.swing_foot_height(self.params, self._vec(q)))

    def energy(self, q, dq) -> tuple[float, float]:
        """(kinetic, potential) energy in J."""
        k, u = core.mechanical_energy(self.params, self._vec(q), self._vec(dq))
        return float(k), float(u)

    def impact_matrix(self, q) -> np.ndarray:
        """Delta(q) of eq. (12) before relabelling."""
        return core_impact.impact_matrix(self.params, self._vec(q))

    def impact(self, q, dq_minus) -> ImpactResult:
        """Impact (12)-(13) followed by the leg exchange E."""
        q_plus, dq_plus, impulse, v_old = core_impact.impact_map(self.params, self._vec(q), self._vec(dq_minus))
        return ImpactResult(q_plus, dq_plus, impulse, v_old)

    @staticmethod
    def relabel(q) -> np.ndarray:
        """Leg exchange E."""
        return core_impact.relabel(np.ascontiguousarray(q, dtype=np.float64))
