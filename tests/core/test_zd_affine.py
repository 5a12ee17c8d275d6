"""Law 1's corrected stretch in closed form (copwalk.core.zd_affine) against the RK4 step it replaces
(RoughMap._seg on the corrected path's table), on the reduced rough-ground map's own landings."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.core import status
from copwalk.core import zd_affine as za
from copwalk.problem import Problem
from copwalk.problem.rough import RoughMap, _points
from copwalk.problem.rough_affine import AffineStretch

BASE = ["mfpt.model=reduced", "control.correction=bezier", "terrain.distribution=normal", "terrain.sigma=0.006"]
KINKS = ["cop.profile=table", "cop.s=[0, 0.15, 0.35, 1]", "cop.l=[-0.06, -0.025, 0.04, 0.18]"]
HEIGHTS = (-0.012, 0.0, 0.012)
REF_ROUNDING = 1e-14  # the RK4 reference's own round-off on 4000-8000 intervals
BAND = 1e-9  # relative: the RK4 step's thresholds lie within this of the exact ones (measured <= 5.7e-10)


def _map(*sets, grid=None):
    rm = RoughMap(Problem.from_config(load_config(None, BASE + list(sets))), closed_form=False)
    if grid is not None:  # the corrected stretch on `grid` intervals per unit (the reference)
        keep, rm.grid = rm.grid, grid
        rm.corr_knots = np.ascontiguousarray(rm._knots(0.0, rm.s_c))
        rm.grid = keep
        rm.corr_pts = _points(rm.corr_knots)
    return rm


@pytest.fixture(scope="module")
def maps():
    out = {mu: _map(*(["terrain.friction=0.7"] if mu else [])) for mu in (None, 0.7)}
    out["fine"] = _map(grid=4000)
    return out


def _rk4(rm, h, z):
    L = rm.landing(h)
    return rm._seg(L.corr, L.corr_coeffs, z, True)


def _change_points(rec, zs):
    """(zeta0, code below, code above) where the closed form's verdict changes, by bisection."""
    codes = [za.verdict(rec, z)[0] for z in zs]
    out = []
    for i in range(len(zs) - 1):
        if codes[i] != codes[i + 1]:
            a, b = zs[i], zs[i + 1]
            for _ in range(80):
                m = 0.5 * (a + b)
                a, b = (m, b) if za.verdict(rec, m)[0] == codes[i] else (a, m)
            out.append((0.5 * (a + b), codes[i], codes[i + 1]))
    return out


@pytest.mark.parametrize("mu", [None, 0.7])
def test_codes_are_the_rk4_steps_off_a_band_at_each_threshold(maps, mu):
    rm = maps[mu]
    aff = AffineStretch(rm)
    zs = np.geomspace(1e-3, 40.0, 120)
    seen = set()
    for h in HEIGHTS:
        rec = aff.record(*_stretch(rm.landing(h)))
        assert rec[za.H_OK] == 1.0
        cps = _change_points(rec, zs)
        for z in zs:
            c_aff, z_aff = aff.seg(rec, z)
            c_rk, z_rk = _rk4(rm, h, z)
            seen.add(c_aff)
            if min(abs(z - cp) / cp for cp, _, _ in cps) > BAND:
                assert c_aff == c_rk, (h, z)
            if c_aff == status.COMPLETED:  # RK4 on 500 intervals per unit is 1e-11 (1e-10 near a fall) off
                z_ref = _rk4(maps["fine"], h, z)[1]
                assert abs(z_aff - z_ref) <= 1e-12 * z_ref
            else:
                assert np.isnan(z_aff)
        for cp, below, above in cps:  # either side of each threshold, just outside the band
            assert _rk4(rm, h, cp * (1 - BAND))[0] == below
            assert _rk4(rm, h, cp * (1 + BAND))[0] == above
    want = {status.COMPLETED, status.FELL_BACK, status.TOOK_OFF} | ({status.SLIPPED} if mu else set())
    assert seen == want


def test_thresholds_are_the_continuous_ones():
    """A finer RK4 grid moves its thresholds onto the closed form's (fell back: zeta's minimum; took off:
    R_z's, inside an interval): 4000 intervals per unit agree to 1e-11, 500 only to ~1e-9."""
    fine = _map(grid=4000)
    rec = AffineStretch(fine).record(*_stretch(fine.landing(0.012)))
    cps = _change_points(rec, np.geomspace(1e-3, 40.0, 60))
    assert {(b, a) for _, b, a in cps} == {(status.FELL_BACK, status.COMPLETED), (status.COMPLETED, status.TOOK_OFF)}
    for cp, below, above in cps:
        assert _rk4(fine, 0.012, cp * (1 - 1e-11))[0] == below
        assert _rk4(fine, 0.012, cp * (1 + 1e-11))[0] == above


