"""Zero dynamics (25)-(26), law 2 (27)-(31) and the Poincaré analysis of Sects. 3.3, 4 and 5."""

from __future__ import annotations

import math

import numpy as np
import pytest

from copwalk.analysis.poincare import analyse, law1_step_quadrature
from copwalk.config import load_config
from copwalk.core import laws
from copwalk.core import zd_laws
from copwalk.core import zero_dynamics as zd
from copwalk.core import zd_table as zt
from copwalk.outcomes import NoCycleError, Outcome
from copwalk.problem import Problem


def zero_dynamics(cfg):
    return Problem.from_config(cfg).zero_dynamics()


@pytest.fixture(scope="module")
def law1():
    return zero_dynamics(load_config())


@pytest.fixture(scope="module")
def law1_result():
    return analyse(load_config())


def law2(kvs: float, target="cyclic"):
    return zero_dynamics(load_config(overrides={"control.law": 2, "control.kvs": kvs, "control.target": target}))


# ---- the tabulated zero dynamics is the dynamic model on the path -------------------------------

@pytest.mark.parametrize("s", [0.0, 0.13, 0.5, 0.77, 1.0])
def test_table_reproduces_eq11_on_the_path(s, robot):
    """With q = q^d(s), dq = q' sdot, ddq = q' sddot + q'' sdot^2 and sddot from (25), the model's own
    CoP (11) is l^d(s), and the tabulated R_z and torques equal the model's."""
    problem = Problem.from_config(load_config())
    ref = problem.reference
    row = zt.build_table(robot.params, ref.coeffs, problem.cop, problem.lp, np.array([s, s, s]))[0]
    q, dq_ds, ddq_ds = ref.point(s)
    sdot = 2.7
    l = row[zt.C_LD]
    sddot = -((row[zt.C_A0] + l * row[zt.C_AL]) * sdot**2 + row[zt.C_G0] + l * row[zt.C_GL]) / (
        row[zt.C_D0] + l * row[zt.C_DL])
    dq = dq_ds * sdot
    ddq = dq_ds * sddot + ddq_ds * sdot**2
    assert robot.cop(q, dq, ddq) == pytest.approx(l, abs=1e-12)
    R = robot.ground_reaction(q, dq, ddq)
    assert row[zt.C_DL] * sddot + row[zt.C_AL] * sdot**2 + row[zt.C_GL] == pytest.approx(R[1], rel=1e-12)
    assert row[zt.C_RX1] * sddot + row[zt.C_RX2] * sdot**2 == pytest.approx(R[0], rel=1e-10, abs=1e-9)
    torque = robot.inverse_dynamics(q, dq, ddq)
    tab = row[zt.C_TQ1:zt.C_TQ1 + 5] * sddot + row[zt.C_TQ2:zt.C_TQ2 + 5] * sdot**2 + row[zt.C_TQ0:zt.C_TQ0 + 5]
    np.testing.assert_allclose(tab, torque, rtol=1e-11, atol=1e-9)


@pytest.mark.parametrize("s", [0.0, 0.31, 0.5, 1.0])
def test_tabulated_heel_and_toe_sddot_put_the_model_cop_on_the_foot_ends(s, robot):
    """Law 2's tabulated sddot = U1 zeta + U0 with the CoP held at the heel (-l_min) and the toe
    (l_max), eq. (30): on the path, the model's own CoP (11) is there, and U1 is d sddot / d zeta
    (_dsdd reads it), against the model at two speeds."""
    problem = Problem.from_config(load_config(overrides={"control.law": 2, "control.kvs": 2}))
    ref = problem.reference
    row = zt.build_table(robot.params, ref.coeffs, problem.cop, problem.lp, np.array([s, s, s]))[0]
    q, dq_ds, ddq_ds = ref.point(s)
    _, l_min, l_max = robot.foot
    for c1, c0, l in ((zt.C_UH1, zt.C_UH0, -l_min), (zt.C_UT1, zt.C_UT0, l_max)):
        sddots = []
        for sdot in (1.3, 2.7):
            zeta = 0.5 * sdot**2
            sddot = row[c1] * zeta + row[c0]
            sddots.append(sddot)
            assert robot.cop(q, dq_ds * sdot, dq_ds * sddot + ddq_ds * sdot**2) == pytest.approx(l, abs=1e-12)
        assert row[c1] == pytest.approx((sddots[1] - sddots[0]) / (0.5 * (2.7**2 - 1.3**2)), rel=1e-12)


