"""The toe-rotation sub-phase in the reduced model (docs/toe-rotation.md): the sub-phase contract, the
landing condition, law 1's exact slope and closed form, the zeta-affine rows, an independent
integration of the 1-DoF dynamics in rotation, the flat-foot limit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from copwalk.config import load_config, with_overrides
from copwalk.core import biped as core
from copwalk.core import zd_laws
from copwalk.core.laws import MODE_FREE, MODE_HEEL, MODE_TOE
from copwalk.core import zd_table as zt
from copwalk.core.toe import foot_angle
from copwalk.problem import Problem, ProblemError, phases
from copwalk.problem.reduced import return_map_and_slope, search_cycle

S_R, ANGLE = 0.7, 2.0  # configs/toe-roll.yaml
TOE = f"path.toe_roll={{start: {S_R}, angle: {ANGLE}}}"


def _problem(*overrides):
    return Problem.build(with_overrides(load_config(), [TOE, *overrides]))


@pytest.fixture(scope="module", params=[1, 2], ids=["law1", "law2"])
def toe(request):
    return _problem(f"control.law={request.param}")


# ---- the contract ----------------------------------------------------------------------------------
def test_single_support_is_a_sequence_of_registered_kinds():
    flat = load_config().path
    assert [sp.kind.name for sp in phases.single_support(flat)] == ["flat_foot"]
    path = with_overrides(load_config(), [TOE]).path
    parts = phases.single_support(path)
    assert [(sp.kind.name, sp.start, sp.end) for sp in parts] == [("flat_foot", 0.0, S_R), ("toe_roll", S_R, 1.0)]
    assert [sp.kind.cop_at() for sp in parts] == ["law", "toe"]


def test_a_kind_without_its_hooks_is_refused_and_an_unknown_one_is_an_error():
    class Half(phases.PhaseKind):
        name = "half"
        code = 7.0

        def foot_angle(self, p, path, s):
            return np.zeros((np.size(s), 4))

        def cop_at(self):
            return "law"

        def describe(self, path):
            return "half"

    with pytest.raises(TypeError, match="land"):
        phases.register(Half())
    with pytest.raises(ValueError, match="no sub-phase 'half'"):
        phases.phase_of("half")


def test_toe_roll_on_a_bezier_path_is_refused_with_its_key():
    bez = with_overrides(load_config(), ["path.bezier=[[0,1,2,3],[0,1,2,3],[0,1,2,3],[0,1,2,3],[0,1,2,3]]", TOE])
    with pytest.raises(ProblemError, match="path.toe_roll: a toe roll is built on the four-point path"):
        Problem.build(bez)


# ---- the path --------------------------------------------------------------------------------------
@pytest.mark.parametrize("angle", [0.5, 2.0, 6.0])
def test_the_swing_sole_lands_at_ground_height(angle):
    pr = Problem.build(with_overrides(load_config(), [f"path.toe_roll={{start: 0.6, angle: {angle}}}"]))
    p, ref = pr.pc, pr.reference
    q1 = ref.point(1.0)[0]
    qf = foot_angle(p, 1.0, 0)[0]
    assert qf == pytest.approx(math.radians(angle), rel=1e-15)
    lmax, hp = p[core.P_LMAX], p[core.P_HP]
    ankle_z = lmax * math.sin(qf) + hp * math.cos(qf)  # the stance ankle above the toe
    sole = ankle_z + core.joint_positions(p, q1)[5, 1] - hp  # the swing sole above the ground
    assert abs(sole) < 1e-12
    assert ref.ankle_rise == pytest.approx(ankle_z - hp, rel=1e-12)
    # impact invariance by construction, with the foot angle in the relabelling (q is absolute)
    from copwalk.core.impact import impact_matrix, relabel

    q0, d0, _ = ref.point(0.0)
    _, d1, _ = ref.point(1.0)
    assert np.max(np.abs(q0 - relabel(q1))) < 1e-12
    assert np.max(np.abs(d0 - ref.alpha * relabel(impact_matrix(p, q1) @ d1))) < 1e-11


def test_the_foot_profile_is_flat_before_s_r_and_still_at_impact():
    p = _problem().pc
    for s in (0.0, 0.3, S_R):
        assert foot_angle(p, s, 1) == (0.0, 0.0, 0.0, 0.0)
    h = 1e-6
    q, d1, d2, _ = foot_angle(p, S_R + h, 0)
    assert d1 == pytest.approx(6 * math.radians(ANGLE) * h / (1 - S_R) ** 2, rel=1e-5)  # zero slope at s_r
    assert foot_angle(p, 1.0, 0)[1] == 0.0  # and at the impact: the stance ankle at rest as the swing foot lands
    # s-derivatives against central differences of the profile itself
    for s in (0.75, 0.9):
        for k in range(3):
            num = (foot_angle(p, s + 1e-6, 0)[k] - foot_angle(p, s - 1e-6, 0)[k]) / 2e-6
            assert num == pytest.approx(foot_angle(p, s, 0)[k + 1], rel=1e-7, abs=1e-9)


def test_an_old_toe_that_does_not_lift_is_refused_with_its_key():
    bad = with_overrides(load_config(), [TOE, "path.dq_end=[3.57, 32.60, -61.60, 0.09, -60.0]"])
    with pytest.raises(ProblemError) as err:
        Problem.build(bad)
    assert err.value.key == "path.toe_roll"
    assert err.value.problem.startswith("the old stance toe does not lift off at impact (its vertical velocity -0.1")


# ---- the zero dynamics -----------------------------------------------------------------------------
def test_rotation_rows_are_zeta_affine_with_the_cop_at_the_toe(toe):
    s = np.array([0.8, 0.85, 0.9])
    table = zt.build_table(toe.pc, toe.reference.coeffs, toe.cop, toe.lp, s)
    zd = toe.zero_dynamics()
    for row in table:
        z = np.array([0.5, 2.0, 3.5, 8.0])
        out = [zd_laws.sddot_at_row(row, float(v), zd.lp, zd.l_min, zd.l_max) for v in z]
        sdd = np.array([o[0] for o in out])
        slope = (sdd[1] - sdd[0]) / (z[1] - z[0])
        assert np.allclose(sdd, sdd[0] + slope * (z - z[0]), rtol=0, atol=1e-12 * np.abs(sdd).max())
        assert all(o[1] == pytest.approx(toe.pc[core.P_LMAX], rel=1e-12) for o in out)  # the CoP at the toe
        # one branch whatever the law: law 2's is the toe's (never its aim, whichever side of u its aim falls)
        assert {o[4] for o in out} == ({MODE_TOE} if toe.law.code == 2 else {MODE_FREE})
        for m in (MODE_FREE, MODE_HEEL, MODE_TOE):
            assert zd_laws.dsddot_at_row(row, 2.0, zd.lp, zd.l_min, zd.l_max, m) == pytest.approx(slope, rel=1e-10)


def test_law1_exact_slope_matches_central_differences_of_the_map():
    pr = _problem("control.law=1")
    zd = pr.zero_dynamics()
    cyc = search_cycle(zd, basin=False)
    x = cyc.fixed_point
    assert abs(zd.return_map(x)[0] - x) < 1e-10 * x
    h = 1e-5 * x
    num = (return_map_and_slope(zd, x + h)[0] - return_map_and_slope(zd, x - h)[0]) / (2 * h)
    assert cyc.slope == pytest.approx(num, rel=1e-8)
    # law 1's closed form: the step affine in zeta(0) through both sub-phases
    z = 0.5 * (np.array([0.5, 0.8, 1.04]) * x / zd.alpha) ** 2  # across the basin [0.36, 1.05] x
    codes, _, z1, _ = zd_laws.step_batch(zd.table, zd.lp, z, zd.l_min, zd.l_max, zd.p, zd.reference.coeffs, zd.cop)
    assert (codes == 0).all()
    assert (z1[2] - z1[1]) / (z[2] - z[1]) == pytest.approx((z1[1] - z1[0]) / (z[1] - z[0]), rel=1e-11)


def test_law2_converges_and_its_slope_is_the_maps(toe):
    if toe.law.code != 2:
        pytest.skip("law 2")
    zd = toe.zero_dynamics()
    cyc = search_cycle(zd, basin=False)
    x = cyc.fixed_point

    def central(h):
        return (zd.return_map(x + h)[0] - zd.return_map(x - h)[0]) / (2 * h)
    # law 2's map is curved: central differences are O(h^2) off (2.3e-4 at h = 1e-5 x, 2.3e-5 at 1e-6 x,
    # as for the flat gait's law 2): they close in on the exact slope as h shrinks
    err = [abs(central(r * x) / cyc.slope - 1.0) for r in (1e-4, 1e-5, 1e-6)]
    assert err[0] > err[1] > err[2] and err[2] < 5e-5
    assert abs(cyc.slope) < 1e-3  # converged within the step: the switches are in the flat sub-phase


def test_rotation_sub_phase_against_scipy(toe):
    """The step's zeta on [s_r, 1] against solve_ivp of d zeta / ds = sddot(s, zeta), sddot from rows
    computed at each s (the CoP at the toe), from the step's own zeta(s_r)."""
    zd = toe.zero_dynamics()
    x = search_cycle(zd, basin=False).fixed_point
    step = zd.step(x / zd.alpha, record=True)
    curve = step.curve
    i = int(np.flatnonzero(curve[:, 0] == S_R)[-1])  # the first row of the rotation sub-phase
    zeta_r = 0.5 * curve[i, 1] ** 2
    p, coeffs, cop, lp = toe.pc, toe.reference.coeffs, toe.cop, toe.lp

    def rhs(s, z):
        row = zt.build_table(p, coeffs, cop, lp, np.array([s, s, s]))[0]
        return [zd_laws.sddot_at_row(row, float(z[0]), zd.lp, zd.l_min, zd.l_max)[0]]

    sol = solve_ivp(rhs, (S_R, 1.0), [zeta_r], method="DOP853", rtol=1e-12, atol=1e-12)
    assert sol.success
    assert 0.5 * step.sdot1 ** 2 == pytest.approx(sol.y[0, -1], rel=1e-9)


