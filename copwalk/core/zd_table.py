"""The tables of the zero dynamics: the s-only coefficients of the CoP relation along the path.

On the path q = q^d(s), dq = q' sdot, ddq = q' sddot + q'' sdot^2, every term of eq. (11) is
(function of s) x sdot^2 or (function of s) alone, so the CoP relation reads

    (D0 + l Dl) sddot + (A0 + l Al) sdot^2 + G0 + l Gl = 0,

with D0 = N_s0, Dl = N_sl of (26). Everything that depends on s only is tabulated once per path
(:func:`build_table`) at the three RK4 stage points of every interval of a grid in s (columns ``C_*``;
rows in triples: interval start, middle, end, so a jump of l^d(s) on an interval boundary is
integrated exactly). The sddot of each law at a row, and its d sddot / d zeta, are the law's row
kernels (:class:`copwalk.core.laws.LawKernels`, registered in :data:`copwalk.core.laws.KERNELS`; laws 1
and 2's are here, law 2's branch (31) fed with the heel and toe values (30) tabulated here,
:func:`~copwalk.core.laws.law2_branch`), chosen when a step is compiled for its law's code, as are the
law's capability flags (:func:`reads_speed`, :func:`has_branches`, :func:`tracks_cop`); the step itself
is :mod:`copwalk.core.zero_dynamics`.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.core.errors import TypingError
from numba.extending import overload

from copwalk.core.biped import (P_G, P_LMAX, P_LMIN, P_MASS, P_TOE_ANGLE, P_TOE_START, TB_H, TB_J, TB_M, TB_QUAD,
                                TB_SIZE, cop_coefficients_into, model_terms)
from copwalk.core.jit import inline_kernel, kernel, nrt_free_jit
from copwalk.core.cop import cop_at
from copwalk.core.laws import (COMPILED, LAW_MONITOR, LAW_TRACK, LF_AFFINE, LF_BRANCHES, LF_COP_ON_FOOT, LF_READS_SPEED,
                               LF_TRACKS_COP, LP_KVS, MODE_FREE, MODE_HEEL, MODE_NATURAL, MODE_TOE, NATURAL, LawKernels,
                               law2_aim, law2_branch, monitor_gradient, monitor_sddot, register_kernels, sddot_at_cop,
                               target_speed, track_gradient, track_sddot)
from copwalk.core.path import PT_D1, PT_D2, PT_SIZE, path_into
from copwalk.core.toe import PHASE_FLAT, PHASE_TOE, foot_angle_into, in_toe_roll, toe_row_into

C_S = 0  # s
C_LD = 1  # l^d(s)
C_D0 = 2  # N_s0 of (26)
C_DL = 3  # N_sl
C_A0 = 4  # sdot^2 coefficient of h_s0
C_AL = 5  # sdot^2 coefficient of h_sl
C_G0 = 6  # -m g x_g
C_GL = 7  # m g
C_SC = 8  # law 2's target sdot_c(s) (0 for law 1)
C_DSC = 9  # d sdot_c / ds
# law 2's sddot with the CoP at the heel and at the toe (30), affine in zeta = sdot^2 / 2 at a row:
# u = U1 zeta + U0 (so a step's stages divide by nothing; U1 is also d sddot / d zeta there)
C_UH1 = 10
C_UH0 = 11
C_UT1 = 12
C_UT0 = 13
# (the columns a step reads come first, so that they share cache lines; the metrics' follow)
C_RX1 = 14  # R_x = RX1 sddot + RX2 sdot^2
C_RX2 = 15
C_TQ1 = 16  # Gamma = TQ1 sddot + TQ2 sdot^2 + TQ0 (5 columns each)
C_TQ2 = 21
C_TQ0 = 26
C_PHASE = 31  # the sub-phase of single support at the row: PHASE_FLAT or PHASE_TOE (copwalk.core.toe)
N_COLS = 32
# rows of a one- or three-row table as runtime values (a constant argument would get a literal type, and
# every kernel below it a compile of its own per constant)
ROW0 = np.int64(0)
ROW1 = np.int64(1)
ROW2 = np.int64(2)

# The row functions allocate nothing and take arrays: compiled without numba's reference counting.
# The evaluations at a row (_law2_row, _row_value, _row_rz) are inlined into their callers: a call cost
# more than the few multiplications inside (the price: 4-6 s more CPU for a cold `poincare`, docs/compile.md).
_kernel = nrt_free_jit


@kernel
def table_row(p, coeffs, cop, lp, s, side, pt, w, row):
    """One row of the table at s into ``row`` (``side`` picks the limit of l^d at a jump);
    ``pt`` (PT_SIZE) and ``w`` (TB_SIZE + 12) are scratch."""
    model_row(p, coeffs, s, pt, w, row)
    path_free_row(cop, lp, s, side, row)
    if in_toe_roll(p, s, side):  # the foot rotating about its toe: the moment balance there, l^d = l_max
        foot_angle_into(p[P_TOE_START], p[P_TOE_ANGLE], s, side, w, TB_SIZE)
        toe_row_into(p, w[TB_SIZE:], w, row, _TOE_COLS)
    held_cops(p, row)


@inline_kernel
def path_free_row(cop, lp, s, side, row):
    """The row's columns that do not depend on the path: s, l^d (``side`` at a jump), law 2's target and its
    slope, the flat sub-phase (table_row's, and zd_cheb_table.cheb_row's)."""
    row[C_S] = s
    row[C_LD] = cop_at(cop, s, side)[0]
    sc, dsc, _ = target_speed(lp, s)
    row[C_SC] = sc
    row[C_DSC] = dsc
    row[C_PHASE] = PHASE_FLAT


@inline_kernel
def held_cops(p, row):
    """The row's sddot with the CoP held at the heel and at the toe (30), from its model columns."""
    _held_cop(row, C_UH1, C_UH0, -p[P_LMIN].real)
    _held_cop(row, C_UT1, C_UT0, p[P_LMAX].real)