# ---- law 1: the exact cross-check ------------------------------------------------------------------

@pytest.mark.parametrize("sdot0", [1.2, 1.88, 2.6])
def test_rk4_step_agrees_with_two_quadratures(law1, sdot0):
    """zeta = sdot^2/2 makes (25) linear; the quadrature calls the model directly at each s."""
    cfg = load_config()
    step = law1.step(sdot0)
    assert step.outcome == Outcome.COMPLETED
    zeta1 = law1_step_quadrature(cfg, 0.5 * sdot0**2)
    assert 0.5 * step.sdot1**2 == pytest.approx(zeta1, rel=1e-8)


def test_quadrature_cross_check_with_a_piecewise_constant_profile():
    cfg = load_config(overrides={"cop.profile": "piecewise_constant", "cop.breakpoints": [0.35, 0.7],
                                 "cop.values": [-0.04, 0.05, 0.15]})
    zdyn = zero_dynamics(cfg)
    step = zdyn.step(2.0)
    assert step.outcome == Outcome.COMPLETED
    assert 0.5 * step.sdot1**2 == pytest.approx(law1_step_quadrature(cfg, 2.0), rel=1e-8)


def test_law1_map_is_affine_in_zeta_and_slope_is_a_over_alpha_squared(law1, law1_result):
    """phi(x)^2 / 2 = a x^2 / (2 alpha^2) + b, so phi'(x_c) = a / alpha^2 at the fixed point."""
    cfg = load_config()
    b = law1_step_quadrature(cfg, 0.0)
    a = law1_step_quadrature(cfg, 1.0) - b
    alpha = cfg.path.alpha
    x = law1_result.fixed_point
    assert 0.5 * x**2 == pytest.approx(a * x**2 / (2 * alpha**2) + b, rel=1e-9)
    assert law1_result.slope == pytest.approx(a / alpha**2, rel=1e-6)
    x_c = math.sqrt(2 * b / (1 - a / alpha**2))  # closed-form fixed point
    assert x == pytest.approx(x_c, rel=1e-9)


def test_fixed_point_converges_with_the_grid():
    values = [analyse(load_config(overrides={"analysis.grid": g, "analysis.phase_curves": 1,
                                             "analysis.map_samples": 2})).fixed_point for g in (125, 500)]
    assert values[0] == pytest.approx(values[1], rel=1e-8)


def test_law1_cycle_is_stable_and_tracks_the_profile(law1_result):
    r = law1_result
    assert r.status == "cycle"
    assert 0.0 < r.slope < 1.0
    assert r.basin_min < r.fixed_point < r.basin_max
    assert r.cop_min == pytest.approx(-0.06) and r.cop_max == pytest.approx(0.18)
    assert r.min_rz > 0
    assert r.mean_speed == pytest.approx(r.step_length / r.step_duration)


# ---- outcomes -----------------------------------------------------------------------------------

def test_too_slow_a_start_falls_back(law1, law1_result):
    step = law1.step(0.9 * law1_result.basin_min / law1.alpha)
    assert step.outcome == Outcome.FELL_BACK
    assert 0.0 < step.s_event < 1.0


def test_too_fast_a_start_takes_off(law1, law1_result):
    step = law1.step(1.1 * law1_result.basin_max / law1.alpha)
    assert step.outcome == Outcome.TOOK_OFF
    assert 0.0 <= step.s_event <= 1.0


def test_basin_edges_are_outcome_boundaries(law1, law1_result):
    lo, hi = law1_result.basin_min, law1_result.basin_max
    codes, _, _ = law1.steps(np.array([lo * (1 - 1e-6), lo * (1 + 1e-6), hi * (1 - 1e-6), hi * (1 + 1e-6)])
                             / law1.alpha)
    assert list(codes) == [Outcome.FELL_BACK, Outcome.COMPLETED, Outcome.COMPLETED, Outcome.TOOK_OFF]