def test_zeta_is_the_fine_rk4s_within_the_estimate():
    """zeta(s_c) against RK4 on 4000 and 8000 intervals per unit (Richardson: the reference to ~1e-16); the
    estimate bounds the error whether truncation (few nodes) or rounding (the default) dominates it."""
    rm = _map()
    refs = [_map(grid=4000), _map(grid=8000)]
    for h in (-0.012, 0.012):
        L = rm.landing(h)
        for z in (0.5, 3.0):
            r4, r8 = (_rk4(m, h, z)[1] for m in refs)
            ref = r8 + (r8 - r4) / 15.0
            for n in (14, 18, 24, za.N_NODES):
                rec = AffineStretch(rm, n).record(*_stretch(L))
                code, zeta = za.verdict(rec, z)
                assert code == status.COMPLETED
                err = abs(zeta - ref) / ref
                if n < za.N_NODES:  # truncation dominates: the estimate bounds it
                    assert err <= za.zeta_error(rec, z), (h, z, n)
                else:  # both at round-off: the reference's (RK4's sum over 8000 steps) is ~1e-14
                    assert err <= za.zeta_error(rec, z) + REF_ROUNDING, (h, z, n)
                best = AffineStretch(rm, 48).record(*_stretch(L))
                for k in (za.H_LO, za.H_HI):  # the survivable bounds within the interpolants' estimate
                    assert abs(rec[k] - best[k]) <= rec[za.H_ERR_T] * best[k], (h, n, k)
                if n == za.N_NODES:
                    assert abs(zeta - r4) <= 1e-12 * r4
                    assert za.zeta_error(rec, z) < 3e-14


def test_breaks_of_ld_cut_the_pieces():
    """l^d with kinks inside [0, s_c]: one Chebyshev piece per smooth stretch matches the RK4 step; the
    stretch as one piece would not, and its estimate says so."""
    rm = _map(*KINKS)
    fine = _map(*KINKS, grid=4000)
    aff = AffineStretch(rm)
    assert aff.grid.half.shape[0] == 3
    whole = za.affine_grid(rm.corr_knots, [], za.N_NODES)
    for h in (-0.008, 0.008):
        L = rm.landing(h)
        rec = aff.record(*_stretch(L))
        assert rec[za.H_OK] == 1.0
        bad = np.empty(za.record_size(whole))
        za.path_record(whole, rm.p, L.corr_coeffs, rm.cop, rm.lp, rm.mu, bad)
        for z in (0.5, 3.0):
            ref = _rk4(fine, h, z)[1]
            assert abs(aff.seg(rec, z)[1] - ref) <= 1e-12 * ref
            err_bad = abs(za.verdict(bad, z)[1] - ref) / ref
            assert err_bad > 1e-9 and za.zeta_error(bad, z) > 1e-9
        assert bad[za.H_OK] == 0.0
        for z in np.geomspace(1e-2, 20.0, 40):
            assert aff.seg(rec, z)[0] == _rk4(rm, h, z)[0] or min(
                abs(z - cp) / cp for cp, _, _ in _change_points(rec, np.geomspace(1e-2, 20.0, 40))) <= BAND


def _stretch(L):
    """(the corrected path, the stretch's end) of a Landing: AffineStretch.record's arguments."""
    return L.corr_coeffs, L.s_end2


def _record(n, fb, lo, hi, mu=np.inf, p0=1.0, q0=0.0):
    """A hand-made record: n intervals with the given bounds."""
    rec = np.zeros(za.H_SIZE + za.N_ARR * n)
    rec[za.H_E], rec[za.H_F], rec[za.H_MU], rec[za.H_N], rec[za.H_P0], rec[za.H_Q0] = 2.0, 0.5, mu, n, p0, q0
    arr = rec[za.H_SIZE:].reshape(za.N_ARR, n)
    arr[za.A_FB], arr[za.A_LO], arr[za.A_HI] = fb, lo, hi
    arr[za.A_CLO] = np.maximum.accumulate(np.maximum(fb, lo))
    arr[za.A_CHI] = np.minimum.accumulate(hi)
    rec[za.H_LO], rec[za.H_HI] = arr[za.A_CLO, -1], arr[za.A_CHI, -1]
    return rec