@inline_kernel
def model_row(p, coeffs, s, pt, w, row):
    """The path's model columns at s into ``row`` (D0 .. G0, GL, R_x's and the torques': what depends on the
    robot and the path, not on l^d, the law or the sub-phase); ``w`` is left holding the model's terms at
    rest (toe_row_into's input). :func:`table_row` is this and the rest of the row."""
    m = p[P_MASS]
    g = p[P_G]
    path_into(coeffs, s, pt, 0)
    # quadratic parts from the terms at dq = q' (sdot = 1) minus those at rest
    model_terms(p, pt, 0, w, 0)
    cop_coefficients_into(p, w, 0, w, TB_SIZE)
    n0 = TB_SIZE
    nl = TB_SIZE + 5
    zero = 0.0 * w[0]
    d0 = zero
    dl = zero
    a0 = w[TB_SIZE + 10]
    al = w[TB_SIZE + 11]
    rx1 = zero
    rx2 = w[TB_QUAD]
    for k in range(5):
        d0 += w[n0 + k] * pt[PT_D1 + k]
        dl += w[nl + k] * pt[PT_D1 + k]
        a0 += w[n0 + k] * pt[PT_D2 + k]
        al += w[nl + k] * pt[PT_D2 + k]
        rx1 += w[TB_J + k] * pt[PT_D1 + k]
        rx2 += w[TB_J + k] * pt[PT_D2 + k]
    for i in range(5):
        mdq = zero
        mddq = zero
        for k in range(5):
            mdq += w[TB_M + 5 * i + k] * pt[PT_D1 + k]
            mddq += w[TB_M + 5 * i + k] * pt[PT_D2 + k]
        row[C_TQ1 + i] = mdq
        row[C_TQ2 + i] = mddq + w[TB_H + i]  # h at dq = q' has no gravity left once TQ0 is removed
    # the gravity parts, from the same model at rest (dq = 0)
    for k in range(5):
        pt[5 + k] = zero
    model_terms(p, pt, 0, w, 0)
    for i in range(5):
        row[C_TQ0 + i] = w[TB_H + i]
        row[C_TQ2 + i] -= w[TB_H + i]
    g0 = w[TB_H + 4]
    gl = m * g
    row[C_D0] = d0
    row[C_DL] = dl
    row[C_A0] = a0 - g0
    row[C_AL] = al - gl
    row[C_G0] = g0
    row[C_GL] = gl
    row[C_RX1] = m * rx1
    row[C_RX2] = m * rx2


_TOE_COLS = (C_LD, C_D0, C_DL, C_A0, C_AL, C_G0, C_GL, C_RX1, C_RX2, C_TQ1, C_TQ2, C_PHASE)


@kernel
def _held_cop(row, c1, c0, l):
    """sddot = U1 zeta + U0 with the CoP held at l (29)-(30) into columns c1, c0 (zeros where the
    denominator D0 + l Dl vanishes: the law reports that row singular, never reading them)."""
    den = row[C_D0] + l * row[C_DL]
    if den == 0.0:
        row[c1] = 0.0 * den
        row[c0] = 0.0 * den
        return
    row[c1] = -2.0 * (row[C_A0] + l * row[C_AL]) / den
    row[c0] = -(row[C_G0] + l * row[C_GL]) / den


