"""A control law defined only here, law 3: sddot = K_3 (sdot_ref - sdot) with the CoP free, K_3 read
from control.kvs and sdot_ref from a constant control.target (existing keys, so the config is
untouched). Its whole definition is this file (the zero dynamics' row hooks and the closed loop's); tests/test_laws_contract.py runs the conformance suite
on it with laws 1 and 2 (docs/architecture.md, "A control law").

Its reduced step is exact in one line: with zeta = sdot^2 / 2, d zeta / ds = sddot and
d sddot / d zeta = -K_3 / sdot, so d zeta(1) / d zeta(0) = exp(-K_3 int ds / sdot) = exp(-K_3 T), and
at a fixed point of the map sdot_k(1) -> sdot_{k+1}(1) (with sdot(0) = sdot(1) / alpha) the slope is
exp(-K_3 T) / alpha^2.
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np
from numba import njit

from copwalk.core.laws import LF_READS_SPEED, LP_KVS, LP_SEG, MODE_FREE, LawKernels
from copwalk.problem.laws import ControlLaw, Shown, header, register

LAW_SERVO = 3


@njit(error_model="numpy")
def servo_row(R, r, zeta, sd, lp, law, l_min, l_max, mode, held):
    """sddot = K_3 (sdot_ref - sdot): no denominator, one branch."""
    return lp[LP_KVS] * (lp[LP_SEG] - sd), True, MODE_FREE, 1.0


@njit(error_model="numpy")
def servo_dsdd(R, r, zeta, lp, law, m):
    """d sddot / d zeta = -K_3 / sdot."""
    return -lp[LP_KVS] / np.sqrt(2.0 * zeta)


@njit(error_model="numpy")
def servo_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
    """The closed loop's sddot at the state: the same servo on the actual sdot."""
    return lp[LP_KVS] * (lp[LP_SEG] - sd), True, MODE_FREE, 1.0


@njit(error_model="numpy")
def servo_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
    """d sddot / d(q, dq, s, sdot): -K_3 on sdot, nothing else."""
    for k in range(11):
        w[gs + k] = 0.0
    w[gs + 11] = -lp[LP_KVS]
    return True


KERNELS = LawKernels(LF_READS_SPEED, servo_row, servo_dsdd, servo_sddot, servo_gradient)


def pack(problem):
    control = problem.config.control
    if isinstance(control.target, str):
        raise ValueError("law 3 needs a constant control.target (its sdot_ref)")
    lp = header(LAW_SERVO, control.kvs, 0, KERNELS.flags) + [control.target]
    return np.array(lp, dtype=problem.pc.dtype), f"{float(np.real(control.target)):g}", 0.0


# the CoP is free: on this cycle it ranges over [-0.24, 0.52] m (poincare's cop_min, cop_max), so the
# full-order runs need a sole that long, else they end at cop_outside (physics, not the contract)
EXAMPLE = ("control.kvs=2", "control.target=4", "robot.foot.heel=0.3", "robot.foot.toe=0.6")
LAW = ControlLaw(LAW_SERVO, "speed servo", "tests/law3.py", ("kvs", "target"), pack, KERNELS,
                 shown=(Shown("kvs", "K_3", r"$K_3$"),), example=EXAMPLE)


@contextmanager
def registered():
    """Law 3 registered for the duration (other tests keep treating code 3 as unknown)."""
    from copwalk.core import laws as core_laws
    from copwalk.core import zd_laws
    from copwalk.problem.laws import LAWS

    register(LAW)
    try:
        yield LAW
    finally:
        LAWS.pop(LAW_SERVO, None)
        core_laws.KERNELS.pop(LAW_SERVO, None)
        core_laws.COMPILED.pop(core_laws.STEP_KEYS.pop(LAW_SERVO, None), None)
        for phased in (False, True):
            zd_laws._ENTRIES.pop((LAW_SERVO, phased), None)