def test_the_first_failing_interval_decides():
    """Fell back inside an interval first; the first interval whose bounds fail is the answer, whatever
    later ones say; with friction a take-off is SLIPPED unless R_z <= 0 at the first row."""
    fb = np.array([0.1, 0.0, 0.5, 0.0])
    lo = np.array([0.0, 0.3, 0.0, 0.2])
    hi = np.array([9.0, 8.0, 9.0, 7.0])
    rec = _record(4, fb, lo, hi)
    assert za.verdict(rec, 0.6) == (status.COMPLETED, 1.7)
    assert za.verdict(rec, 0.05)[0] == status.FELL_BACK  # interval 0
    assert za.verdict(rec, 0.2)[0] == status.TOOK_OFF  # interval 1's take-off before interval 2's fall
    assert za.verdict(rec, 0.4)[0] == status.FELL_BACK  # interval 2
    assert za.verdict(rec, 7.5)[0] == status.TOOK_OFF  # interval 3
    assert za.verdict(rec, -1.0)[0] == status.FELL_BACK
    slip = _record(4, fb, lo, hi, mu=0.7)
    assert [za.verdict(slip, z)[0] for z in (0.05, 0.2, 0.4, 7.5)] == [1, 10, 1, 10]
    start = _record(4, np.zeros(4), np.array([0.3, 0, 0, 0]), hi, mu=0.7, p0=1.0, q0=-0.3)  # R_z(0) <= 0 below 0.3
    assert za.verdict(start, 0.2)[0] == status.TOOK_OFF
    late = _record(4, np.zeros(4), np.array([0.0, 0.3, 0, 0]), hi, mu=0.7, p0=1.0, q0=-0.3)
    assert za.verdict(late, 0.2)[0] == status.SLIPPED  # the start rule is the first row's only
    # too fast for interval 1, too slow for interval 3: interval 1 decides (a take-off, not 3's fall)
    both = _record(4, np.array([0.0, 0.0, 0.0, 9.5]), np.zeros(4), np.array([9.0, 8.0, 9.0, 9.0]))
    assert za.verdict(both, 8.5)[0] == status.TOOK_OFF
    assert za.verdict(both, 9.2)[0] == status.TOOK_OFF


def test_record_refuses_other_laws():
    rm = RoughMap(Problem.from_config(load_config(None, BASE + ["control.law=2"])))
    with pytest.raises(ValueError, match="law 1"):
        AffineStretch(rm)


def test_the_map_with_the_closed_form_is_the_rk4_maps():
    """The whole transition P(sdot, h) (section to section) with the corrected stretch in closed form:
    the RK4 map's codes and next sdot (the rest of the step is RK4 in both: ~1e-11 apart)."""
    pb = Problem.from_config(load_config(None, BASE + ["terrain.friction=0.7"]))
    rk, aff = RoughMap(pb, closed_form=False), RoughMap(pb)
    L = aff.landing(0.003)  # RoughMap holds law 1's corrected stretch in closed form: no fine table built
    assert rk.affine is None and L.affine is not None and L.affine[za.H_OK] and L.corr.shape[0] == 0
    sd0 = rk.section_sdot(pb.cycle.fixed_point / pb.alpha)
    codes = set()
    for h in np.linspace(-0.014, 0.014, 8):
        for sd in sd0 * np.linspace(0.3, 2.5, 25):
            c1, s1, _ = rk.transition(sd, h)
            c2, s2, _ = aff.transition(sd, h)
            codes.add(c2)
            assert c1 == c2, (h, sd)
            assert (np.isnan(s1) and np.isnan(s2)) or abs(s1 - s2) <= 1e-9 * s1
    assert sum(L.affine is not None for L in aff.cache.values()) >= 8 and status.COMPLETED in codes and len(codes) >= 3


def _stretch_record(rm, coeffs, a, b):
    grid = za.affine_grid(rm._knots(a, b), rm.problem.reference.breaks, za.N_NODES)
    rec = np.empty(za.record_size(grid))
    za.path_record(grid, rm.p, np.ascontiguousarray(coeffs), rm.cop, rm.lp, rm.mu, rec)
    return rec


@pytest.mark.parametrize("a, b", [(0.0, 1.0), (0.5, 1.0), (0.7, 1.0), (0.0, 0.3)])
def test_any_stretch_of_a_path(a, b):
    """Other stretches, as RoughMap's tables of them: the nominal step, where the friction cone is left
    on both faces (R_x of either sign) at mu = 0.3 (from s = 0.7 the face R_x = -mu R_z first), and from
    s = 0.5, where fast steps start with R_z <= 0 (TOOK_OFF, RoughMap's start rule); a corrected stretch cut
    short (a scuff before s_c)."""
    rm = _map("terrain.friction=0.3")
    coeffs = rm.coeffs if b > 0.5 else _map().landing(0.012).corr_coeffs
    table = rm._table(coeffs, a, b)[1]
    rec = _stretch_record(rm, coeffs, a, b)
    assert rec[za.H_OK] == 1.0
    zs = np.geomspace(1e-2, 40.0, 90)
    cps = _change_points(rec, zs)
    seen = set()
    for z in zs:
        c_aff, z_aff = za.verdict(rec, z)
        c_rk, z_rk = rm._seg(table, coeffs, z, True)
        seen.add(c_aff)
        if min(abs(z - cp) / cp for cp, _, _ in cps) > BAND:
            assert c_aff == c_rk, z
        if c_aff == status.COMPLETED:
            assert abs(z_aff - z_rk) <= 1e-9 * z_rk
    for cp, below, above in cps:
        assert rm._seg(table, coeffs, cp * (1 - BAND), True)[0] == below
        assert rm._seg(table, coeffs, cp * (1 + BAND), True)[0] == above
    assert status.COMPLETED in seen and len(seen) >= 3