@kernel
def build_table(p, coeffs, cop, lp, s_points):
    """Tabulate the s-only coefficients at ``s_points`` (3 per interval: start, middle, end; an end
    takes the limit of l^d from the left, the others from the right)."""
    n = s_points.shape[0]
    table = np.zeros((n, N_COLS), dtype=p.dtype)
    pt = np.empty(PT_SIZE, dtype=coeffs.dtype)
    w = np.empty(TB_SIZE + 12, dtype=p.dtype)
    for r in range(n):
        side = 1 if r % 3 == 2 else 0
        if (r > 0 and s_points[r] == s_points[r - 1] and cop_at(cop, s_points[r], side)[0] == table[r - 1, C_LD]
                and in_toe_roll(p, s_points[r], side) == (table[r - 1, C_PHASE] == PHASE_TOE)):
            for c in range(N_COLS):  # interval ends repeat the next start (by element: a row assignment
                table[r, c] = table[r - 1, c]  # compiles numba's shape-mismatch message, ~6 CPU s cold)
            continue
        table_row(p, coeffs, cop, lp, s_points[r], side, pt, w, table[r])
    return table


# ---- a law's hooks and flags, chosen at compile time from its literal code ------------------------
_OVERLOAD_FLAGS = {"error_model": "numpy"}  # the kernels' flags (copwalk.core.jit)


def kernels_of(law) -> LawKernels:
    """The registered kernels of a law given as a numba type (a literal compile key,
    copwalk.core.laws.compile_key: the code for laws 1 and 2); an unknown or non-literal key is a typing
    error, never another law's kernels."""
    if not isinstance(law, types.IntegerLiteral):
        raise TypingError(f"the zero dynamics compiles one step per law: its code must be a literal, got {law}")
    found = COMPILED.get(abs(law.literal_value))  # a negative key: the same law, phased (below)
    if found is None:
        raise TypingError(f"no zero-dynamics kernels registered for law code {law.literal_value}")
    return found


def _registered(law) -> LawKernels:
    """The kernels of a compile key given as a Python int (the stubs' bodies, for NUMBA_DISABLE_JIT)."""
    found = COMPILED.get(abs(int(law)))
    if found is None:
        raise ValueError(f"no zero-dynamics kernels registered for law code {law}")
    return found


def _python(f):
    return getattr(f, "py_func", f)


def _flag_test(bit: int, doc: str):
    def test(law):  # a compile-time constant in jitted code (the overload below)
        return bool(_registered(law).flags & bit)

    @overload(test, prefer_literal=True, inline="always", jit_options=_OVERLOAD_FLAGS)
    def _ol(law):
        on = bool(kernels_of(law).flags & bit)
        return lambda law: on
    test.__doc__ = doc
    return test


def phased(law):
    """Whether the step is compiled for a table with toe-roll rows: the law's compile key negated
    (copwalk.core.zd_laws.law_entries picks it for such a table). A constant in jitted code, so a flat
    foot's step holds no test of the rows' sub-phase: a test in every RK4 stage, even on a register
    flag, cost law 2's step 14-22 % (docs/compile.md)."""
    return int(law) < 0


@overload(phased, prefer_literal=True, inline="always", jit_options=_OVERLOAD_FLAGS)
def _ol_phased(law):
    on = kernels_of(law) is not None and law.literal_value < 0
    return lambda law: on


reads_speed = _flag_test(LF_READS_SPEED, "Whether the law's free branch reads sdot (LF_READS_SPEED).")
has_branches = _flag_test(LF_BRANCHES, "Whether the law switches branch (LF_BRANCHES).")
tracks_cop = _flag_test(LF_TRACKS_COP, "Whether the law holds the CoP at l^d(s) (LF_TRACKS_COP).")


def law_row(R, r, zeta, sd, lp, law, l_min, l_max, mode, held):
    """The law's row_sddot hook (LawKernels) for the literal code ``law`` (inlined in jitted code)."""
    return _python(_registered(law).row_sddot)(R, r, zeta, sd, lp, law, l_min, l_max, mode, held)


def law_dsdd(R, r, zeta, lp, law, m):
    """The law's row_dsdd hook (LawKernels) for the literal code ``law`` (inlined in jitted code)."""
    return _python(_registered(law).row_dsdd)(R, r, zeta, lp, law, m)


