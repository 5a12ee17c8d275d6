"""Pushes and rough ground in the toe roll's contact-mode simulator (copwalk.analysis.toe_contact).

**An impulse** I on the hip or the torso at a phase s (``push.duration`` 0) is a velocity jump with the
ground holding what the contact holds:

* the foot flat (the ``flat`` and ``late`` modes): the flat foot's jump of the numba loop
  (:func:`copwalk.core.resets.apply_push`; outside the friction cone: slipped). Where the flat contact
  cannot take the impulse (its I_Rz <= 0, or its impulsive CoP beyond the toe) the foot may turn
  about its toe instead: the jump of the pivoting robot below at q_f = 0 is the contact's answer if it
  lifts the heel (dq_f+ > 0) with the toe pressed (I_Rz > 0; slipped outside the cone); else the flat
  loop's label (took_off if the flat I_Rz <= 0, else cop_outside; behind the heel always cop_outside:
  no rotation about the heel);
* the foot on its toe (``pivot``): the 6-DoF jump M_6 dQ+ - M_6 dQ- = J_p(Q)^T I with the toe held,
  its impulsive reaction I_R = m J_G dQ+ - m J_G dQ- - I: took_off if I_Rz <= 0, slipped outside the
  cone |I_Rx| <= mu I_Rz.

**A finite push** (duration d > 0) is the force I/d on the same point for d seconds, the controller
unaware of it, in every mode: the flat loop's (``K_PUSH_*``, copwalk.core.push_force), the pivoting
loop's (copwalk.core.toe_loop: J_p(Q)^T F in the 6-DoF dynamics, the toe's reaction less F) and the
``late`` mode's flat plant (here).

**Rough ground**: the landing on a foothold h above the stance sole is the swing sole's contact guard
of the flat loop (copwalk.core.footing.contact_guard, the step's edge ``terrain.edge``) on the swing
sole's height above the stance foothold, whatever the stance foot's angle; in the pivoting modes the
sole's ends are measured from where the stance ankle stood with the foot flat (the ankle has moved
r_A(q_f) - r_A(0) about the toe). The impact is the toe roll's landing (copwalk.core.toe_impact), its
impulse checked as the flat loop's (I_z > 0, the cone).
"""

from __future__ import annotations

import math

import numpy as np

from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.core.biped import (P_HP, P_LEN, P_LMAX, P_LMIN, P_MASS, P_TOE_ANGLE, P_TOE_START, com_terms,
                                cop_from_foot_balance, cop_position, forward_dynamics, ground_reaction, link_angles)
from copwalk.core.cop import RIGHT
from copwalk.core.push_force import generalised_force, pivot_generalised_force
from copwalk.core.resets import apply_push
from copwalk.core.toe import FA_D1, FA_Q, FA_SIZE, foot_angle_into
from copwalk.core.toe_model import ankle_from_toe_into, toe_dynamics_terms
from copwalk.outcomes import Outcome

# the simulator's labels that are not an Outcome's: the old toe held down at the landing is a landing
# the ground cannot give (the old stance foot would have to be pulled down)
_LABEL_CODE = {"toe_stays": Outcome.IMPOSSIBLE_IMPACT}


def outcome_code(label: str) -> int:
    """The Outcome code of a label of copwalk.analysis.toe_contact (``toe_stays``: impossible_impact)."""
    return int(_LABEL_CODE.get(label) or Outcome.from_label(label))


def to_q(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q, dQ) of copwalk.core.toe_model from the pivoting state (N_XT): the ankle from the foot's normal."""
    Q = np.concatenate([[x[tl.X_QF]], x[cl.X_Q:cl.X_Q + 5]])
    dQ = np.concatenate([[x[tl.X_DQF]], x[cl.X_DQ:cl.X_DQ + 5]])
    Q[5] -= Q[0]
    dQ[5] -= dQ[0]
    return Q, dQ


def pivot_impulse(pp: np.ndarray, x: np.ndarray, ix: float, iz: float, point: int, mu: float):
    """(label or None, the state after it) of the impulse (ix, iz) N s on the pivoting robot (N_XT)."""
    if ix == 0.0 and iz == 0.0:  # no push: nothing to take (as copwalk.core.resets.apply_push)
        return None, x.copy()
    Q, dQ = to_q(x)
    M, _, _, jac, _ = toe_dynamics_terms(pp, Q, dQ)
    jump = np.linalg.solve(M, pivot_generalised_force(pp, Q, point, ix, iz))
    irx, irz = pp[P_MASS] * (jac @ jump) - np.array([ix, iz])
    y = x.copy()
    y[tl.X_DQF] += jump[0]
    y[cl.X_DQ:cl.X_DQ + 5] += jump[1:]
    y[cl.X_DQ + 4] += jump[0]  # back to the shank's absolute rate
    if not irz > 0.0:
        return "took_off", y
    if abs(irx) > mu * irz:
        return "slipped", y
    return None, y


