"""Reference joint path q^d(s) (paper Sect. 3.1, 5.1): one polynomial in s per joint.

``coeffs`` is a (5, n) array, ``coeffs[i, k]`` the coefficient of s**k of joint i. One kernel,
:func:`path_into`, evaluates q^d and its first three s-derivatives by Horner's rule into a flat
buffer (layout ``PT_*``); :func:`path_point` is its allocating wrapper.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel

PT_Q = 0  # q^d(s) (5)
PT_D1 = 5  # dq^d/ds (5)
PT_D2 = 10  # d2q^d/ds2 (5)
PT_D3 = 15  # d3q^d/ds3 (5), for the Jacobian of the closed loop with respect to s
PT_SIZE = 20


@kernel
def path_into(coeffs, s, w, o):
    """q^d(s), q', q'', q''' into ``w[o:o + PT_SIZE]`` (q and q' adjacent, as a state (q, dq) at sdot = 1)."""
    n_joints, n = coeffs.shape
    for i in range(n_joints):
        a = coeffs[i, n - 1] * 0.0
        da = a
        dda = a
        ddda = a
        for k in range(n - 1, -1, -1):
            ddda = ddda * s + 3.0 * dda
            dda = dda * s + 2.0 * da
            da = da * s + a
            a = a * s + coeffs[i, k]
        w[o + PT_Q + i] = a
        w[o + PT_D1 + i] = da
        w[o + PT_D2 + i] = dda
        w[o + PT_D3 + i] = ddda


@kernel
def path_point(coeffs, s):
    """q^d(s), dq^d/ds, d2q^d/ds2 (each (5,))."""
    w = np.empty(PT_SIZE, dtype=coeffs.dtype)
    path_into(coeffs, s, w, 0)
    return w[PT_Q : PT_Q + 5].copy(), w[PT_D1 : PT_D1 + 5].copy(), w[PT_D2 : PT_D2 + 5].copy()