# the hook's own Python body is the implementation, inlined once (an inlined wrapper around an inlined
# kernel trips numba's IR scope check), so the hooks take the stubs' arguments, names included
@overload(law_row, prefer_literal=True, inline="always", jit_options=_OVERLOAD_FLAGS)
def _ol_law_row(R, r, zeta, sd, lp, law, l_min, l_max, mode, held):
    return _python(kernels_of(law).row_sddot)


@overload(law_dsdd, prefer_literal=True, inline="always", jit_options=_OVERLOAD_FLAGS)
def _ol_law_dsdd(R, r, zeta, lp, law, m):
    return _python(kernels_of(law).row_dsdd)


@_kernel
def _speed(zeta, law):
    """sdot = sqrt(2 zeta) where the law reads it (law 2's aim (28)), 0 otherwise."""
    return np.sqrt(2.0 * zeta) if reads_speed(law) else 0.0 * zeta


# ---- laws 1 and 2 at a row --------------------------------------------------------------------------
@inline_kernel
def _track_row(R, r, zeta, sd, lp, law, l_min, l_max, mode, held):
    """Law 1 at row r: (22) with the CoP at l^d(s); one branch."""
    sd2 = 2.0 * zeta
    e0 = R[r, C_A0] * sd2 + R[r, C_G0]
    el = R[r, C_AL] * sd2 + R[r, C_GL]
    sdd, ok = sddot_at_cop(R[r, C_D0], R[r, C_DL], e0, el, R[r, C_LD])
    return sdd, ok, MODE_FREE, 1.0


@inline_kernel
def _track_dsdd(R, r, zeta, lp, law, m):
    """Law 1's d sddot / d zeta with the CoP held at l^d: -(2 A0 + 2 l Al) / (D0 + l Dl)."""
    l = R[r, C_LD]
    return -2.0 * (R[r, C_A0] + l * R[r, C_AL]) / (R[r, C_D0] + l * R[r, C_DL])


@inline_kernel
def _law2_row(R, r, zeta, sd, lp, law, l_min, l_max, mode, held):
    """Law 2 at row r from the tabulated heel and toe values (C_UH*, C_UT*): (sddot, ok, natural mode,
    switch value), or with ``held`` (``mode`` known, not MODE_NATURAL) only (sddot, ok) and the
    branch computed alone."""
    d0 = R[r, C_D0]
    dl = R[r, C_DL]
    den1 = d0 - l_min * dl
    den2 = d0 + l_max * dl
    if den1 == 0.0 or den2 == 0.0:
        return 0.0 * den1, False, MODE_FREE, 0.0
    target = law2_aim(lp[LP_KVS], R[r, C_SC], R[r, C_DSC], sd)
    if held:
        if mode == MODE_HEEL:
            return R[r, C_UH1] * zeta + R[r, C_UH0], True, mode, 0.0
        if mode == MODE_TOE:
            return R[r, C_UT1] * zeta + R[r, C_UT0], True, mode, 0.0
        return target, True, mode, 0.0
    u1 = R[r, C_UH1] * zeta + R[r, C_UH0]
    u2 = R[r, C_UT1] * zeta + R[r, C_UT0]
    sdd, natural, g = law2_branch(u1, u2, (den1 * den2).real < 0.0, target, mode)
    return sdd, True, natural, g


@inline_kernel
def _monitor_dsdd(R, r, zeta, lp, law, m):
    """Law 2's d sddot / d zeta in branch m: the held CoP's U1 on the heel or the toe (30), the aim's
    (sdot_c' - K_vs) / sdot on the free branch (28)."""
    if m == MODE_FREE:
        return (R[r, C_DSC] - lp[LP_KVS]) / np.sqrt(2.0 * zeta)
    if m == MODE_HEEL:
        return R[r, C_UH1]
    if m == MODE_TOE:
        return R[r, C_UT1]
    return 0.0 * R[r, C_UT1] + np.nan  # no such branch: never another one's coefficient


register_kernels(LAW_TRACK, LawKernels(LF_TRACKS_COP | LF_AFFINE, _track_row, _track_dsdd, track_sddot, track_gradient))
register_kernels(LAW_MONITOR, LawKernels(LF_READS_SPEED | LF_BRANCHES | LF_COP_ON_FOOT, _law2_row, _monitor_dsdd,
                                         monitor_sddot, monitor_gradient))


# ---- the step's evaluations at a row, for any registered law ----------------------------------------
@inline_kernel
def _toe_value(R, r, zeta, mode):
    """The toe sub-phase's sddot at row r, whatever the law: the CoP at the toe (the held value (30) on
    the toe), in the branch the law was in (no switch inside the sub-phase)."""
    ok = (R[r, C_D0] + R[r, C_LD] * R[r, C_DL]) != 0.0
    return R[r, C_UT1] * zeta + R[r, C_UT0], ok, MODE_TOE if mode == MODE_NATURAL else mode, 1.0


