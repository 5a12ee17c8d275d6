"""The post-impact correction of the reference (Westervelt et al., Feedback Control of Dynamic Bipedal
Robot Locomotion, Sect. 6.6; Morris and Grizzle, IEEE TAC 2009): hybrid invariance on uneven ground.

On uneven ground the post-impact state (q+, dq+) is off the path q^d, and the finite-time controller
answers it with a transient. With ``control.correction: bezier`` the controller's reference of a step
that starts at s = 0 is q^d(s) + q_c(s), in sigma = s / s_c (s_c = ``control.blend``)

    q_c(s) = sum_{k=0..4} b_k B_k^4(sigma) for s < s_c, 0 after,
    b_0 = e_0 = q+ - q^d(0),  b_1 = e_0 + (s_c / 4) e_1,  e_1 = dq+ / sdot+ - q^d'(0),  b_2 = b_3 = b_4 = 0,

so the corrected path passes through q+ with the velocity dq+ at s = 0 (the tracking error and its
rate start at zero) and q_c vanishes with two derivatives at s_c (the field is continuous there; its
s-derivative, through q_c''', is not). sdot+ is the restart rule's (``sim.restart``). On the cycle on
flat ground e_0 = e_1 = 0 (the path is impact invariant, eq. 15) and nothing changes.

The coefficients are functions of the state at the step's start only, so the Poincare section stays
the post-impact state: a step's correction is set by :func:`copwalk.core.correction_tangents.start`
from its initial state (after every impact, and at a run's start on the section, s = 0; a run started
mid-step has none). Their tangents ride as constant states of the variational system
(:mod:`copwalk.core.correction_tangents`).

Layout (``C_*``), a block of the control vector at ``copwalk.core.closed_loop.K_CORR``: on (1) / off (0),
s_c, then b[i, k] (joint i, Bernstein coefficient k) at C_B + 5 i + k.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel

C_ON = 0  # 1: the Bezier correction (control.correction: bezier), 0: none
C_BLEND = 1  # s_c
C_B = 2  # b[i, k] at C_B + N_BERN * i + k
N_BERN = 5  # degree 4: b_0 .. b_4
N_B = 5 * N_BERN  # coefficients per step (and per tangent column)
N_CORR = C_B + N_B
N_DER = 4  # q_c and its s-derivatives to the third (the closed loop's Jacobian in s reads q''')

BINOM = np.array([[1.0, 0.0, 0.0, 0.0, 0.0],
                  [1.0, 1.0, 0.0, 0.0, 0.0],
                  [1.0, 2.0, 1.0, 0.0, 0.0],
                  [1.0, 3.0, 3.0, 1.0, 0.0],
                  [1.0, 4.0, 6.0, 4.0, 1.0]])  # C(n, k)


def correction_block(kind: str, blend: float) -> np.ndarray:
    """The block at K_CORR for ``control.correction`` / ``control.blend`` (b zero until a step sets it)."""
    if kind not in ("none", "bezier"):
        raise ValueError(f"control.correction {kind!r}: expected 'none' or 'bezier'")
    c = np.zeros(N_CORR)
    c[C_ON] = 1.0 if kind == "bezier" else 0.0
    c[C_BLEND] = blend
    return c


@kernel
def basis_into(sc, s, out, o):
    """d^m/ds^m B_k^4(s / s_c) into out[o + N_BERN * m + k], m = 0..3 (zero for s >= s_c), in Bernstein
    form (no cancellation near either end): d^m B_k^n / dsigma^m = n! / (n - m)!
    sum_j (-1)^(m - j) C(m, j) B_{k - j}^{n - m}."""
    sig = s / sc
    rest = 1.0 - sig
    active = s < sc
    fall = 1.0  # 4! / (4 - m)!
    for m in range(N_DER):
        n = 4 - m
        scale = fall / sc ** m
        for k in range(N_BERN):
            acc = 0.0
            if active:
                for j in range(m + 1):
                    i = k - j
                    if 0 <= i <= n:
                        sign = 1.0 if (m - j) % 2 == 0 else -1.0
                        acc += sign * BINOM[m, j] * BINOM[n, i] * sig ** i * rest ** (n - i)
            out[o + N_BERN * m + k] = acc * scale
        fall *= n


@kernel
def bezier_sum(ctrl, kc, i, m, basis, o):
    """sum_k b[i, k] d^m B_k / ds^m from the basis of :func:`basis_into`."""
    acc = 0.0
    for k in range(N_BERN):
        acc += ctrl[kc + C_B + N_BERN * i + k] * basis[o + N_BERN * m + k]
    return acc


@kernel
def correction_into(ctrl, kc, s, w, o, scratch, so):
    """Add q_c(s) and its s-derivatives to the path point at w[o:] (layout copwalk.core.path.PT_*:
    q, q', q'', q''' of five joints); ``scratch[so:so + 20]`` receives the basis. A no-op at s >= s_c."""
    sc = ctrl[kc + C_BLEND]
    if s >= sc:
        return
    basis_into(sc, s, scratch, so)
    for m in range(N_DER):
        for i in range(5):
            w[o + 5 * m + i] += bezier_sum(ctrl, kc, i, m, scratch, so)


@kernel
def set_coefficients(ctrl, kc, q, dq, sd, d0, q1):
    """b of a step from its initial state: b_0 = e_0 = q - q^d(0), b_1 = e_0 + (s_c / 4) e_1 with
    e_1 = dq / sdot - q^d'(0) (``d0``, ``q1``: q^d(0), q^d'(0)), b_2 = b_3 = b_4 = 0."""
    sc = ctrl[kc + C_BLEND]
    for i in range(5):
        e0 = q[i] - d0[i]
        e1 = dq[i] / sd - q1[i]
        o = kc + C_B + N_BERN * i
        ctrl[o] = e0
        ctrl[o + 1] = e0 + 0.25 * sc * e1
        for k in range(2, N_BERN):
            ctrl[o + k] = 0.0


def coefficients(q, dq, sdot, q0, q1, blend):
    """(5, 5) b[i, k] of :func:`set_coefficients` in numpy: for the analyses, the tests and the reduced model."""
    b = np.zeros((5, N_BERN))
    e0 = np.asarray(q, float) - np.asarray(q0, float)
    e1 = np.asarray(dq, float) / sdot - np.asarray(q1, float)
    b[:, 0] = e0
    b[:, 1] = e0 + 0.25 * blend * e1
    return b


def evaluate(b, blend, s):
    """(q_c, q_c', q_c'', q_c''') at s, each (5,), in numpy (0 for s >= s_c)."""
    out = np.zeros(N_BERN * N_DER)
    basis_into(float(blend), float(s), out, 0)
    basis = out.reshape(N_DER, N_BERN)
    return tuple(np.asarray(b, float) @ basis[m] for m in range(N_DER))
