"""The desired CoP l^d(s): one evaluator for every registered CoP profile.

A profile is packed (by :mod:`copwalk.problem.profiles`) into one flat array:

    cop[CP_MODE]   0: piecewise linear through the knots (clamped outside [s_0, s_{n-1}]);
                   1: piecewise constant, the knots being the interior breakpoints
    cop[CP_N]      n, the number of knots
    cop[CP_S:CP_S + n]            the knots, increasing
    cop[CP_S + n:CP_S + n + nv]   the values, nv = n (mode 0) or n + 1 (mode 1), m

Stored as floats (``int(cop[CP_N].real)`` recovers n) so that the array can be complex in
complex-step runs. At a breakpoint of mode 1 the value right of it applies; ``side = 1`` asks for
the limit from the left instead (the end point of an RK4 interval that stops there).
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel

CP_MODE = 0
CP_N = 1
CP_S = 2

MODE_LINEAR = 0
MODE_CONSTANT = 1
# cop_at's side as runtime values (a constant argument would get a literal type and its own compile)
RIGHT = np.int64(0)  # the right limit at a jump
LEFT = np.int64(1)  # the left limit


@kernel
def cop_at(cop, s, side):
    """(l^d(s), dl^d/ds) of the packed profile ``cop``; ``side``: 0 right limit, 1 left limit."""
    mode = int(cop[CP_MODE].real)
    n = int(cop[CP_N].real)
    vo = CP_S + n
    sr = s.real
    if mode == MODE_CONSTANT:
        idx = 0
        if side == 0:
            while idx < n and cop[CP_S + idx].real <= sr:
                idx += 1
        else:
            while idx < n and cop[CP_S + idx].real < sr:
                idx += 1
        return cop[vo + idx], 0.0 * cop[vo]
    if sr <= cop[CP_S].real:
        return cop[vo], 0.0 * cop[vo]
    if sr >= cop[CP_S + n - 1].real:
        return cop[vo + n - 1], 0.0 * cop[vo]
    i = 0
    while cop[CP_S + i + 1].real < sr:
        i += 1
    slope = (cop[vo + i + 1] - cop[vo + i]) / (cop[CP_S + i + 1] - cop[CP_S + i])
    return cop[vo + i] + (s - cop[CP_S + i]) * slope, slope


@kernel
def cop_values(cop, s_values, side, out):
    """l^d at each s of ``s_values`` into ``out`` (the vectorised evaluator of the Python layer)."""
    for i in range(s_values.shape[0]):
        out[i] = cop_at(cop, s_values[i], side)[0]


def cop_breaks(cop: np.ndarray) -> np.ndarray:
    """Interior s where l^d or its slope jumps (the zero-dynamics grid puts interval ends there)."""
    n = int(np.real(cop[CP_N]))
    knots = np.real(cop[CP_S : CP_S + n])
    return knots[(knots > 0.0) & (knots < 1.0)]