@inline_kernel
def _row_value(R, r, zeta, sd, lp, law, l_min, l_max, mode):
    """The law's sddot at row r of R for zeta = sdot^2/2 (``sd``: :func:`_speed` of it): (sddot, ok,
    natural mode, switch value); in the toe sub-phase the CoP at the toe (a law that tracks l^d gets it
    from the row's l^d = l_max)."""
    if phased(law) and not tracks_cop(law) and R[r, C_PHASE] == PHASE_TOE:
        return _toe_value(R, r, zeta, mode)
    return law_row(R, r, zeta, sd, lp, law, l_min, l_max, mode, False)


@_kernel
def _stage(R, r, zeta, sd, lp, law, l_min, l_max, mode):
    """An RK4 stage at row r of R in the branch held (``mode`` not MODE_NATURAL): (sddot, R_z, ok),
    :func:`_row_rz`'s numbers without law 2's natural branch."""
    sd2 = 2.0 * zeta
    el = R[r, C_AL] * sd2 + R[r, C_GL]
    if phased(law) and not tracks_cop(law) and R[r, C_PHASE] == PHASE_TOE:
        sdd, ok, _, _ = _toe_value(R, r, zeta, mode)
    else:
        sdd, ok, _, _ = law_row(R, r, zeta, sd, lp, law, l_min, l_max, mode, True)
    return sdd, R[r, C_DL] * sdd + el, ok


@inline_kernel
def _row_rz(R, r, zeta, sd, lp, law, l_min, l_max, mode):
    """(sddot, R_z, ok, natural mode, switch value) at row r of R for zeta > 0 in ``mode``."""
    sdd, ok, natural, g = _row_value(R, r, zeta, sd, lp, law, l_min, l_max, mode)
    if not ok:
        return sdd, sdd, False, natural, g
    el = R[r, C_AL] * (2.0 * zeta) + R[r, C_GL]
    return sdd, R[r, C_DL] * sdd + el, True, natural, g


@_kernel
def _sddot(R, r, zeta, lp, law, l_min, l_max, mode):
    """sddot at row r of R for zeta = sdot^2/2 > 0 in ``mode``; returns (sddot, l, R_z, ok, natural
    mode, switch value)."""
    sdd, rz, ok, natural, g = _row_rz(R, r, zeta, _speed(zeta, law), lp, law, l_min, l_max, mode)
    if not ok:
        return sdd, sdd, sdd, False, natural, g
    if tracks_cop(law):
        return sdd, R[r, C_LD], rz, True, natural, g
    e0 = R[r, C_A0] * (2.0 * zeta) + R[r, C_G0]
    l = -(R[r, C_D0] * sdd + e0) / rz if rz != 0.0 else 0.0 * rz
    return sdd, l, rz, True, natural, g


@_kernel
def _dsdd(R, r, zeta, lp, law, l_min, l_max, mode, natural):
    """d sddot / d zeta at row r in the branch used (``mode``, or ``natural`` for MODE_NATURAL): the
    law's row_dsdd hook."""
    m = natural if mode == MODE_NATURAL else mode
    if phased(law) and not tracks_cop(law) and R[r, C_PHASE] == PHASE_TOE:
        return R[r, C_UT1]
    return law_dsdd(R, r, zeta, lp, law, m)


@_kernel
def _natural_mode(R, r, zeta, lp, law, l_min, l_max):
    return _sddot(R, r, zeta, lp, law, l_min, l_max, NATURAL)[4]


@kernel
def _one_row(row):
    R = np.empty((1, N_COLS), dtype=row.dtype)
    for c in range(N_COLS):
        R[0, c] = row[c]
    return R


@kernel
def row_sddot(row, zeta, lp, law, l_min, l_max):
    """(sddot, l, R_z, ok, natural branch, switch value) at one table row, ``law`` a literal code
    (from Python: copwalk.core.zero_dynamics.law_entries(code).sddot_at_row)."""
    return _sddot(_one_row(row), ROW0, zeta, lp, law, l_min, l_max, NATURAL)


@kernel
def row_dsddot(row, zeta, lp, law, l_min, l_max, natural):
    """d sddot / d zeta at one table row in branch ``natural``, ``law`` a literal code."""
    return _dsdd(_one_row(row), ROW0, zeta, lp, law, l_min, l_max, NATURAL, natural)
