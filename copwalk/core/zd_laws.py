"""The zero dynamics' entry points, one per control law (:mod:`copwalk.core.zero_dynamics` is the step
they compile): called from Python with the law's code as a constant, so that each law gets its own
machine code (a runtime law costs several times more: its branches block inlining) and a run of one
law compiles only that law.

Laws 1 and 2's entries are cached kernels; a law registered outside copwalk.core
(:func:`copwalk.core.laws.register_kernels`) gets closures over its compile key, built on first use
(closures are not cached by numba; the step below them is, per key, and the key is a hash of the law's
source, so a changed law never runs a stale step).
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
from numba import njit

from copwalk.core.jit import kernel
from copwalk.core.biped import P_TOE_ANGLE
from copwalk.core.laws import KERNELS, LAW_MONITOR, LAW_TRACK, LF_TRACKS_COP, LP_CODE, LP_FLAGS, STEP_KEYS
from copwalk.core.toe import PHASE_TOE
from copwalk.core.zd_table import C_PHASE, C_S, row_dsddot, row_sddot
from copwalk.core.zd_batch import _lockstep, lockstep_work
from copwalk.core.zero_dynamics import _scratch, integrate_step


@kernel
def _run_track(table, lp, zeta0, l_min, l_max, record, var, p, coeffs, cop):
    return integrate_step(table, lp, LAW_TRACK, zeta0, l_min, l_max, record, var, p, coeffs, cop)


@kernel
def _run_monitor(table, lp, zeta0, l_min, l_max, record, var, p, coeffs, cop):
    return integrate_step(table, lp, LAW_MONITOR, zeta0, l_min, l_max, record, var, p, coeffs, cop)


@kernel
def _batch_track(table, lp, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends):
    _batch(table, lp, LAW_TRACK, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends)


@kernel
def _batch_monitor(table, lp, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends):
    _batch(table, lp, LAW_MONITOR, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends)


@kernel
def _at_row_track(row, zeta, lp, l_min, l_max):
    return row_sddot(row, zeta, lp, LAW_TRACK, l_min, l_max)


@kernel
def _at_row_monitor(row, zeta, lp, l_min, l_max):
    return row_sddot(row, zeta, lp, LAW_MONITOR, l_min, l_max)


@kernel
def _d_at_row_track(row, zeta, lp, l_min, l_max, natural):
    return row_dsddot(row, zeta, lp, LAW_TRACK, l_min, l_max, natural)


@kernel
def _d_at_row_monitor(row, zeta, lp, l_min, l_max, natural):
    return row_dsddot(row, zeta, lp, LAW_MONITOR, l_min, l_max, natural)


class LawEntries(NamedTuple):
    """A law's compiled entry points, called from Python with its code as a constant."""

    run: Callable  # (table, lp, zeta0, l_min, l_max, record, var, p, coeffs, cop): integrate_step
    batch: Callable  # (table, lp, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends)
    sddot_at_row: Callable  # (row, zeta, lp, l_min, l_max): zd_table.row_sddot
    dsddot_at_row: Callable  # (row, zeta, lp, l_min, l_max, natural): zd_table.row_dsddot


# law 2 on a table with toe-roll rows: its step compiled under the negated key (zd_table.phased; a global,
# so numba types it as a literal)
LAW_MONITOR_PHASED = -LAW_MONITOR

@kernel
def _run_monitor_phased(table, lp, zeta0, l_min, l_max, record, var, p, coeffs, cop):
    return integrate_step(table, lp, LAW_MONITOR_PHASED, zeta0, l_min, l_max, record, var, p, coeffs, cop)


@kernel
def _batch_monitor_phased(table, lp, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends):
    _batch(table, lp, LAW_MONITOR_PHASED, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends)


@kernel
def _at_row_monitor_phased(row, zeta, lp, l_min, l_max):
    return row_sddot(row, zeta, lp, LAW_MONITOR_PHASED, l_min, l_max)


@kernel
def _d_at_row_monitor_phased(row, zeta, lp, l_min, l_max, natural):
    return row_dsddot(row, zeta, lp, LAW_MONITOR_PHASED, l_min, l_max, natural)


# (code, phased) -> entries; a law that holds the CoP at l^d (law 1) gets the toe's CoP from l^d itself,
# so it has one entry for both
_ENTRIES = {(LAW_TRACK, False): LawEntries(_run_track, _batch_track, _at_row_track, _d_at_row_track),
            (LAW_MONITOR, False): LawEntries(_run_monitor, _batch_monitor, _at_row_monitor, _d_at_row_monitor),
            (LAW_MONITOR, True): LawEntries(_run_monitor_phased, _batch_monitor_phased, _at_row_monitor_phased,
                                            _d_at_row_monitor_phased)}


class UnknownLawError(ValueError):
    """A packed law whose code has no registered kernels, or whose flags are not its kernels'."""