def _upper(c1, c0):
    """The upper bound on zeta0 of the checks c1 zeta0 + c0 > 0 (those with c1 < 0)."""
    return min((-b / a for a, b in zip(c1, c0) if a < 0), default=np.inf)


def test_each_intervals_bounds_are_the_rows_cone_and_reaction():
    """Per interval, the bound on zeta0 from R_z > 0 and the cone mu R_z - |R_x| > 0 at its rows, against
    R_z and R_x at the rows of two recorded RK4 steps (affine in zeta0: the line through them). From s = 0.7
    at mu = 0.3 the late intervals have R_x < 0: there the face R_x = -mu R_z is the bound."""
    from copwalk.core import zero_dynamics as zd

    rm = _map("terrain.friction=0.3")
    table = rm._table(rm.coeffs, 0.7, 1.0)[1]
    rec = _stretch_record(rm, rm.coeffs, 0.7, 1.0)
    z1 = 0.5 * (rec[za.H_LO] + rec[za.H_HI])
    z2 = 0.9 * z1
    rows = []
    for z in (z1, z2):
        out = rm._run(table, rm.lp, z, rm.l_min, rm.l_max, True, False, rm.p, rm.coeffs, rm.cop)
        assert out[0] == status.COMPLETED
        rows.append(out[9][:, [zd.RC_RZ, zd.RC_RX]])
    slope = (rows[0] - rows[1]) / (z1 - z2)
    icpt = rows[0] - slope * z1
    n = int(rec[za.H_N])
    hi_mine = rec[za.H_SIZE + za.A_HI * n : za.H_SIZE + (za.A_HI + 1) * n]
    mu = 0.3
    faces = 0
    for i in range(n):
        r = slice(3 * i, 3 * i + 3)
        p, q = slope[r, 0], icpt[r, 0]
        u, v = slope[r, 1], icpt[r, 1]
        took_off = _upper(p, q)
        face_pos = _upper(mu * p - u, mu * q - v)  # R_x = mu R_z
        face_neg = _upper(mu * p + u, mu * q + v)  # R_x = -mu R_z
        slip = min(face_pos, face_neg)
        assert hi_mine[i] <= min(took_off, slip) * (1 + 1e-9)  # (R_z's minimum between the rows can only lower it)
        if slip < took_off:  # the cone binds
            assert abs(hi_mine[i] - slip) <= 1e-9 * slip, i
            faces |= 1 if face_pos < face_neg else 2
    assert faces == 3  # both faces bound some interval


def test_a_bounds_maximum_inside_an_interval_is_located():
    """The largest of a bound over an interval whose maximum lies between its rows: the interpolant's
    (here of a known function) to round-off, where the rows alone miss it by ~h^2."""
    import scipy.optimize

    knots = np.linspace(0.0, 1.0, 11)
    grid = za.affine_grid(knots, [], za.N_NODES)
    s = grid.nodes[0]
    t = np.sin(3.0 * s) - (s - 0.437) ** 2  # the bound -Q/P with P = 1

    f = np.zeros((s.shape[0], za.N_FUN))
    f[:, za.F_P] = 1.0
    f[:, za.F_Q] = -t
    f[:, za.F_E] = 1.0
    f[:, za.F_F] = -t
    exact = -scipy.optimize.minimize_scalar(lambda x: -(np.sin(3.0 * x) - (x - 0.437) ** 2), bounds=(0.4, 0.6),
                                            method="bounded", options={"xatol": 1e-12}).fun
    ys = [np.sin(3.0 * x) - (x - 0.437) ** 2 for x in (0.5, 0.55, 0.6)]
    assert exact - max(ys) > 1e-4
    for kind in (0, 1):  # fell back (-F/E) and took off (-Q/P)
        got = za._extremum(grid, 0, f, kind, 1.0, 0.5, 0.1, *ys)
        assert abs(got - exact) <= 1e-14
