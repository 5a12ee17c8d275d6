"""The control laws' time-scaling acceleration sddot, written once for the zero dynamics and the closed loop.

Both layers reduce the CoP relation (11) along the path to

    (d0 + l dl) sddot + e0 + l el = 0,

the zero dynamics with d0 = N_s0, dl = N_sl, e0 = A0 sdot^2 + G0, el = Al sdot^2 + Gl (eqs. 25-26),
the closed loop with d0 = N0 q', dl = Nl q', e0 = N0 v + h0, el = Nl v + hl at the actual state
(eqs. 22, 29). Each law turns (d0, dl, e0, el) into sddot here.

The contract of a law's kernels (what copwalk.problem.laws.ControlLaw registers):

* its capability flags ``LF_*``, packed in ``lp[LP_FLAGS]`` and read by the kernels instead of the
  law's code (the zero dynamics reads them at compile time from :data:`COMPILED`, the closed loop and
  the hybrid loop at run time from ``lp``);
* :class:`LawKernels`: sddot and d sddot / d zeta at a row of the zero-dynamics table
  (:mod:`copwalk.core.zd_table`: the zero dynamics compiles one step per registered law, from these
  hooks, under :func:`compile_key`, so a law defined outside copwalk.core brings its own jitted row
  kernels);
* the closed loop's sddot at the state and its gradient, the hooks ``cl_sddot`` and ``cl_gradient`` of
  :class:`LawKernels`, compiled into the closed loop by the law's tag (:mod:`copwalk.core.cl_laws`):
  the laws of :data:`CORE_LAWS` share one loop, which chooses between their hooks at run time by
  ``lp[LP_CODE]``; a law defined outside copwalk.core gets a loop of its own (its tag's numba type
  is its compile key), so it runs the full-order analyses with no edit here; an unregistered code is
  an error, never another law.

(The zero dynamics tabulates law 2's heel and toe values (30), affine in sdot^2 at a point of the
path, and calls :func:`law2_branch` with them.)

Packed law parameters (``lp``, built by :mod:`copwalk.problem.laws`):

    lp[LP_CODE]   the law's code: LAW_TRACK (1, CoP tracked, eq. 22), LAW_MONITOR (2, CoP monitored,
                  eqs. 28-31), or a code registered outside copwalk.core
    lp[LP_KVS]    K_vs of eq. (28) (0 for a law without it)
    lp[LP_NSEG]   number of segments of law 2's target sdot_c(s) (0 for a law without a target)
    lp[LP_FLAGS]  the law's capability flags LF_* (a bit mask)
    lp[LP_SEG:]   the segments, each [s_a, s_b, n, value (n), d/ds (n), d2/ds2 (n)]: Chebyshev
                  coefficients on [s_a, s_b] of sdot_c and of its first two s-derivatives (a law
                  without a target puts its own parameters here)

The target is one smooth function of s, evaluated by :func:`target_speed` wherever law 2 needs it
(the zero-dynamics tables and the closed loop alike); outside its segments it continues linearly.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np

from copwalk.core.jit import inline_kernel, kernel

LAW_TRACK = 1  # law 1: l = l^d(s)
LAW_MONITOR = 2  # law 2: l in ]-l_min, l_max[

# law 2's branches of eq. (31); MODE_NATURAL asks for the branch the target falls in
MODE_NATURAL = -1
MODE_FREE = 0
MODE_HEEL = 1
MODE_TOE = 2
# MODE_NATURAL as a runtime value: numba gives a constant argument a literal type and compiles the callee
# once per constant, a numpy scalar global is not a literal; kernels pass this, not MODE_NATURAL
NATURAL = np.int64(MODE_NATURAL)

LP_CODE = 0
LP_KVS = 1
LP_NSEG = 2
LP_FLAGS = 3
LP_SEG = 4
SEG_HEAD = 3  # s_a, s_b, n

# capability flags (lp[LP_FLAGS]): what the kernels ask of a law instead of its code
LF_READS_SPEED = 1  # its free branch's sddot reads sdot = sqrt(2 zeta) (law 2's aim (28)): an RK4 stage
#                     past zeta = 0 shortens the step instead of failing it
LF_BRANCHES = 2  # its sddot switches branch (law 2's (31)): branches read, switches located as events
LF_TRACKS_COP = 4  # the CoP is held at l^d(s) (law 1): l is the table's l^d, (22)'s denominator guarded
LF_COP_ON_FOOT = 8  # the CoP is kept on the foot by construction (law 2): admissible where some l on the
#                     foot gives R_z > 0
LF_AFFINE = 16  # sddot affine in zeta with one branch: the step is affine in zeta(0) (law 1's closed forms)


class LawKernels(NamedTuple):
    """The jitted hooks of one law at a row R[r] of the zero-dynamics table (columns
    copwalk.core.zd_table.C_*), with zeta = sdot^2 / 2 and sd = sqrt(2 zeta) where the law reads sdot:

    ``row_sddot(R, r, zeta, sd, lp, law, l_min, l_max, mode, held) -> (sddot, ok, natural mode, switch)``
        ok false on a singular denominator; ``held`` (a literal bool): ``mode`` is known, the natural
        branch and switch value need not be computed (a law with one branch returns MODE_FREE, 1.0);
    ``row_dsdd(R, r, zeta, lp, law, m) -> d sddot / d zeta`` in branch ``m`` (never MODE_NATURAL).

    and, in the full-order closed loop, at the actual state (eq. (11)'s d0, dl, e0, el, l_d = l^d(s),
    sc, dsc, d2sc = :func:`target_speed` at s, sd = sdot):

    ``cl_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode) -> (sddot, ok, natural
    mode, switch)`` as ``row_sddot`` (``mode`` may be MODE_NATURAL);
    ``cl_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr) -> ok``
        d sddot / d(q, dq, s, sdot) in branch ``m`` (resolved) into all twelve of w[gs:gs + 12], from
        the gradients of d0, dl, e0, el at w[g:g + 48] (rows of 12; dl_d = d l^d / ds); a law with
        branches may put its branches' gradients (target, heel, toe) in w[gr:gr + 36] (zeroed before),
        which the saltation at a switch reads.

    ``law`` is the law's code (a literal) or its closed-loop tag (copwalk.core.cl_laws: for the core
    laws the one tag they share, so a core law's hook must not tell the laws apart by it). The hooks'
    Python bodies are inlined into the step, so they take exactly these argument names, allocate
    nothing and call only jitted kernels; a plain function or a numba dispatcher (its ``py_func``) will
    do."""

    flags: int
    row_sddot: Callable
    row_dsdd: Callable
    cl_sddot: Callable
    cl_gradient: Callable


KERNELS: dict = {}  # code -> LawKernels: the laws the zero dynamics compiles a step for
STEP_KEYS: dict = {}  # code -> the literal its step is compiled under (compile_key)
COMPILED: dict = {}  # compile key -> LawKernels: what the step's overloads resolve
CORE_LAWS = (LAW_TRACK, LAW_MONITOR)  # their kernels' source is in the cache folder's hash (core/__init__)


def compile_key(code: int, kernels: LawKernels) -> int:
    """The literal the zero dynamics compiles a law's step under. numba caches the step per literal and
    does not follow a callee's source, so a law outside copwalk.core is keyed by a hash of its code,
    flags and its kernels' modules' source: a changed law compiles afresh, an unchanged one loads from
    the cache. The core's laws are keyed by their code (their source is in the cache folder's hash)."""
    if code in CORE_LAWS:
        return int(code)
    import hashlib
    import inspect
    import sys

    text = f"{code} {kernels.flags}"
    for f in (kernels.row_sddot, kernels.row_dsdd, kernels.cl_sddot, kernels.cl_gradient):
        f = getattr(f, "py_func", f)
        module = sys.modules.get(f.__module__)
        text += inspect.getsource(module) if module is not None else inspect.getsource(f)
    return (1 << 50) + int(hashlib.sha256(text.encode()).hexdigest()[:12], 16)


def register_kernels(code: int, kernels: LawKernels) -> LawKernels:
    """Register a law's kernels under its code (once: a code is never rebound to other kernels)."""
    code = int(code)
    old = KERNELS.get(code)
    if old is not None and old != kernels:
        raise ValueError(f"law code {code} already has kernels")
    key = compile_key(code, kernels)
    KERNELS[code] = kernels
    STEP_KEYS[code] = key
    COMPILED[key] = kernels
    return kernels