def flat_impulse(pp: np.ndarray, x: np.ndarray, ix: float, iz: float, point: int, mu: float):
    """(label or None, the state after it: N_X, or N_XT if the impulse turned the foot) of the impulse on
    the flat-footed robot (N_X)."""
    y = np.array(x[:cl.N_X], dtype=np.float64)
    ok, irz, l_imp = apply_push(pp, y, ix, iz, point, 0, 0)
    if ok:
        return ("slipped" if abs(l_imp) > mu * pp[P_HP] else None), y
    flat_label = "took_off" if not irz > 0.0 else "cop_outside"
    if irz > 0.0 and l_imp < -pp[P_LMIN]:  # behind the heel: no rotation about the heel here
        return flat_label, y
    # the flat contact cannot take it: the foot turns about its toe if the pivoting robot's jump, the
    # toe held, lifts the heel with the toe pressed
    label, z = pivot_impulse(pp, np.concatenate([x[:cl.N_X], [0.0, 0.0]]), ix, iz, point, mu)
    if label != "took_off" and z[tl.X_DQF] > 0.0:
        return label, z
    return flat_label, y


def late_dynamics(pp: np.ndarray, x: np.ndarray, torque: np.ndarray, ctrl: np.ndarray):
    """(ddq, l, R_z) of the flat plant under ``torque``, with a finite push's force (ctrl's K_PUSH_*)."""
    q, dq = x[:5].copy(), x[5:10].copy()
    fx, fz = ctrl[cl.K_PUSH_FX], ctrl[cl.K_PUSH_FZ]
    if fx == 0.0 and fz == 0.0:
        ddq = forward_dynamics(pp, q, dq, torque)
        l, rz = cop_position(pp, q, dq, ddq)
        return ddq, l, rz
    ddq = forward_dynamics(pp, q, dq, torque + generalised_force(pp, q, int(ctrl[cl.K_PUSH_POINT]), fx, fz))
    _, jac, quad = com_terms(pp, q, dq)
    R = ground_reaction(pp, jac, quad, ddq) - np.array([fx, fz])
    return ddq, cop_from_foot_balance(pp, torque[4], R), R[1]


def sole_ends(pc: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """(heel, toe) x of the swing sole from where the stance ankle stands with its foot flat (the
    closed loop's A_SOLE_HEEL, A_SOLE_TOE; with the foot at q_f the ankle has moved about the toe)."""
    b = link_angles(np.array(x[cl.X_Q:cl.X_Q + 5], dtype=np.float64))
    L = pc[P_LEN:P_LEN + 5]
    xa = L[0] * math.sin(b[0]) + L[1] * math.sin(b[1]) + L[3] * math.sin(b[3]) + L[4] * math.sin(b[4])
    if len(x) > tl.X_QF and x[tl.X_QF] != 0.0:
        ank = np.empty(6)
        ankle_from_toe_into(pc, x[tl.X_QF], ank, 0)
        xa += ank[0] + pc[P_LMAX]
    return xa - pc[P_LMIN], xa + pc[P_LMAX]


def on_path(problem, sdot: float, s: float) -> np.ndarray:
    """The state on the path at phase s with sdot: N_X with the foot flat, N_XT (q_f^d, its rate) in
    the rotation sub-phase (s > s_r)."""
    q0, d1, _ = problem.reference.point(s)
    x = np.zeros(cl.N_X)
    x[cl.X_Q:cl.X_Q + 5] = q0
    x[cl.X_DQ:cl.X_DQ + 5] = d1 * sdot
    x[cl.X_S] = s
    x[cl.X_SD] = sdot
    fa = np.empty(FA_SIZE)
    foot_angle_into(problem.pc[P_TOE_START], problem.pc[P_TOE_ANGLE], s, RIGHT, fa, 0)
    if fa[FA_Q] > 0.0:
        return np.concatenate([x, [fa[FA_Q], fa[FA_D1] * sdot]])
    return x
