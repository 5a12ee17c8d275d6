"""The reduced model on rough ground: the one-step map sdot_{k+1} = P(sdot_k, h) with the post-impact
correction, on the zero-dynamics tables (issue 27).

With ``control.correction = bezier`` the full-order closed loop stays on its reference: after an impact
the reference becomes q^d(s) + q_c(s), which passes through the post-impact state (q+, dq+) with its
velocity, so the tracking error starts at zero and the finite-time controller keeps it there (the
zero dynamics is invariant). The full-order motion of a step is then the zero dynamics of the path it
follows, and one transition of the MFPT chain needs no full-order simulation. Its section is
s = ``mfpt.section`` on the nominal path (``control.blend`` = s_c <= section, so that the state there
is (q^d(s), q^d'(s) sdot), sdot alone); a transition from sdot at the section with the next foothold h
above the stance sole is:

1. the zero dynamics of the nominal path from the section to the landing s*(h), where the swing sole
   meets the ground ahead: the full-order contact guard (:func:`copwalk.core.footing.contact_guard`,
   the sole's heel and toe from the closed loop's own outputs, :func:`copwalk.core.footing.sole_on_path`,
   with the step's edge at ``terrain.edge`` between the footholds), its first crossing from above after
   it has been above (armed), the path extended past s = 1 as the full-order model does; what the
   touch-down is (:func:`copwalk.core.footing.touchdown_code`: a landing, STUBBED at the step's face,
   SCUFF short of the edge; and the control vector's K_SCUFF_S phase rule, off by default); none
   before ``MISSED_S``: a missed guard;
2. the model's impact (12) at (q^d(s*), q^d'(s*) sdot-) by the full-order reset itself
   (:func:`copwalk.core.resets.impact_restart`, sdot+ by ``sim.restart``) and its impulse checked as
   the full-order landing is (:func:`copwalk.core.footing.landing_code`: IMPOSSIBLE_IMPACT unless
   I_z > 0 and |I_x| <= mu I_z): dq+, sdot+ and the impulse are linear in sdot-, so sdot+ = ratio(h)
   sdot-, dq+/sdot+ and the impulse's verdict depend on h alone;
3. the correction q_c = sum_{k<=4} b_k B_k^4(s/s_c) on [0, s_c] (b_0 = e_0 = q+ - q^d(0),
   b_1 = e_0 + (s_c/4) e_1, e_1 = dq+/sdot+ - q^d'(0), b_2 = b_3 = b_4 = 0): a polynomial in s, so the
   corrected path's coefficients are the nominal ones plus q_c's, and its table is
   :func:`copwalk.core.zd_table.build_table`'s on them; the zero dynamics over it, then over the
   nominal path from s_c to the section. The swing foot is checked against the next foothold (its
   height 0 above the new stance sole) on the way, as the full-order guard does (a scuff).

Everything of a height h that does not depend on sdot (s*, the ratio, the corrected table) is kept
per h (:attr:`RoughMap.cache_size` heights): the chain asks the same strata in every bin, and its
edge bisections mostly the same heights. The zero-dynamics step decides fell back, took off
(R_z <= 0 on the reduced motion) and the law's own outcomes; the codes are the full-order ones. With
a friction limit (``terrain.friction`` = mu) the stance foot's cone is the full-order slip guard
mu R_z - |R_x| at the table's rows of the recorded step (R_x, R_z of the reduced motion): SLIPPED at the
first row outside it, and in place of TOOK_OFF (the slip guard is <= mu R_z, so it reaches 0 first),
except where a step starts with R_z <= 0 (the full-order loop reads the guards there in their order,
took off first). A second touch-down on level ground before the section (the full-order loop lands
there, a short step) is a SCUFF, as :func:`copwalk.analysis.mfpt.transition` labels it. The
tables are on the grid of ``analysis.grid`` intervals per unit of s, the nominal problem's knots.
The model is the controller's (``pc``): with a plant error the reduced map is not the plant's motion.

**Batches.** :meth:`RoughMap.transitions` is :meth:`RoughMap.transition` elementwise, bit for bit
(``transition`` is the batch of one): grouped by height, each distinct height's landing once, then all
its sdots at once through the tail, the impact's ratio, the corrected stretch and the nominal one after
it, by the zero dynamics' batch entry (the same step as one call's); with a friction limit the slip rule
reads each step's recorded rows, one sdot at a time. The step from the section is kept per sdot (the
chain's bins are fixed centres). A height's landing, everything of it but its tables, is one compiled
call (:func:`copwalk.core.rough_landing.landing_kernel`, Brent's root in scipy's arithmetic: s* bit for
bit); :meth:`RoughMap.zd_corrected` is the one place where the corrected stretch's zero dynamics is
prepared per height (its table, whatever sdot).

**Law 1's corrected stretch in closed form.** For a law whose zero dynamics is affine in zeta (law 1,
the CoP held at l^d: ``LF_AFFINE`` and ``LF_TRACKS_COP``), a height's corrected stretch is one record
(:class:`copwalk.problem.rough_affine.AffineStretch`, :func:`copwalk.core.zd_affine.path_record`: the
table at 48 Chebyshev nodes of each smooth piece, zeta(s_c) = E zeta+ + F by spectral quadrature, and
per interval of the fine grid the zeta+ that pass every check there) and each transition one verdict
(:func:`copwalk.core.zd_affine.verdict`): the same codes as the RK4 step over the fine table but
within the RK4's own ~1e-10 of each threshold, zeta(s_c) to 1e-13 (tests/core/test_zd_affine.py). Where
the record on 48 nodes is not exact (``H_OK`` 0: its error estimates above 1e-12, on the strongly bent
corrected paths of far footholds) it is made on 96; the fine table is built only where that is not exact either
(or a denominator vanishes, or a toe row). Other laws run RK4 over the fine table, law 2's from 24 Chebyshev nodes
(``rough_cheb.ChebTable``: exact above its 1e-12 estimate; its switches' rows from the same interpolant), batched
as law 1's. Richardson's
extrapolation on two coarser grids was measured and not kept: the chain's edge bisections put about
half of its transitions near a failure, where the fine table decides, so it cost more than it saved
(docs/robustness.md, "Speed, the stage before").

**Law 1's batch compiled.** Where the closed form holds and the section is s_c, :meth:`RoughMap.transitions`
hands every height group of a batch to one compiled call (:func:`copwalk.core.rough_groups.affine_groups`:
the landing kernel, the tail's 2-knot table and its step, the ratio, the record on 48 nodes or 96, each
sdot's verdict; the steps from the section as arrays, :func:`copwalk.problem.rough_parts.section_rows`), the
kernels the Python path calls in its order, so bit for bit the same (tests/problem/test_rough_groups.py); the
groups it leaves (a
record exact on neither grid, a scuff on the corrected stretch, a failed landing root) go the Python path
(:meth:`RoughMap._group`), which ``transition`` always takes. The landing's guard on the corrected stretch is
evaluated only where its sign is not proven by a bound on the swing sole's rate
(:func:`copwalk.core.rough_landing.level_crossing`): the same first crossing on the samples.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from copwalk.core import closed_loop as cl
from copwalk.core import status
from copwalk.core import zd_affine as za
from copwalk.core import zd_table as zt
from copwalk.core import zero_dynamics as zd
from copwalk.core.biped import swing_heights
from copwalk.core.correction import C_ON
from copwalk.core.cl_laws import tag_of
from copwalk.core import rough_groups as rg
from copwalk.core import rough_landing as rl
from copwalk.core import zd_laws
from copwalk.core.footing import contact_guards, sole_on_path
from copwalk.problem import ProblemError
from copwalk.problem.rough_affine import AffineStretch
from copwalk.problem.rough_cheb import ChebTable
from copwalk.problem.rough_parts import (_POWERS, Landing, _check_root, _points, corrected_coeffs,  # noqa: F401
                                         correction_coeffs, refusal_of, section_rows)

MISSED_S = 1.2
KNOT_TOL = 1e-12  # knots closer than this are one
GUARD_XTOL = 1e-15  # s, the landing's root
RTOL = 4 * np.finfo(float).eps  # the landing's root, relative
CACHE_SIZE = 256  # heights kept (a corrected table is ~0.2 MB at 500 intervals)
SECTION_CACHE_SIZE = 4096  # sdots whose step from the section is kept (~3 kB each)


class RoughMap:
    """The reduced one-step map P(sdot, h) of a problem at its section; ``transition(sdot, h)`` has the
    signature of :func:`copwalk.analysis.mfpt.transition` (code, next sdot, tracking error: 0, the model
    is on its path)."""

    def __init__(self, problem, section: float | None = None, grid: int | None = None,
                 cache_size: int = CACHE_SIZE, closed_form: bool = True):
        cfg = problem.config
        refusal = refusal_of(cfg, section)
        if refusal:
            raise ProblemError(cfg.source, *refusal)
        self.problem = problem
        self.section = float(cfg.mfpt.section if section is None else section)
        self.s_c = float(cfg.control.blend)
        self.grid = int(grid or cfg.analysis.grid)
        ref = problem.reference
        self.p = np.ascontiguousarray(problem.pc)
        self.coeffs = np.ascontiguousarray(ref.coeffs)
        self.cop = problem.cop
        self.lp = problem.lp
        self.l_min, self.l_max = problem.zero_dynamics().l_min, problem.zero_dynamics().l_max
        self.impact_h = float(np.real(ref.impact_height))
        self.restart = float(problem.restart)
        self.d1_0 = ref.point(0.0)[1]
        self.q_0 = ref.point(0.0)[0]
        self._run = zd_laws.law_entries(self.lp).run
        self._batch = zd_laws.law_entries(self.lp).batch
        # the full-order guards' control vector, without the correction (the path given is the reference)
        self.ctrl = np.ascontiguousarray(problem.ctrl, float).copy()
        self.ctrl[cl.K_CORR + C_ON] = 0.0
        self.cl_lp = np.ascontiguousarray(problem.closed_loop_lp)
        self.mu = float(self.ctrl[cl.K_MU])
        self._tag = tag_of(self.cl_lp)  # looked up once: the landing calls the closed loop some ten times a height
        # one-point scratch of the landing's root (Brent's iterates: some tens of calls a height)
        self._s1, self._aux1, self._g1 = np.empty(1), np.empty((1, cl.N_AUX)), np.empty(1)
        self.post_knots, self.post = self._table(self.coeffs, self.section, MISSED_S)
        self.mid_knots, self.mid = self._table(self.coeffs, self.s_c, self.section)
        self.pre_knots, self.pre = self._table(self.coeffs, 0.0, self.section)
        # the corrected stretch's knots and table points, the same for every height (h-independent)
        self.corr_knots = np.ascontiguousarray(self._knots(0.0, self.s_c))
        self.corr_pts = _points(self.corr_knots)
        self.post_soles = self._soles(self.coeffs, self.post_knots)  # h-independent: once
        self.mid_heights = self._heights(self.coeffs, self.s_c, self.section)
        # the landing kernel's nominal guard after s_c (none when the section is s_c)
        self._mid_s, self._mid_g = (self.mid_heights if self.section > self.s_c else (np.empty(0), np.empty(0)))
        self._sc_pow = self.s_c ** _POWERS
        self._sections: OrderedDict[float, tuple] = OrderedDict()  # sdot -> its step from the section
        self.section_cache_size = SECTION_CACHE_SIZE
        self.cache: OrderedDict[float, Landing] = OrderedDict()
        self.cache_size = int(cache_size)
        # law 1's corrected stretch in closed form (the module's docstring); None (or closed_form=False, the
        # RK4 step over the fine table the closed form is tested against): RK4 over the fine table
        self.affine = AffineStretch(self, 48, refine=1) if closed_form and AffineStretch.holds(self.lp) else None
        self.cheb = ChebTable.of(self) if closed_form and self.affine is None else None  # other laws' (rough_cheb)
        # the batch in one compiled call (law 1's rough_groups, law 2's rough_cheb_groups) where the section is s_c
        self._ctx = None
        if self.section == self.s_c and (self.affine is not None and self._run is zd_laws._run_track
                                         or self.cheb is not None and self._run is zd_laws._run_monitor):
            scal = np.empty(rg.N_SCAL)
            scal[[rg.S_C, rg.S_SECTION, rg.S_RESTART, rg.S_MISSED, rg.S_XTOL, rg.S_RTOL, rg.S_LMIN, rg.S_LMAX, rg.S_MU,
                  rg.S_KNOT_TOL]] = (self.s_c, self.section, self.restart, MISSED_S, GUARD_XTOL, RTOL, self.l_min,
                                     self.l_max, self.mu, KNOT_TOL)
            f = np.ascontiguousarray
            self._ctx = rg.RoughCtx(self.p, self.coeffs, self.cop, self.cl_lp, self.ctrl, self.lp, self.post_knots,
                                    self.post, self.post_soles, self.corr_knots, f(self._mid_s, float),
                                    f(self._mid_g, float), f(self.q_0, float), f(self.d1_0, float),
                                    f(self._sc_pow, float), scal)
        self._sec_rows: dict[float, int] = {}  # sdot -> its row of the steps from the section (the compiled batch's)
        self._sec = None

    # ---- tables -----------------------------------------------------------------------------------
    def _knots(self, a: float, b: float, grid: int | None = None) -> np.ndarray:
        """The nominal grid's knots k / grid and l^d's breaks inside (a, b), with a and b."""
        grid = self.grid if grid is None else grid
        k = np.arange(math.floor(a * grid), math.ceil(b * grid) + 1) / grid
        breaks = np.asarray(self.problem.reference.breaks, float)
        inner = np.concatenate([k, breaks])
        inner = inner[(inner > a + KNOT_TOL) & (inner < b - KNOT_TOL)]
        return np.unique(np.concatenate([[a], inner, [b]]))

    def _build(self, coeffs: np.ndarray, knots: np.ndarray, pts: np.ndarray | None = None) -> np.ndarray:
        if pts is None:
            pts = _points(knots)
        return zt.build_table(self.p, coeffs, self.cop, self.lp, pts)

    def _table(self, coeffs, a, b):
        knots = self._knots(a, b)
        return knots, self._build(coeffs, knots)

    def _upto(self, knots: np.ndarray, coeffs: np.ndarray, b: float) -> tuple[int, np.ndarray]:
        """(rows of the table on ``knots`` up to the last knot <= b, the rows of the rest up to b)."""
        j = int(np.searchsorted(knots, b + KNOT_TOL, side="right")) - 1
        if b - knots[j] <= KNOT_TOL:
            return 3 * j, np.zeros((0, zt.N_COLS))
        return 3 * j, self._build(coeffs, np.array([knots[j], b]))

    # ---- the swing foot against a foothold (the full-order impact guard) ----------------------------
    def _heights(self, coeffs, a, b):
        """(s, swing-foot height) at the grid's knots of [a, b] on ``coeffs`` (the full-order guard
        looks at its integrator's accepted points, some tens a step)."""
        s = np.ascontiguousarray(self._knots(a, b))
        g = np.empty(s.shape[0])
        swing_heights(self.p, coeffs, s, g)
        return s, g

    def _soles(self, coeffs, s):
        """The closed loop's outputs (the swing sole among them) at q^d(s) for each s."""
        s = np.ascontiguousarray(s, float)
        out = np.empty((s.shape[0], cl.N_AUX))
        sole_on_path(self.p, coeffs, self.cop, self.cl_lp, self.ctrl, s, out, self._tag)
        return out

    def _guard(self, coeffs, s, ground, soles=None):
        """The full-order contact guard at q^d(s) for the ground ``ground`` ahead (on level ground,
        ground 0, :func:`copwalk.core.footing.contact_guard` is the swing height less the impact
        height: from :func:`swing_heights`, the same model terms, without the rest of the loop)."""
        s = np.ascontiguousarray(s, float)
        g = np.empty(s.shape[0])
        if ground == 0.0 and soles is None:
            swing_heights(self.p, coeffs, s, g)
            return g - self.ctrl[cl.K_IMPACT_H]
        contact_guards(self._soles(coeffs, s) if soles is None else soles, self.ctrl, float(ground), g)
        return g

    def _guard_at(self, coeffs, x, ground) -> float:
        """:meth:`_guard` at one s (Brent's objective, :func:`copwalk.core.rough_landing.guard_at`)."""
        return float(rl.guard_at(self.p, coeffs, self.cop, self.cl_lp, self.ctrl, self._tag, float(x), float(ground),
                                 self._s1, self._aux1, self._g1))

    def _piece(self, coeffs, a, b, ground):
        s = np.ascontiguousarray(self._knots(a, b))
        return coeffs, s, self._guard(coeffs, s, ground), ground

    def _guard_crossing(self, pieces):
        """First s where the contact guard crosses from > 0 to <= 0 after having been > 0 (armed, as the
        full-order guard), along ``pieces`` [(coeffs, s, guard values, ground)] of path in turn
        (:meth:`_piece`); None if none. On the samples, then Brent's root between two
        (:func:`copwalk.core.rough_landing.crossing`, the landing's own)."""
        armed = False
        for coeffs, s, g, ground in pieces:
            found, x, armed, flag = rl.crossing(self.p, np.ascontiguousarray(coeffs), self.cop, self.cl_lp, self.ctrl,
                                                self._tag, np.ascontiguousarray(s, float),
                                                np.ascontiguousarray(g, float), float(ground), armed, GUARD_XTOL, RTOL)
            _check_root(flag, x)
            if found:
                return float(x)
        return None

    def landing(self, h: float) -> Landing:
        h = float(h)
        hit = self.cache.get(h)
        if hit is not None:
            self.cache.move_to_end(h)
            return hit
        out = self._landing(h)
        self.cache[h] = out
        if len(self.cache) > self.cache_size:
            self.cache.popitem(last=False)
        return out

    def _landing(self, h: float) -> Landing:
        """What h fixes: :func:`copwalk.core.rough_landing.landing_kernel` (one call), then the tables."""
        cc = np.empty((5, max(self.coeffs.shape[1], 5)))
        out = rl.landing_kernel(self.p, self.coeffs, self.cop, self.cl_lp, self.ctrl, self._tag, h, self.post_knots,
                                self.post_soles, self.corr_knots, self._mid_s, self._mid_g, self.q_0, self.d1_0,
                                self._sc_pow, self.s_c, self.section, self.restart, MISSED_S, GUARD_XTOL, RTOL, cc)
        _check_root(int(out[rl.LD_FLAG]), float(out[rl.LD_FLAG_S]))
        code, s_star, ratio = int(out[rl.LD_CODE]), float(out[rl.LD_S]), float(out[rl.LD_RATIO])
        code2, s_end2 = int(out[rl.LD_CODE2]), float(out[rl.LD_S2])
        rows, tail = self._upto(self.post_knots, self.coeffs, s_star)
        empty = np.zeros((0, zt.N_COLS))
        if code != status.COMPLETED:
            return Landing(code, s_star, rows, tail, math.nan, 0, math.nan, empty, self.coeffs, None)
        if code2 == status.FELL_BACK:
            return Landing(status.COMPLETED, s_star, rows, tail, ratio, status.FELL_BACK, 0.0, empty, self.coeffs, None)
        corr, record, path = self.zd_corrected(cc, s_end2)
        mid = self._upto(self.mid_knots, self.coeffs, s_end2) if s_end2 > self.s_c else None
        return Landing(status.COMPLETED, s_star, rows, tail, ratio, code2, s_end2, corr, cc, mid, record, path)

    def zd_corrected(self, cc: np.ndarray, s_end: float) -> tuple[np.ndarray, np.ndarray | None, object]:
        """The corrected path ``cc``'s zero dynamics over [0, min(s_c, s_end)] (s_end < s_c: a scuff on the
        corrected stretch), the one per-height computation whatever sdot: (an empty table, law 1's closed-form
        record, None) where :attr:`affine` holds exactly there, else (the table on the grid, None, the ChebRows
        of an interpolated table, its step's rows between table points, or None: the path's own)."""
        if self.affine is not None:
            record = self.affine.record(cc, s_end)
            if record[za.H_OK]:
                return np.zeros((0, zt.N_COLS)), record, None
        if s_end >= self.s_c:
            got = None if self.cheb is None else self.cheb.table(cc)
            return (got[0], None, got[1]) if got else (self._build(cc, self.corr_knots, self.corr_pts), None, None)
        return self._table(cc, 0.0, s_end)[1], None, None

    # ---- the map ------------------------------------------------------------------------------------
    def _slip(self, rec, code, start) -> int:
        """The friction cone's verdict on a recorded step (``rec``, rows reached) that ended with ``code``:
        status.SLIPPED at the first row where mu R_z - |R_x| <= 0, or for a take-off (the slip guard
        reaches 0 no later than R_z); ``code`` where the cone holds, or where the step (``start``: the
        table begins a step) starts with R_z <= 0, a take-off the full-order loop reads first."""
        return int(rg.slip_code(np.ascontiguousarray(rec, float), int(code), bool(start), self.mu))

    def _seg(self, table, coeffs, zeta, start=False):
        """(code, zeta at the end) of the zero dynamics over ``table`` from zeta (no rows: unchanged)."""
        if table.shape[0] == 0:
            return status.COMPLETED, zeta
        if self.mu == math.inf:
            code, _, z1, *_ = self._run(table, self.lp, zeta, self.l_min, self.l_max, False, False, self.p, coeffs,
                                        self.cop)
            return int(code), float(z1)
        code, _, z1, _, _, _, _, _, _, rec, _, _ = self._run(table, self.lp, zeta, self.l_min, self.l_max, True, False,
                                                             self.p, coeffs, self.cop)
        return self._slip(rec, int(code), start), float(z1)

    def transition(self, sdot: float, h: float) -> tuple[int, float, float]:
        """(outcome code, sdot at the next section, 0.0) from the nominal path at the section with ``sdot``,
        through the landing on a foothold h above the stance sole: :meth:`transitions` of one."""
        codes, nxt, errs = self._group(self.landing(h), [float(sdot)])
        return codes[0], nxt[0], errs[0]

    def transitions(self, sdots, hs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`transition` elementwise over ``sdots`` and ``hs`` (1-d, one length): (codes int64,
        next sdots, errors), bit for bit :meth:`transition`'s. Grouped by height: each distinct height's
        landing once, then all its sdots at once through every stretch (the zero dynamics' batch entry)."""
        sdots = np.ascontiguousarray(sdots, dtype=float).ravel()
        hs = np.ascontiguousarray(hs, dtype=float).ravel()
        if sdots.shape != hs.shape:
            raise ValueError(f"transitions: {sdots.shape[0]} sdots for {hs.shape[0]} heights")
        n = sdots.shape[0]
        codes = np.empty(n, dtype=np.int64)
        nxt = np.empty(n)
        errs = np.empty(n)
        if n == 0:
            return codes, nxt, errs
        order = np.argsort(hs, kind="stable")
        sorted_h = hs[order]
        # group starts: where the sorted height changes (-0.0 and 0.0 are one height, as in the cache)
        new = np.empty(n, dtype=bool)
        new[0] = True
        np.not_equal(sorted_h[1:], sorted_h[:-1], out=new[1:])
        starts = np.flatnonzero(new)
        ends = np.append(starts[1:], n)
        todo = zip(starts.tolist(), ends.tolist())
        if self._ctx is not None:
            todo = self._compiled_groups(sdots, order, sorted_h, starts, codes, nxt, errs)
        for a, b in todo:
            idx = order[a:b]
            c, x, e = self._group(self.landing(sorted_h[a]), sdots[idx].tolist())
            codes[idx] = c
            nxt[idx] = x
            errs[idx] = e
        return codes, nxt, errs

    def _compiled_groups(self, sdots, order, sorted_h, starts, codes, nxt, errs) -> list:
        """The groups of a batch by :func:`copwalk.core.rough_groups.affine_groups` (law 2: ChebTable.groups), in
        place; returns the (start, end) of those it leaves to :meth:`_group`."""
        n = sdots.shape[0]
        uniq, inv = np.unique(sdots, return_inverse=True)
        if len(self._sec_rows) + uniq.shape[0] > self.section_cache_size:
            self._sec_rows.clear()
        rows = section_rows(self, uniq)
        bounds = np.append(starts, n).astype(np.int64)
        batch = rg.GroupBatch(sorted_h[starts], order.astype(np.int64), bounds, rows[inv.ravel()], sdots)
        out = rg.GroupOut(codes, nxt, errs, np.zeros(starts.shape[0], dtype=np.int64))
        if self.affine is None:  # law 2's (rough_cheb)
            self.cheb.groups(self._ctx, self._tag, batch, self._sec, out)
        else:
            rg.affine_groups(self._ctx, self._tag, self.affine.grid, self.affine.finer.grid, batch, self._sec, out)
        left = np.flatnonzero(out.done == 0)
        return [(int(bounds[g]), int(bounds[g + 1])) for g in left.tolist()]

    def _group(self, L: Landing, sdots: list) -> tuple[list, list, list]:
        """(codes, next sdots, errors) of ``sdots`` through one height's landing ``L`` (lists: no arrays)."""
        n = len(sdots)
        codes, zeta = [0] * n, [0.0] * n
        for i, sd in enumerate(sdots):
            codes[i], zeta[i] = self._from_section(sd, L.rows)
        self._segs(L.tail, self.coeffs, zeta, codes, L.rows == 0)
        alive = [i for i, c in enumerate(codes) if c == status.COMPLETED]
        if L.code != status.COMPLETED or L.code2 == status.FELL_BACK:
            for i in alive:
                codes[i] = L.code if L.code != status.COMPLETED else status.FELL_BACK
        elif alive:
            for i in alive:
                sd_plus = L.ratio * math.sqrt(2.0 * zeta[i])
                zeta[i] = 0.5 * sd_plus * sd_plus
            if L.affine is None:
                self._segs(L.corr, L.corr_step_path, zeta, codes, True, alive)
            else:
                for i in alive:
                    codes[i], zeta[i] = self.affine.seg(L.affine, zeta[i])
            for mid in ((self.mid[: L.mid[0]], L.mid[1]) if L.mid is not None else ()):
                self._segs(mid, self.coeffs, zeta, codes, False)
            if L.code2 != status.COMPLETED:
                codes = [L.code2 if c == status.COMPLETED else c for c in codes]
        nxt = [math.sqrt(2.0 * z) if c == status.COMPLETED else math.nan for c, z in zip(codes, zeta)]
        errs = [0.0 if c == status.COMPLETED else math.nan for c in codes]
        return codes, nxt, errs

    def _segs(self, table, coeffs, zeta: list, codes: list, start, live: list | None = None) -> None:
        """:meth:`_seg` on each zeta whose code is COMPLETED (or at ``live``), in place (codes and zeta):
        without a friction limit all at once by the zero dynamics' batch entry (the same step as
        :meth:`_seg`'s, whose answers tests/problem/test_rough_batch.py checks bit for bit)."""
        if table.shape[0] == 0:
            return
        if live is None:
            live = [i for i, c in enumerate(codes) if c == status.COMPLETED]
        if self.mu == math.inf and len(live) > 1:  # (one: the step itself, no batch's arrays)
            z0 = np.array([zeta[i] for i in live])
            m = z0.shape[0]
            c, s_ev, z1, dur = np.empty(m, dtype=np.int64), np.empty(m), np.empty(m), np.empty(m)
            self._batch(table, self.lp, z0, self.l_min, self.l_max, self.p, coeffs, self.cop, c, s_ev, z1, dur,
                        np.empty((m, 0)))
            for i, ci, zi in zip(live, c.tolist(), z1.tolist()):
                codes[i], zeta[i] = ci, zi
            return
        for i in live:
            codes[i], zeta[i] = self._seg(table, coeffs, zeta[i], start)

    def _from_section(self, sdot: float, rows: int) -> tuple[int, float]:
        """(code, zeta) of the nominal zero dynamics from the section with ``sdot`` over the first
        ``rows`` rows of the table to MISSED_S: one recorded step per sdot (kept per sdot, the last
        :attr:`section_cache_size`: the chain's bins are fixed centres), read at the knot (the same
        intervals as a step over those rows alone, zeta through sdot = sqrt(2 zeta) to round-off)."""
        hit = self._sections.get(sdot)
        if hit is None:
            hit = self._sections[sdot] = self._section_step(sdot)
            if len(self._sections) > self.section_cache_size:
                self._sections.popitem(last=False)
        code, done, zetas, slip = hit
        c, z = rg.from_section(code, done, -1 if slip is None else slip, zetas, float(sdot), int(rows))
        return int(c), float(z)

    def _section_step(self, sdot: float) -> tuple:
        """(code, intervals completed, zeta at their ends, first slip row) of the recorded step from the
        section with ``sdot``."""
        code, s_ev, _, _, _, _, _, _, _, rec, _, _ = self._run(self.post, self.lp, 0.5 * sdot * sdot, self.l_min,
                                                               self.l_max, True, False, self.p, self.coeffs, self.cop)
        sd = rec[2::3, zd.RC_SDOT]
        if code == status.COMPLETED:
            done = len(sd)
        else:  # the intervals that ended before the event (a take-off is found after its interval's rows)
            done = int(np.count_nonzero(np.isfinite(sd) & (rec[2::3, zd.RC_S] < s_ev)))
        slip = self._first_slip(rec[: 3 * done]) if self.mu < math.inf else None
        if slip is None and self.mu < math.inf and code != status.COMPLETED:
            code = self._slip(rec[: 3 * max(done, 1)], int(code), True)
        return int(code), done, 0.5 * sd[:done] ** 2, slip

    def _first_slip(self, rec) -> int | None:
        """The first row of a recorded step from the section outside the friction cone (None: none, or the
        step starts with R_z <= 0, a take-off)."""
        rz = rec[:, zd.RC_RZ]
        if rz.shape[0] and rz[0] <= 0.0:
            return None
        out = np.flatnonzero(self.mu * rz - np.abs(rec[:, zd.RC_RX]) <= 0.0)
        return int(out[0]) if out.size else None

    def one_step(self, sdot: float, h: float) -> tuple[int, float]:
        code, sd, _ = self.transition(sdot, h)
        return code, sd

    def section_sdot(self, sdot0: float) -> float:
        """sdot at the section of a nominal step started at s = 0 with sdot0 (flat ground, on the path)."""
        code, zeta = self._seg(self.pre, self.coeffs, 0.5 * sdot0 * sdot0)
        return math.sqrt(2.0 * zeta) if code == status.COMPLETED else math.nan