def law_entries(lp, phased: bool = False) -> LawEntries:
    """The entry points of the law packed in ``lp`` (built on first use for a law registered outside
    copwalk.core), ``phased`` for a table with toe-roll rows (:func:`phased_table`); an unregistered
    code, or flags that are not the registered kernels', is an error."""
    code = int(lp[LP_CODE].real)
    kernels = KERNELS.get(code)
    if kernels is None:
        raise UnknownLawError(f"no zero-dynamics kernels registered for law code {code}")
    if int(lp[LP_FLAGS].real) != kernels.flags:
        raise UnknownLawError(f"law {code}: packed flags {int(lp[LP_FLAGS].real)} are not its kernels' "
                              f"{kernels.flags}")
    phased = bool(phased) and not kernels.flags & LF_TRACKS_COP
    found = _ENTRIES.get((code, phased))
    if found is None:
        found = _ENTRIES[code, phased] = _build_entries(-STEP_KEYS[code] if phased else STEP_KEYS[code])
    return found


def phased_table(p) -> bool:
    """Whether the zero dynamics' table of the packed robot ``p`` has toe-roll rows."""
    return bool(p[P_TOE_ANGLE].real != 0.0)


def _build_entries(code: int) -> LawEntries:
    """Closures over a law's compile key (copwalk.core.laws.compile_key), the literal of its step."""
    jit = njit(error_model="numpy")

    def run(table, lp, zeta0, l_min, l_max, record, var, p, coeffs, cop):
        return integrate_step(table, lp, code, zeta0, l_min, l_max, record, var, p, coeffs, cop)

    def batch(table, lp, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends):
        _batch(table, lp, code, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends)

    def at_row(row, zeta, lp, l_min, l_max):
        return row_sddot(row, zeta, lp, code, l_min, l_max)

    def d_at_row(row, zeta, lp, l_min, l_max, natural):
        return row_dsddot(row, zeta, lp, code, l_min, l_max, natural)
    return LawEntries(jit(run), jit(batch), jit(at_row), jit(d_at_row))


def run_step(table, lp, zeta0, l_min, l_max, record, p, coeffs, cop):
    """:func:`integrate_step` for the law of ``lp``, passed to the kernel as a constant. On a complex
    table (a complex-step run) zeta(0) goes in complex even when it is real: a float zeta(0) would
    compile a second complex step per law (the kernel promotes it at its first complex operation,
    to the same value)."""
    if table.dtype.kind == "c":
        zeta0 = complex(zeta0)
    return law_entries(lp, phased_table(p)).run(table, lp, zeta0, l_min, l_max, bool(record), True, p, coeffs, cop)


@kernel
def _batch(table, lp, law, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, ends):
    if zeta0s.shape[0] == 0:
        return
    wide = 0.0 * zeta0s[0] * table[0, C_S]
    R, row, pt, w, _, _ = _scratch(table, p, coeffs, wide)
    wf, wi = lockstep_work(zeta0s.shape[0], wide)
    # neither recorded nor differentiated: codes, events, zeta(1), durations
    _lockstep(table, lp, law, zeta0s, l_min, l_max, p, coeffs, cop, R, row, pt, w, wf, wi, codes, s_ev, z1, dur, ends)


def step_batch(table, lp, zeta0s, l_min, l_max, p, coeffs, cop, ends: bool = False):
    """:func:`integrate_step` for many zeta(0) at once; returns (codes, s_events, zeta1s, durations), and with
    ``ends`` sdot at the end of each interval each step went through, (len(zeta0s), intervals), NaN elsewhere:
    its recorded step's RC_SDOT at the intervals' ends."""
    zeta0s = np.ascontiguousarray(zeta0s)
    n = zeta0s.shape[0]
    codes = np.empty(n, dtype=np.int64)
    s_ev = np.empty(n)
    z1 = np.empty(n, dtype=table.dtype)
    dur = np.empty(n, dtype=table.dtype)
    at = np.full((n, table.shape[0] // 3 if ends else 0), np.nan, dtype=table.dtype)
    law_entries(lp, phased_table(p)).batch(table, lp, zeta0s, l_min, l_max, p, coeffs, cop, codes, s_ev, z1, dur, at)
    return (codes, s_ev, z1, dur, at) if ends else (codes, s_ev, z1, dur)


def sddot_at_row(row, zeta, lp, l_min, l_max):
    """(sddot, l, R_z, ok, natural branch, switch value) at one table row, for the law of ``lp``."""
    return law_entries(lp, row[C_PHASE] == PHASE_TOE).sddot_at_row(row, zeta, lp, l_min, l_max)


def dsddot_at_row(row, zeta, lp, l_min, l_max, natural):
    """d sddot / d zeta at one table row in branch ``natural``, for the law of ``lp``."""
    return law_entries(lp, row[C_PHASE] == PHASE_TOE).dsddot_at_row(row, zeta, lp, l_min, l_max, natural)
