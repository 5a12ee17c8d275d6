"""The jitted closed loop and integrator of copwalk.core (closed_loop, dopri, hybrid): model terms, the
control law at a state, the regularised powers, the impact restart, DOPRI5 against
scipy.integrate.solve_ivp, and the outcomes that have to be provoked with crafted kernel inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from copwalk.analysis.scipy_check import simulate_scipy
from copwalk.analysis.simulate import run
from copwalk.config import load_config
from copwalk.core import biped as core
from copwalk.core import closed_loop as cl
from copwalk.core import laws
from copwalk.core import zd_table as zt
from copwalk.core.cop import cop_at
from copwalk.core.resets import impact_restart
from copwalk.outcomes import Outcome
from copwalk.problem import Problem
from copwalk.problem.laws import MONITORED_FLAGS, chebyshev_segments, header


@pytest.fixture(scope="module")
def setup1():
    return Problem.from_config(load_config())


@pytest.fixture(scope="module")
def setup2():
    return Problem.from_config(load_config(None, ["control.law=2"]))


def _rhs(problem, x, ctrl=None):
    return cl.closed_loop(np.ascontiguousarray(x, float), problem.pc, problem.pp, problem.reference.coeffs,
                          problem.cop, problem.lp, problem.ctrl if ctrl is None else ctrl, laws.MODE_NATURAL)


def _on_path(problem, s, sdot):
    q, d1, _ = problem.reference.point(s)
    x = np.zeros(cl.N_X)
    x[:5], x[5:10], x[cl.X_S], x[cl.X_SD] = q, d1 * sdot, s, sdot
    return x


def _terms_by_matrix_algebra(p, q, dq):
    """M, h, f, df/dq, quad of eqs. (2), (6), (8) by plain matrix products in absolute angles
    (independent of the column-sum arithmetic of copwalk.core.biped.model_terms)."""
    T = core.T_MATRIX
    b = T @ q + core.T_OFFSET
    db = T @ dq
    C = p[core.P_C:core.P_C + 25].reshape(5, 5)
    mu = p[core.P_MU:core.P_MU + 5]
    m, g = p[core.P_MASS], p[core.P_G]
    Mb = C * np.cos(b[:, None] - b[None, :])
    M = T.T @ Mb @ T + np.diag([p[core.P_ROTOR]] * 4 + [0.0])
    hb = (C * np.sin(b[:, None] - b[None, :])) @ (db**2) - g * mu * np.sin(b)
    f = np.array([mu @ np.sin(b), mu @ np.cos(b)]) / m
    jac = np.array([mu * np.cos(b), -mu * np.sin(b)]) @ T / m
    quad = np.array([-(mu * np.sin(b)) @ db**2, -(mu * np.cos(b)) @ db**2]) / m
    swing = sum(p[core.P_LEN + j] * np.cos(b[j]) for j in (0, 1, 3, 4))
    return M, T.T @ hb, f, jac, quad, swing


# ---- model terms and helpers -----------------------------------------------------------------------


def test_model_terms_equal_dynamics_terms(setup1):
    """The one buffer kernel model_terms (and dynamics_terms, its allocating wrapper) reproduces the
    plain matrix algebra of the same model to round-off."""
    rng = np.random.default_rng(1)
    w = np.zeros(cl.W_SIZE)
    for p in (setup1.pc, Problem.from_config(load_config("configs/paper-model-error.yaml")).pp):
        for _ in range(20):
            x = np.zeros(cl.N_X)
            x[:5] = rng.uniform([-0.1, 2.2, -0.1, 1.8, -0.8], [1.2, 4.0, 1.5, 4.0, 0.8])
            x[5:10] = rng.uniform(-4, 4, 5)
            core.model_terms(p, x, 0, w, 0)
            M, h, f, jac, quad, swing = _terms_by_matrix_algebra(p, x[:5], x[5:10])
            np.testing.assert_allclose(w[core.TB_M:core.TB_M + 25].reshape(5, 5), M, rtol=1e-13, atol=1e-12)
            np.testing.assert_allclose(w[core.TB_H:core.TB_H + 5], h, rtol=1e-13, atol=1e-10)
            np.testing.assert_allclose(w[core.TB_F:core.TB_F + 2], f, atol=1e-14)
            np.testing.assert_allclose(w[core.TB_J:core.TB_J + 10].reshape(2, 5), jac, atol=1e-14)
            np.testing.assert_allclose(w[core.TB_QUAD:core.TB_QUAD + 2], quad, atol=1e-12)
            assert w[core.TB_SWING] == pytest.approx(swing, abs=1e-14)
            wrapped = core.dynamics_terms(p, x[:5].copy(), x[5:10].copy())
            np.testing.assert_array_equal(wrapped[0].ravel(), w[core.TB_M:core.TB_M + 25])


def test_regularised_power_series_matches_pow():
    """sig(x, a) = x (x^2 + delta^2)^((a-1)/2): the series branch equals pow to round-off and is odd."""
    delta, nu = 1e-4, 0.7
    ctrl = cl.control_vector(0.05, nu, delta, 0.0, 0.9, 1.2, 1e-6, 1e-6, True, 1000)
    d2 = delta * delta
    for c_key, p_key, ser in ((cl.K_C_NU, cl.K_P_NU, cl.K_SER_NU), (cl.K_C_PHI, cl.K_P_PHI, cl.K_SER_PHI),
                              (cl.K_C_B, cl.K_P_B, cl.K_SER_B)):
        c = ctrl[c_key]
        for x in (1e-9, 3e-7, 2e-6, 9.99e-6, 1.0001e-5, 5e-3):
            exact = x * (x * x + d2) ** c
            got = cl.sig(x, c, d2, ctrl[p_key], ctrl, ser)
            assert got == pytest.approx(exact, rel=2e-15)
            assert cl.sig(-x, c, d2, ctrl[p_key], ctrl, ser) == -got
    # far from 0 it is the Bhat-Bernstein sign(x)|x|^a
    a = nu / (2 - nu)
    x = 0.2
    assert cl.sig(x, ctrl[cl.K_C_PHI], d2, ctrl[cl.K_P_PHI], ctrl, cl.K_SER_PHI) == pytest.approx(x**a, rel=1e-6)


def test_cop_profile_and_target_interpolation():
    linear = np.array([0.0, 2.0, 0.0, 1.0, -0.06, 0.18])  # packed: mode, n, knots, values
    assert cop_at(linear, 0.25, 0)[0] == pytest.approx(0.0)
    assert cop_at(linear, -1.0, 0)[0] == -0.06 and cop_at(linear, 2.0, 0)[0] == 0.18
    steps = np.array([1.0, 2.0, 0.3, 0.7, -0.05, 0.0, 0.1])
    assert [cop_at(steps, v, 0)[0] for v in (0.1, 0.3, 0.5, 0.7, 0.9)] == [-0.05, 0.0, 0.0, 0.1, 0.1]
    # law 2's smooth target reproduces a cubic exactly, with its derivative, and continues linearly
    knots = np.linspace(0.0, 1.0, 7)
    f = lambda u: 1.0 + 2 * u - 3 * u**2 + 0.5 * u**3  # noqa: E731
    df = lambda u: 2 - 6 * u + 1.5 * u**2  # noqa: E731
    records, nseg, _ = chebyshev_segments(knots, f(knots), np.zeros(0))
    lp = np.array(header(laws.LAW_MONITOR, 0.0, nseg, MONITORED_FLAGS) + records)
    for u in (0.0, 0.13, 0.5, 0.99, 1.0):
        v, d, _ = laws.target_speed(lp, u)
        assert v == pytest.approx(f(u), abs=1e-14) and d == pytest.approx(df(u), abs=1e-12)
    v, d, _ = laws.target_speed(lp, 1.1)
    assert v == pytest.approx(f(1.0) + 0.1 * df(1.0)) and d == pytest.approx(df(1.0))


# ---- the control law at one state ------------------------------------------------------------------


@pytest.mark.parametrize("law", [1, 2])
def test_on_path_the_full_loop_is_the_zero_dynamics(setup1, setup2, law):
    """On the path with the nominal plant: ddq = q' sddot + q'' sdot^2 (eq. 24), sddot equals the reduced
    model's at its table rows, l = l^d (law 1) or l in the foot (law 2), Gamma = M ddq + h (eq. 23)."""
    setup = setup1 if law == 1 else setup2
    zdyn = setup.zero_dynamics()
    table = zdyn.table
    n = table.shape[0]
    for r in (0, n // 20 + 1, n // 4, n // 2 - 1, 3 * n // 4, n - 1):
        s = table[r, zt.C_S]
        sdot = 3.4 + 0.3 * math.sin(7 * s)
        x = _on_path(setup, s, sdot)
        dx, aux, code = _rhs(setup, x)
        assert code == 0
        sd2 = sdot * sdot
        if law == 1:
            ld = table[r, zt.C_LD]
            expected = -((table[r, zt.C_A0] + ld * table[r, zt.C_AL]) * sd2 + table[r, zt.C_G0]
                         + ld * table[r, zt.C_GL]) / (table[r, zt.C_D0] + ld * table[r, zt.C_DL])
            assert aux[cl.A_COP] == pytest.approx(ld, abs=1e-12)
        else:
            e0 = table[r, zt.C_A0] * sd2 + table[r, zt.C_G0]
            el = table[r, zt.C_AL] * sd2 + table[r, zt.C_GL]
            target = table[r, zt.C_DSC] * sdot + zdyn.kvs * (table[r, zt.C_SC] - sdot)
            expected, ok, _, _ = laws.law2_sddot(table[r, zt.C_D0], table[r, zt.C_DL], e0, el, zdyn.l_min,
                                                 zdyn.l_max, target, laws.MODE_NATURAL)
            assert ok
            assert -0.06 - 1e-9 <= aux[cl.A_COP] <= 0.2 + 1e-9
        assert dx[cl.X_SD] == pytest.approx(expected, rel=1e-11, abs=1e-11)
        _, d1, d2 = setup.reference.point(s)
        np.testing.assert_allclose(aux[cl.A_DDQ:cl.A_DDQ + 5], d1 * dx[cl.X_SD] + d2 * sd2, rtol=1e-11, atol=1e-10)
        M = core.mass_matrix(setup.pc, x[:5].copy())
        h = core.bias_forces(setup.pc, x[:5].copy(), x[5:10].copy())
        np.testing.assert_allclose(aux[cl.A_TQ:cl.A_TQ + 5], M @ aux[cl.A_DDQ:cl.A_DDQ + 5] + h, rtol=1e-11, atol=1e-9)
        _, jac, quad = core.com_terms(setup.pc, x[:5].copy(), x[5:10].copy())
        R = core.ground_reaction(setup.pc, jac, quad, aux[cl.A_DDQ:cl.A_DDQ + 5].copy())
        np.testing.assert_allclose([aux[cl.A_RX], aux[cl.A_RZ]], R, rtol=1e-12)
        assert aux[cl.A_POWER] == pytest.approx(aux[cl.A_TQ:cl.A_TQ + 5] @ x[5:10], rel=1e-12)
        assert aux[cl.A_ERR] < 1e-12


def test_tracking_error_is_driven_to_zero_in_the_right_direction(setup1):
    """psi acts on e = q - q^d with the stabilising sign (the printed e_q = q^d - q would not)."""
    x = _on_path(setup1, 0.3, 3.0)
    dx0, _, _ = _rhs(setup1, x)
    for i in range(5):
        xp = x.copy()
        xp[i] += 1e-3  # q above the path: the error acceleration must pull it back
        dxp, _, _ = _rhs(setup1, xp)
        _, d1, _ = setup1.reference.point(0.3)
        e_acc = (dxp[5 + i] - d1[i] * dxp[cl.X_SD]) - (dx0[5 + i] - d1[i] * dx0[cl.X_SD])
        assert e_acc < -1.0


def test_plant_cop_from_the_foot_balance_with_model_error():
    """With a plant error the reported CoP is the plant's -(Gamma5 + h_p R_x) / R_z (eq. 9), not l^d."""
    setup = Problem.from_config(load_config("configs/paper-model-error.yaml"))
    x = _on_path(setup, 0.5, 3.5)
    dx, aux, _ = _rhs(setup, x)
    ddq = aux[cl.A_DDQ:cl.A_DDQ + 5]
    M = core.mass_matrix(setup.pp, x[:5].copy())
    h = core.bias_forces(setup.pp, x[:5].copy(), x[5:10].copy())
    np.testing.assert_allclose(M @ ddq + h, aux[cl.A_TQ:cl.A_TQ + 5], rtol=1e-10, atol=1e-9)
    _, jac, quad = core.com_terms(setup.pp, x[:5].copy(), x[5:10].copy())
    R = core.ground_reaction(setup.pp, jac, quad, ddq.copy())
    assert aux[cl.A_COP] == pytest.approx(core.cop_from_foot_balance(setup.pp, aux[cl.A_TQ + 4], R), rel=1e-12)
    assert aux[cl.A_LPLAN] == pytest.approx(cop_at(setup.cop, 0.5, 0)[0], abs=1e-12)
    assert abs(aux[cl.A_COP] - aux[cl.A_LPLAN]) > 1e-3  # the heavier plant moves the real CoP


def test_impact_restart_on_the_path_gives_sdot_over_alpha(setup1):
    """Perfect tracking into the impact: dq+ = q'(0) sdot_k(1) / alpha exactly (eq. 15), so the
    least-squares restart gives sdot_{k+1}(0) = sdot_k(1) / alpha and the state is on the path."""
    for sdot in (2.0, 3.72, 5.5):
        x = _on_path(setup1, 1.0, sdot)
        x_plus, impulse, v_old, loss, ankle = impact_restart(setup1.pp, setup1.reference.coeffs, x, 0.0)
        q0, d1, _ = setup1.reference.point(0.0)
        assert x_plus[cl.X_SD] == pytest.approx(sdot / setup1.alpha, rel=1e-12)
        np.testing.assert_allclose(x_plus[:5], q0, atol=1e-12)
        np.testing.assert_allclose(x_plus[5:10], d1 * sdot / setup1.alpha, rtol=1e-9, atol=1e-12)
        assert x_plus[cl.X_S] == 0.0 and impulse[1] > 0 and v_old[1] > 0 and loss > 0
        assert ankle[0] == pytest.approx(setup1.reference.step_length, rel=1e-12)


# ---- the integrator against scipy --------------------------------------------------------------------


@pytest.mark.parametrize("overrides", [[], ["control.law=2", "plant_error.torso.mass=0.5",
                                            "plant_error.torso.inertia=0.3"], ["sim.joint_offset=[1, -1, 2, 0, 1]"]])
def test_dopri5_agrees_with_solve_ivp(overrides):
    """Same right-hand side, guards and impact: copwalk's DOPRI5 and solve_ivp(DOP853) agree on the
    impact times, sdot_k(1) and the pre-impact states; with the same tolerances RK45 takes the same
    number of steps within a few per cent (the same method and controller)."""
    setup = Problem.from_config(load_config(None, overrides + ["sim.rtol=1e-11", "sim.atol=1e-11"]))
    ours = run(setup, steps=2)
    assert ours.outcome == Outcome.COMPLETED
    ref = simulate_scipy(setup, steps=2, method="DOP853", rtol=1e-12, atol=1e-12)
    assert ref["outcome"] == Outcome.COMPLETED
    np.testing.assert_allclose(ref["sdot_end"], ours.sdot_end, rtol=5e-9)
    np.testing.assert_allclose(ref["t_impact"], ours.steps.t_impact, atol=1e-9)
    for k in range(2):
        last = np.where(ours.step == k + 1)[0][-1]  # the pre-impact row of step k + 1
        x_ours = np.r_[ours.q[last], ours.dq[last], ours.s[last], ours.ds[last]]
        np.testing.assert_allclose(ref["x_impact"][k][:12], x_ours, rtol=1e-8, atol=1e-8)


def test_same_step_count_as_rk45(setup1):
    setup = setup1
    ours = run(setup, steps=1, record=False)
    ref = simulate_scipy(setup, steps=1, method="RK45")
    n_ref = sum(len(sol.t) - 1 for sol in ref["solutions"])
    assert abs(ours.accepted_steps - n_ref) <= 0.05 * n_ref
    assert ref["sdot_end"][0] == pytest.approx(ours.sdot_end[0], rel=1e-7)


# ---- outcomes that need crafted kernel inputs --------------------------------------------------------


def test_guard_missed_with_a_crafted_impact_surface(setup1):
    """The surface 5 cm below the ground is never reached before s = 1.2 (MISSED_S)."""
    sim = run(setup1.with_ctrl(K_IMPACT_H=-0.05), steps=3)
    assert sim.outcome == Outcome.GUARD_MISSED
    assert sim.outcome_s == pytest.approx(1.2, abs=1e-9) and sim.outcome_step == 1


def test_singular_with_a_crafted_threshold(setup1):
    """|D| / (|N0 + l Nl| |q'|) of eq. (22) stays within [0.18, 0.5] on the paper's path (its pole
    l* = -D0/Dl is metres away from the foot, so no admissible config makes it vanish); a threshold
    crafted between its start and minimum values provokes SINGULAR in the middle of the step."""
    sim = run(setup1, steps=1)
    rel = []
    for i in range(0, len(sim.t), 5):
        x = np.r_[sim.q[i], sim.dq[i], sim.s[i], sim.ds[i], 0.0]
        rel.append(_rhs(setup1, x)[1][cl.A_SING])
    rel = np.array(rel)
    assert rel.min() > 0.1
    crafted = run(setup1.with_ctrl(K_SING_TOL=0.5 * (rel[0] + rel.min())), steps=3)
    assert crafted.outcome == Outcome.SINGULAR
    assert 0.0 < crafted.outcome_s < 1.0 and crafted.outcome_time > 0.0


def test_not_finite(setup1):
    x0 = setup1.initial_state().copy()
    x0[3] = np.nan
    assert run(setup1, steps=3, x0=x0).outcome == Outcome.NOT_FINITE
    capped = run(setup1.with_ctrl(K_MAX_STEPS=40), steps=3)  # the integrator's step budget
    assert capped.outcome == Outcome.NOT_FINITE and capped.accepted_steps + capped.rejected_steps == 40


@pytest.mark.slow  # 15-35 s: kept out of the fast default (pytest -m slow runs it)
def test_hybrid_integrator_agrees_with_jit_disabled():
    """One full-order step of each law run as plain Python (NUMBA_DISABLE_JIT=1) gives the same numbers
    as the compiled kernels: the integrator, events and impact have no JIT-only semantics. At
    rtol = 1e-4 (54 and 67 accepted steps, one rejected for law 1), plain Python runs in a third of the
    time it takes at 1e-6, with the same paths through the code."""
    import json
    import os
    import subprocess
    import sys

    code = (
        "import json\n"
        "from copwalk.config import load_config\n"
        "from copwalk.analysis.simulate import run\n"
        "from copwalk.problem import Problem\n"
        "out = {}\n"
        "for law in (1, 2):\n"
        "    p = Problem.from_config(load_config(None, ['analysis.grid=60', f'control.law={law}',\n"
        "                                               'sim.rtol=1e-4', 'sim.atol=1e-4']))\n"
        "    sim = run(p, steps=1, record=False)\n"
        "    out[law] = [int(sim.outcome), float(sim.sdot_end[0]), float(sim.steps.t_impact[0]),\n"
        "                int(sim.accepted_steps), int(sim.rejected_steps)]\n"
        "print(json.dumps(out))\n"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    plain = json.loads(res.stdout)
    for law in (1, 2):
        p = Problem.from_config(load_config(None, ["analysis.grid=60", f"control.law={law}", "sim.rtol=1e-4",
                                                   "sim.atol=1e-4"]))
        sim = run(p, steps=1, record=False)
        assert plain[str(law)][0] == int(sim.outcome) == Outcome.COMPLETED
        assert plain[str(law)][1] == pytest.approx(sim.sdot_end[0], rel=1e-11)
        assert plain[str(law)][2] == pytest.approx(sim.steps.t_impact[0], rel=1e-11)
        # the same integrator steps, accepted and rejected (the event search may differ by an iteration:
        # the jitted right-hand side fuses multiply-adds)
        assert plain[str(law)][3:] == [sim.accepted_steps, sim.rejected_steps]