@kernel
def sddot_at_cop(d0, dl, e0, el, l):
    """sddot with the CoP at l, eqs. (22), (29)-(30); returns (sddot, ok) with ok false on a zero
    denominator (the singular time scaling)."""
    den = d0 + l * dl
    if den == 0.0:
        return 0.0 * den, False
    return -(e0 + l * el) / den, True


@kernel
def law2_mode(target, u1, u2, pole_inside):
    """The branch of eq. (31), corrected, that sddot^d = ``target`` falls in: MODE_FREE (sddot = target),
    MODE_HEEL (sddot = u1, the CoP on the heel) or MODE_TOE (sddot = u2).

    u1, u2 are sddot at the heel and the toe (30). The Moebius map l -> sddot of (29) sends the foot
    onto [min(u1,u2), max(u1,u2)] when its pole lies outside the foot and onto the complement of that
    interval when the pole lies inside (then a target inside the gap goes to the nearer end, split at
    u12 = (u1 + u2) / 2; the paper's second case must read u12 < sddot^d < max(u1, u2)).
    """
    heel_is_lo = u1.real <= u2.real
    lo = u1.real if heel_is_lo else u2.real
    hi = u2.real if heel_is_lo else u1.real
    t = target.real
    if not pole_inside:
        if t < lo:
            return MODE_HEEL if heel_is_lo else MODE_TOE
        if t > hi:
            return MODE_TOE if heel_is_lo else MODE_HEEL
        return MODE_FREE
    mid = 0.5 * (lo + hi)
    if lo < t <= mid:
        return MODE_HEEL if heel_is_lo else MODE_TOE
    if mid < t < hi:
        return MODE_TOE if heel_is_lo else MODE_HEEL
    return MODE_FREE


