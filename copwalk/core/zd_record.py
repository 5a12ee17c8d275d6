"""The zero dynamics' recorded step (copwalk.core.zero_dynamics): its columns, one row per table point, and
the rows of an interval with the step's metrics (R_z, |R_x / R_z|, |Gamma|, the CoP's range) over them."""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import nrt_free_jit
from copwalk.core.laws import NATURAL
from copwalk.core.zd_table import C_AL, C_DL, C_RX1, C_RX2, C_S, C_TQ0, C_TQ1, C_TQ2, _dsdd, _sddot

# columns of a recorded step (one row per table point)
RC_S = 0
RC_SDOT = 1
RC_SDDOT = 2
RC_COP = 3
RC_RZ = 4
RC_RX = 5
RC_TIME = 6
RC_DZETA = 7  # d zeta / d zeta(0): the variational equation of the zero dynamics
RC_DRZ = 8  # d R_z / d zeta(0)
RC_DSDD = 9  # d sddot / d zeta, the variational equation's coefficient (its slope in s: RC_DSDD x RC_DZETA)
N_RC = 10
N_RC_CURVE = 7  # the columns a stored curve keeps (s .. t; the variational ones serve the analyses)


@nrt_free_jit
def _record_rows(table, ra, zp, zt_p, lp, law, l_min, l_max, rec, min_rz, max_fric, max_tq, l_lo, l_hi):
    """The recorded step at an interval's three rows (``zp``, ``zt_p``: zeta and d zeta / d zeta(0) there)
    and the step's metrics updated over them: (min R_z, max |R_x / R_z|, max |Gamma|, l min, l max). A
    kernel of its own, so that the step's loop holds no recording code (no speed change measured)."""
    for j in range(3):
        r = ra + j
        z = zp[j]
        sdd, l, rz, _, natural, _ = _sddot(table, r, z, lp, law, l_min, l_max, NATURAL)
        jz = _dsdd(table, r, z, lp, law, l_min, l_max, NATURAL, natural)
        rec[r, RC_DZETA] = zt_p[j]
        rec[r, RC_DSDD] = jz
        rec[r, RC_DRZ] = (table[r, C_DL] * jz + 2.0 * table[r, C_AL]) * zt_p[j]
        rx = table[r, C_RX1] * sdd + table[r, C_RX2] * 2.0 * z
        rzr = rz.real
        if rzr < min_rz:
            min_rz = rzr
        if rzr > 0.0:
            fric = abs(rx.real / rzr)
            if fric > max_fric:
                max_fric = fric
        for jj in range(5):
            tq = abs((table[r, C_TQ1 + jj] * sdd + table[r, C_TQ2 + jj] * 2.0 * z
                      + table[r, C_TQ0 + jj]).real)
            if tq > max_tq:
                max_tq = tq
        if l.real < l_lo:
            l_lo = l.real
        if l.real > l_hi:
            l_hi = l.real
        rec[r, RC_S] = table[r, C_S]
        rec[r, RC_SDOT] = np.sqrt(2.0 * z)
        rec[r, RC_SDDOT] = sdd
        rec[r, RC_COP] = l
        rec[r, RC_RZ] = rz
        rec[r, RC_RX] = rx
    return min_rz, max_fric, max_tq, l_lo, l_hi
