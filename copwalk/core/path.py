"""Reference joint path q^d(s) (paper Sect. 3.1, 5.1): one polynomial in s per joint.

``coeffs`` is a (5, n) float64 array, ``coeffs[i, k]`` the coefficient of s**k of joint i.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def path_point(coeffs, s):
    """q^d(s), dq^d/ds, d2q^d/ds2 (each (5,)) by Horner's rule."""
    n_joints, n = coeffs.shape
    q = np.zeros(n_joints)
    dq = np.zeros(n_joints)
    ddq = np.zeros(n_joints)
    for i in range(n_joints):
        a = 0.0
        da = 0.0
        dda = 0.0
        for k in range(n - 1, -1, -1):
            dda = dda * s + 2.0 * da
            da = da * s + a
            a = a * s + coeffs[i, k]
        q[i] = a
        dq[i] = da
        ddq[i] = dda
    return q, dq, ddq