@kernel
def law2_switch(mode, target, u1, u2, pole_inside):
    """How far the state is from leaving ``mode``: positive while ``mode`` is the branch of (31) that
    ``target`` falls in, zero on the switch. Continuous in the state, so that a switch is an event
    located on the integrator's dense output."""
    heel_is_lo = u1.real <= u2.real
    lo = u1.real if heel_is_lo else u2.real
    hi = u2.real if heel_is_lo else u1.real
    t = target.real
    clamped_lo = (mode == MODE_HEEL) == heel_is_lo
    if not pole_inside:
        if mode == MODE_FREE:
            return min(t - lo, hi - t)
        return lo - t if clamped_lo else t - hi
    mid = 0.5 * (lo + hi)
    if mode == MODE_FREE:
        return max(lo - t, t - hi)
    return min(t - lo, mid - t) if clamped_lo else min(t - mid, hi - t)


@kernel
def law2_projection(target, u1, u2, pole_inside):
    """Eq. (31), corrected: sddot^d projected onto the sddot reachable with l in ]-l_min, l_max[."""
    mode = law2_mode(target, u1, u2, pole_inside)
    if mode == MODE_HEEL:
        return u1
    if mode == MODE_TOE:
        return u2
    return target


@kernel
def law2_branch(u1, u2, pole_inside, target, mode):
    """Eq. (31), corrected, in ``mode`` (MODE_NATURAL: the branch ``target`` falls in) from sddot at the
    heel and the toe (30), however they were computed; returns (sddot, natural mode, switch value of
    the mode used)."""
    natural = law2_mode(target, u1, u2, pole_inside)
    m = natural if mode == MODE_NATURAL else mode
    g = law2_switch(m, target, u1, u2, pole_inside)
    if m == MODE_HEEL:
        return u1, natural, g
    if m == MODE_TOE:
        return u2, natural, g
    return target, natural, g


@kernel
def law2_sddot(d0, dl, e0, el, l_min, l_max, target, mode):
    """sddot of law 2, eqs. (28)-(31), in ``mode`` (MODE_NATURAL: the branch the target falls in);
    returns (sddot, ok, natural mode, switch value of the mode used).

    (29) as used here is sddot(l) = -(e0 + l el) / (d0 + l dl) (the printed "+l(N_l v - h_l)"
    contradicts (22)); u1 = sddot(-l_min), u2 = sddot(l_max) (30).
    """
    den1 = d0 - l_min * dl
    den2 = d0 + l_max * dl
    if den1 == 0.0 or den2 == 0.0:
        return 0.0 * den1, False, MODE_FREE, 0.0
    u1 = -(e0 - l_min * el) / den1
    u2 = -(e0 + l_max * el) / den2
    sdd, natural, g = law2_branch(u1, u2, (den1 * den2).real < 0.0, target, mode)
    return sdd, True, natural, g


@kernel
def target_speed(lp, s):
    """Law 2's sdot_c(s), d sdot_c/ds and d2 sdot_c/ds2 (zeros without a target)."""
    nseg = int(lp[LP_NSEG].real)
    zero = 0.0 * lp[LP_KVS]
    if nseg == 0:
        return zero, zero, zero
    # the segment that holds s (the first or last one outside them)
    o = np.int64(LP_SEG)  # a run-time int: a literal first segment compiles _chebyshev3 once more
    for _ in range(nseg - 1):
        n = int(lp[o + 2].real)
        if s.real <= lp[o + 1].real:
            break
        o += SEG_HEAD + 3 * n
    n = int(lp[o + 2].real)
    sa = lp[o]
    sb = lp[o + 1]
    if s.real < sa.real or s.real > sb.real:
        edge = sa if s.real < sa.real else sb
        v, d, _ = _chebyshev3(lp, o, n, edge)
        return v + d * (s - edge), d, zero
    return _chebyshev3(lp, o, n, s)


