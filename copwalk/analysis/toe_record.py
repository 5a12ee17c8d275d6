"""The time series of a toe-roll run (copwalk.analysis.toe_contact.simulate_toe with ``record=True``).

Each run of one mode gives the integrator's accepted points; at each the plant's quantities are
evaluated again from the mode's own closed loop (the run is not changed by it):

* ``flat`` (flat plant, flat law): copwalk.core.closed_loop's torques, reaction and CoP (eq. 9);
* ``late`` (flat plant, pivot law): the pivot law's torques on the flat plant, its reaction
  (copwalk.core.biped.ground_reaction) and CoP (eq. 11);
* ``pivot``: copwalk.core.toe_loop's torques and toe reaction, and the CoP from the moment balance of
  the massless foot in its own frame, turned by q_f (eq. 9 with R in the sole's axes). The ground acts
  at the toe only, so that balance puts it at l_max: the foot row of the 6-DoF dynamics, not a
  definition (tests/storage/test_toe_simulate_file.py checks it to 1e-12).

A mode switch gives two rows at the same t (the end of one run, the start of the next: the pivot
state appends q_f = dq_f = 0), an impact two rows (before, with the old step number, and after,
relabelled, with the new one), as the flat simulator's series do. The foot angle is q_f in rad (0 with
the foot flat), q5 the stance shank's absolute angle (the path's), the CoP l along the sole from the
stance ankle's foot normal, in m.
"""

from __future__ import annotations

import numpy as np

from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.core.biped import P_HP, com_terms, cop_from_foot_balance, forward_dynamics, ground_reaction
from copwalk.core.laws import MODE_NATURAL

MODES = ("flat", "late", "pivot")  # the run's mode per sample (its code: the index)
CONTACTS = ("flat", "pivot")  # the plant's contact per sample: a late sample is flat
SERIES = ("t", "q", "dq", "qf", "dqf", "s", "ds", "torque", "cop", "reaction", "mode", "contact", "step")


def foot_balance_cop(p, ankle_torque: float, rx: float, rz: float, qf: float) -> float:
    """l along the sole from the ankle's foot normal, of the massless stance foot turned by q_f (heel
    up): the flat balance (9) with the reaction in the sole's axes."""
    c, s = np.cos(qf), np.sin(qf)
    along, normal = c * rx - s * rz, s * rx + c * rz
    return -(ankle_torque + p[P_HP] * along) / normal


def _sample(problem, ctrl, mode: str, x: np.ndarray):
    """(torque (5), CoP, R_x, R_z) of the plant at state x in ``mode``."""
    pc, pp, coeffs = problem.pc, problem.pp, problem.reference.coeffs
    if mode == "flat":
        aux = cl.closed_loop(x[:cl.N_X].copy(), pc, pp, coeffs, problem.cop, problem.lp, ctrl, MODE_NATURAL)[1]
        return aux[cl.A_TQ:cl.A_TQ + 5].copy(), aux[cl.A_COP], aux[cl.A_RX], aux[cl.A_RZ]
    y = np.zeros(tl.N_XT)
    y[:len(x)] = x
    aux = tl.pivot_closed_loop(y, pc, pp, coeffs, ctrl)[1]
    torque = aux[cl.A_TQ:cl.A_TQ + 5].copy()
    if mode == "pivot":
        return torque, foot_balance_cop(pp, torque[4], aux[cl.A_RX], aux[cl.A_RZ], y[tl.X_QF]), aux[cl.A_RX], aux[cl.A_RZ]
    q, dq = y[:5].copy(), y[5:10].copy()
    _, jac, quad = com_terms(pp, q, dq)
    rx, rz = ground_reaction(pp, jac, quad, forward_dynamics(pp, q, dq, torque))
    return torque, cop_from_foot_balance(pp, torque[4], np.array([rx, rz])), rx, rz


def series(problem, ctrl, segments) -> dict:
    """The time series (SERIES, one row per recorded point) of ``segments``: [(mode, step, t, y)]."""
    rows = {k: [] for k in SERIES}
    for mode, step, ts, ys in segments:
        for j, tt in enumerate(ts):
            x = ys[:, j]
            qf, dqf = (x[tl.X_QF], x[tl.X_DQF]) if len(x) == tl.N_XT else (0.0, 0.0)
            torque, cop, rx, rz = _sample(problem, ctrl, mode, x)
            rows["t"].append(tt)
            rows["q"].append(x[:5])
            rows["dq"].append(x[5:10])
            rows["qf"].append(qf)
            rows["dqf"].append(dqf)
            rows["s"].append(x[cl.X_S])
            rows["ds"].append(x[cl.X_SD])
            rows["torque"].append(torque)
            rows["cop"].append(cop)
            rows["reaction"].append((rx, rz))
            rows["mode"].append(MODES.index(mode))
            rows["contact"].append(1 if mode == "pivot" else 0)
            rows["step"].append(step)
    out = {}
    for k, v in rows.items():
        shape = {"q": (0, 5), "dq": (0, 5), "torque": (0, 5), "reaction": (0, 2)}.get(k, (0,))
        kind = np.int64 if k == "step" else np.uint8 if k in ("mode", "contact") else np.float64
        out[k] = np.asarray(v, dtype=kind).reshape(-1, *shape[1:]) if v else np.zeros(shape, dtype=kind)
    return out