def test_flat_foot_limit():
    """angle -> 0 gives the flat gait's numbers: the same end pose (the rebuild at angle 0 corrects only
    the given digits' landing residual, 14 um) and a CoP profile at the toe from s_r on, which law 1 then
    tracks in both."""
    from types import SimpleNamespace

    cfg0 = load_config()
    cop = ["cop.profile=table", "cop.s=[0, 0.9, 1]", "cop.l=[-0.06, 0.2, 0.2]"]
    p = Problem.build(cfg0).pc
    at_zero = SimpleNamespace(toe_roll=SimpleNamespace(start=0.9, angle=0.0))
    q_land, _ = phases.ToeRoll().land(p, at_zero, cfg0.path.q_end_rad)
    q_end = "[" + ", ".join(repr(float(v)) for v in np.degrees(q_land)) + "]"
    ref = search_cycle(Problem.build(with_overrides(cfg0, [f"path.q_end={q_end}", *cop])).zero_dynamics())
    assert math.isfinite(ref.fixed_point)
    for angle, tol in ((1e-3, 5e-5), (1e-5, 5e-7)):  # the gap is 2.8e-2 x angle (deg): linear in it
        tiny = Problem.build(with_overrides(cfg0, [f"path.q_end={q_end}", *cop,
                                                   f"path.toe_roll={{start: 0.9, angle: {angle}}}"]))
        got = search_cycle(tiny.zero_dynamics())
        assert got.fixed_point == pytest.approx(ref.fixed_point, rel=tol)
        assert got.slope == pytest.approx(ref.slope, rel=tol)
        assert got.basin_min == pytest.approx(ref.basin_min, rel=tol)
        assert got.basin_max == pytest.approx(ref.basin_max, rel=tol)