@kernel
def _chebyshev3(lp, o, n, s):
    """The three series of segment ``o`` at s, by Clenshaw's recurrence."""
    sa = lp[o]
    sb = lp[o + 1]
    x = (2.0 * s - (sa + sb)) / (sb - sa)
    return _clenshaw3(lp, o + SEG_HEAD, n, x)


@kernel
def _clenshaw3(c, o, n, x):
    """Clenshaw's recurrence for the three series of n coefficients from c[o] on, side by side: each is a
    chain of dependent operations, so one loop runs the three in the time of one (each series' arithmetic,
    and so its value, is its own loop's)."""
    p1 = 0.0 * c[o]
    p2 = p1
    q1 = p1
    q2 = p1
    r1 = p1
    r2 = p1
    two_x = 2.0 * x
    for k in range(n - 1, 0, -1):
        p0 = two_x * p1 - p2 + c[o + k]
        q0 = two_x * q1 - q2 + c[o + n + k]
        r0 = two_x * r1 - r2 + c[o + 2 * n + k]
        p2 = p1
        p1 = p0
        q2 = q1
        q1 = q0
        r2 = r1
        r1 = r0
    return x * p1 - p2 + c[o], x * q1 - q2 + c[o + n], x * r1 - r2 + c[o + 2 * n]


@kernel
def law2_aim(kvs, sc, dsc, sd):
    """Law 2's sddot^d = sdot_c' sdot + K_vs (sdot_c - sdot), eq. (28). (One kernel for the closed loop
    and the zero dynamics: every kernel keeps IEEE order, copwalk.core.jit, so sharing it changes no bit.)"""
    return dsc * sd + kvs * (sc - sd)


@kernel
def has_flag(lp, flag):
    """Whether the law packed in ``lp`` declares capability ``flag`` (LF_*)."""
    return (int(lp[LP_FLAGS].real) & flag) != 0


# ---- laws 1 and 2 in the closed loop (their LawKernels' cl_sddot and cl_gradient hooks) ---------------
@inline_kernel
def track_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
    """Law 1 in the closed loop: (22) with the CoP at ``l_d`` = l^d(s); one mode."""
    sdd, ok = sddot_at_cop(d0, dl, e0, el, l_d)
    return sdd, ok, MODE_FREE, 1.0


@inline_kernel
def monitor_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
    """Law 2 in the closed loop: the aim sddot^d = sdot_c' sdot + K_vs (sdot_c - sdot) (28), with sc,
    dsc = sdot_c(s), d sdot_c/ds from :func:`target_speed`, within the foot [-l_min, l_max]
    (:func:`law2_sddot`)."""
    return law2_sddot(d0, dl, e0, el, l_min, l_max, law2_aim(lp[LP_KVS], sc, dsc, sd), mode)


@inline_kernel
def ratio_gradient(w, g, lam, val, inv_den, out, oo):
    """Gradient of val = -(e0 + lam el) / (d0 + lam dl) for a constant lam, from the gradients of d0,
    dl, e0, el at w[g:g + 48] (rows of 12), into out[oo:oo + 12]."""
    for k in range(12):
        out[oo + k] = -(w[g + 24 + k] + lam * w[g + 36 + k] + val * (w[g + k] + lam * w[g + 12 + k])) * inv_den


@inline_kernel
def track_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
    """Law 1's d sddot / d(q, dq, s, sdot): (22) with l = l^d(s)."""
    den = d0 + l_d * dl
    if den == 0.0:
        return False
    val = -(e0 + l_d * el) / den
    ratio_gradient(w, g, l_d, val, 1.0 / den, w, gs)
    w[gs + 10] -= (el + val * dl) * dl_d / den
    return True


@inline_kernel
def monitor_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
    """Law 2's d sddot / d(q, dq, s, sdot) in branch m, and the gradients of its target (28), u1 and
    u2 (30) into w[gr:gr + 36]."""
    kvs = lp[LP_KVS]
    w[gr + 10] = d2sc * sd + kvs * dsc  # (28)
    w[gr + 11] = dsc - kvs
    den1 = d0 - l_min * dl
    den2 = d0 + l_max * dl
    ok = not (den1 == 0.0 or den2 == 0.0)
    if ok:  # (30)
        ratio_gradient(w, g, -l_min, -(e0 - l_min * el) / den1, 1.0 / den1, w, gr + 12)
        ratio_gradient(w, g, l_max, -(e0 + l_max * el) / den2, 1.0 / den2, w, gr + 24)
    if m == MODE_HEEL or m == MODE_TOE or m == MODE_FREE:
        for k in range(12):
            w[gs + k] = w[gr + 12 * m + k]
    return ok


def law_code(lp: np.ndarray) -> int:
    return int(np.real(lp[LP_CODE]))