def test_singular_denominator_is_an_outcome(law1):
    """A table whose time-scaling denominator D0 + l Dl vanishes mid-step (crafted: on the paper's path
    the pole of (22) never enters the foot)."""
    table = law1.table.copy()
    rows = table.shape[0]
    table[rows // 2:, zt.C_D0] = 0.0
    table[rows // 2:, zt.C_DL] = 0.0
    code, s_event, *_ = zd_laws.run_step(table, law1.lp, 2.0, 0.06, 0.2, False, law1.p, law1.reference.coeffs, law1.cop)
    assert code == Outcome.SINGULAR
    assert s_event == pytest.approx(0.5, abs=0.01)


def test_zero_initial_speed_falls_back_at_once(law1):
    assert law1.step(0.0).outcome == Outcome.FELL_BACK


# ---- law 2 --------------------------------------------------------------------------------------

def test_projection_with_the_pole_outside_the_foot_clips():
    assert laws.law2_projection(5.0, -1.0, 2.0, False) == 2.0
    assert laws.law2_projection(-5.0, 2.0, -1.0, False) == -1.0
    assert laws.law2_projection(0.5, -1.0, 2.0, False) == 0.5


def test_projection_with_the_pole_inside_the_foot_avoids_the_gap():
    """Corrected second case of (31): the reachable set is the complement of ]lo, hi[."""
    lo, hi = -1.0, 3.0  # u12 = 1
    assert laws.law2_projection(0.5, lo, hi, True) == lo
    assert laws.law2_projection(1.0, lo, hi, True) == lo
    assert laws.law2_projection(1.5, lo, hi, True) == hi
    assert laws.law2_projection(7.0, lo, hi, True) == 7.0
    assert laws.law2_projection(-7.0, lo, hi, True) == -7.0


@pytest.mark.parametrize("kvs", [2.0, 20.0])
def test_law2_cop_stays_on_the_foot_and_saturates_far_from_the_cycle(kvs):
    zdyn = law2(kvs)
    for sdot0 in np.linspace(1.0, 3.4, 9):
        step = zdyn.step(float(sdot0), record=True)
        assert step.outcome == Outcome.COMPLETED
        cop = step.curve[:, zd.RC_COP]
        cop = cop[np.isfinite(cop)]
        assert cop.min() >= -0.06 - 1e-9 and cop.max() <= 0.2 + 1e-9
    slow = zdyn.step(1.0, record=True).curve[:, zd.RC_COP]
    assert np.nanmin(slow) == pytest.approx(-0.06, abs=1e-9)  # too slow: CoP on the heel to speed up
    fast = zdyn.step(3.4, record=True).curve[:, zd.RC_COP]
    assert np.nanmax(fast) == pytest.approx(0.2, abs=1e-9)  # too fast: CoP on the toe to slow down


def test_law2_has_law1s_fixed_point_and_a_smaller_slope(law1_result):
    r2 = analyse(load_config(overrides={"control.law": 2, "control.kvs": 2.0}))
    assert r2.fixed_point == pytest.approx(law1_result.fixed_point, rel=1e-8)
    assert abs(r2.slope) < law1_result.slope
    assert r2.basin_min < law1_result.basin_min  # a lower viable initial velocity (Sect. 5.3)


def test_law2_on_its_target_stays_on_it():
    """With sdot(0) on the cycle, sddot^d of (28) is the cycle's own sddot, which is admissible."""
    zdyn = law2(20.0)
    sdot_c = zdyn.table[:, zt.C_SC]
    step = zdyn.step(float(sdot_c[0]), record=True)
    np.testing.assert_allclose(step.curve[:, zd.RC_SDOT], sdot_c, rtol=1e-9)


def test_law2_high_gain_converges_in_one_step():
    zdyn = law2(20.0)
    target = zdyn.table[-1, zt.C_SC]
    for sdot0 in (1.4, 2.0, 2.8):
        assert zdyn.step(sdot0).sdot1 == pytest.approx(target, rel=0.01)


@pytest.mark.parametrize("sdot0", [0.05, 0.2, 0.3])
def test_law2_too_slow_a_start_falls_back_where_an_independent_integration_does(sdot0):
    """Too slow a start under law 2: the CoP goes to the heel and the robot still falls back. The
    kernel's outcome and fall-back point against solve_ivp on the continuous zero dynamics (rows
    computed at each s, the branch of (31) read at each evaluation, zeta = 0 located as an event)."""
    from scipy.integrate import solve_ivp

    zdyn = law2(2.0)
    step = zdyn.step(sdot0)
    assert step.outcome == Outcome.FELL_BACK

    def rhs(s, y):
        row = zt.build_table(zdyn.p, zdyn.reference.coeffs, zdyn.cop, zdyn.lp, np.array([s, s, s]))[0]
        return [zd_laws.sddot_at_row(row, max(y[0], 1e-300), zdyn.lp, zdyn.l_min, zdyn.l_max)[0]]

    def fell(_s, y):
        return y[0]
    fell.terminal = True
    sol = solve_ivp(rhs, (0.0, 1.0), [0.5 * sdot0 ** 2], method="DOP853", events=fell, rtol=1e-12, atol=1e-15)
    assert sol.t_events[0].size == 1
    assert step.s_event == pytest.approx(sol.t_events[0][0], rel=1e-7)


def test_law2_constant_target():
    r = analyse(load_config(overrides={"control.law": 2, "control.target": 1.0}))
    assert r.status == "cycle"
    assert r.target == "1"
    assert r.cop_max == pytest.approx(0.2, abs=1e-9)  # the toe limit is reached (Sect. 7)


def test_law2_cyclic_target_without_a_law1_cycle_is_a_clear_error():
    cfg = load_config(overrides={"control.law": 2, "cop.start": 0.19, "cop.end": 0.2})
    with pytest.raises(NoCycleError, match="law 1 has no cycle"):
        zero_dynamics(cfg)


def test_no_cycle_when_the_cop_is_far_forward():
    r = analyse(load_config(overrides={"cop.start": 0.19, "cop.end": 0.2}))
    assert r.status in ("no_cycle", "no_step")
    assert math.isnan(r.fixed_point)


# ---- admissible region ----------------------------------------------------------------------------

def test_admissible_region_agrees_with_the_steps(law1_result):
    """Every point the cyclic step visits lies in the shaded region."""
    r = law1_result
    s_idx = np.clip(np.searchsorted(r.region_s, r.cycle[:, zd.RC_S]), 0, len(r.region_s) - 1)
    d_idx = np.clip(np.searchsorted(r.region_sdot, r.cycle[:, zd.RC_SDOT]), 0, len(r.region_sdot) - 1)
    assert r.region[s_idx, d_idx].mean() > 0.98
    assert not r.region.all()  # at high sdot the foot takes off


def test_kernels_agree_with_jit_disabled():
    """The same step run as plain Python (NUMBA_DISABLE_JIT=1) gives the same numbers (style habit:
    guarded divisions, no JIT-only semantics)."""
    import json
    import os
    import subprocess
    import sys

    code = (
        "import json\n"
        "from copwalk.config import load_config\n"
        "from copwalk.problem import Problem\n"
        "out = {}\n"
        "for law in (1, 2):\n"
        "    z = Problem.from_config(load_config(overrides={'analysis.grid': 60, 'control.law': law})).zero_dynamics()\n"
        "    st = z.step(1.9)\n"
        "    out[law] = [int(st.outcome), st.sdot1, z.step(0.3).s_event]\n"
        "print(json.dumps(out))\n"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    plain = json.loads(res.stdout)
    for law in (1, 2):
        z = zero_dynamics(load_config(overrides={"analysis.grid": 60, "control.law": law}))
        st = z.step(1.9)
        assert plain[str(law)][0] == int(st.outcome)
        assert plain[str(law)][1] == pytest.approx(st.sdot1, rel=1e-12)
        assert plain[str(law)][2] == pytest.approx(z.step(0.3).s_event, rel=1e-12)
