"""The gait sensitivity norm against the nonlinear closed loop: one small disturbance at the first
step of a run that starts on the full-order cycle, and the sum over the following steps of the
indicators' squared deviations (the norm's definition, Hobbelen & Wisse 2007), beside the discrete
Lyapunov solution of the linearised step map."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from copwalk.analysis.floquet import floquet
from copwalk.analysis.gsn import DISTURBANCES, INDICATORS, PUSH_PHASE, gait_sensitivity, h2_pairs, linearised_step
from copwalk.analysis.simulate import no_push, run
from copwalk.config import load_config, with_overrides
from copwalk.core import hybrid as hy
from copwalk.core.resets import PUSH_HIP
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

STEPS = 70  # law 1: Delta^70 ~ 3e-12
EPS = {"ground": 1e-7, "push_x": 1e-4, "push_z": 1e-4, "ankle_torque": 1e-4}  # response ~ eps, run noise ~ 1e-12


def indicators(sim):
    st = sim.steps
    n = sim.steps_completed
    return np.column_stack([st.step_length[:n], st.duration[:n], st.sdot_end[:n]])


def impulse_response_norms(problem, z, disturbance):
    """(3,) sqrt(sum_k (y_k - y*)^2) / eps after one disturbance eps during the first step."""
    cfg = problem.config
    sim_cfg = with_overrides(cfg, {"sim.rtol": 1e-12, "sim.atol": 1e-12})
    p = Problem.from_config(sim_cfg)
    x0 = p.state(z[:5], z[5:10], 0.0)
    base = indicators(run(p, STEPS, record=False, x0=x0))
    eps = EPS[disturbance]
    ground = np.zeros(STEPS)
    push = no_push()
    if disturbance == "ground":
        ground[0] = eps
    else:
        push[hy.PU_STEP], push[hy.PU_S], push[hy.PU_POINT] = 1.0, PUSH_PHASE, PUSH_HIP
        push[hy.PU_IX if disturbance == "push_x" else hy.PU_IZ] = eps
    sim = run(p, STEPS, record=False, x0=x0, ground=ground, push=push)
    if sim.outcome == Outcome.TOOK_OFF and disturbance != "ground":
        # an ideal impulse whose impulsive ground reaction pulls or leaves the foot: the other sign
        # (the first-order response is odd in eps)
        eps = -eps
        push[hy.PU_IX if disturbance == "push_x" else hy.PU_IZ] = eps
        sim = run(p, STEPS, record=False, x0=x0, ground=ground, push=push)
    assert sim.outcome == Outcome.COMPLETED
    dy = (indicators(sim) - base) / eps
    return np.sqrt(np.sum(dy ** 2, axis=0))


@pytest.mark.parametrize("sets,disturbance", [
    (["control.law=1"], "ground"),
    (["control.law=1"], "push_z"),
    (["control.law=2", "control.kvs=2"], "ground"),
])
def test_gsn_equals_the_nonlinear_impulse_response(sets, disturbance):
    cfg = load_config(None, sets)
    problem = Problem.from_config(cfg)
    fl = floquet(problem)
    g = gait_sensitivity(problem, fl)
    assert g.outcome == Outcome.COMPLETED and g.spectral_radius < 1
    j = DISTURBANCES.index(disturbance)
    measured = impulse_response_norms(problem, fl.fixed_state, disturbance)
    for i, name in enumerate(INDICATORS):
        # differences of runs at 1e-12 over eps: ~1e-5 of the norm; below 1e-5 of the column's largest, noise
        floor = 1e-5 * np.max(g.pair[:, j])
        assert abs(g.pair[i, j] - measured[i]) <= max(1e-4 * measured[i], floor), (name, g.pair[i, j], measured[i])
    assert g.error[j] < 1e-4 * g.norm[j]


@pytest.mark.parametrize("sets,rtol", [(["control.law=1"], 1e-12), (["control.law=1"], 1e-10),
                                       (["control.law=2", "control.kvs=2"], 1e-10),
                                       (["control.law=2", "control.kvs=5"], 1e-10),
                                       (["control.law=1", "control.epsilon=0.1"], 1e-10)])
def test_gsn_error_estimate_covers_the_error(sets, rtol):
    """The reported norm's distance from a run at 1e-14 is within its accuracy estimate (the reported
    norm is the run 10x tighter than asked, the estimate the larger change over the two decades looser
    than it). The last two cases are where one decade's change fell short (tools/estimate_scan.py: 0.24x the
    error for law 2's ground norm at K_vs = 5, 0.50-0.73x for three of law 1's at epsilon = 0.1)."""
    problem = Problem.from_config(load_config(None, sets))
    fl = floquet(problem)
    g = gait_sensitivity(problem, fl, rtol=rtol, atol=rtol)
    _, *abcd = linearised_step(problem, fl.fixed_state, 1e-14, 1e-14)
    ref = np.sqrt(np.sum(h2_pairs(*abcd) ** 2, axis=0))
    assert np.all(g.error > 0.0)
    assert np.all(np.abs(g.norm - ref) <= g.error), (np.abs(g.norm - ref), g.error)


def test_law2_rejects_a_mid_step_push_law1_does_not():
    """Law 2's s does not see the robot's state away from the CoP limits, and the joints are back on
    the path before the impact: a hip push at s = 0.5 leaves the indicators unchanged to first order.
    Law 1 computes sddot from the state (the CoP must follow l^d(s)): the push changes the gait."""
    g1 = gait_sensitivity(load_config(None, ["control.law=1"]))
    g2 = gait_sensitivity(load_config(None, ["control.law=2", "control.kvs=2"]))
    j = DISTURBANCES.index("push_x")
    assert g1.norm[j] > 1e-2
    assert g2.norm[j] < 1e-6 * g1.norm[j]


def test_lyapunov_solution_is_the_infinite_sum():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6))
    A *= 0.8 / np.max(np.abs(np.linalg.eigvals(A)))
    B, C, D = rng.normal(size=(6, 2)), rng.normal(size=(3, 6)), rng.normal(size=(3, 2))
    total = D ** 2
    Ak = np.eye(6)
    for _ in range(400):
        total = total + (C @ Ak @ B) ** 2
        Ak = Ak @ A
    assert np.allclose(h2_pairs(A, B, C, D), np.sqrt(total), rtol=1e-10)


def test_an_unstable_cycle_has_no_norm(monkeypatch):
    import copwalk.analysis.gsn as gsn

    real = gsn.linearised_step

    def doubled(problem, z, rtol, atol):
        out = real(problem, z, rtol, atol)
        return (out[0], 2.0 * out[1] / np.max(np.abs(np.linalg.eigvals(out[1]))), *out[2:])

    monkeypatch.setattr(gsn, "linearised_step", doubled)
    g = gsn.gait_sensitivity(load_config())
    assert g.outcome == Outcome.UNSTABLE and g.spectral_radius == pytest.approx(2.0)
    assert np.all(np.isinf(g.norm))
    assert scipy.linalg is not None


@pytest.mark.parametrize("law", [1, 2])
def test_ankle_torque_column_equals_differences_of_one_step(law):
    """The forced column (df/dp = M_p^-1 e_5) against one step of the nonlinear loop with the plant's
    ankle torque offset (the controller unaware of it). The cycle starts with the CoP on the heel
    (law 1: l^d(0) = -l_min; law 2: clamped there), so a positive offset tips the foot at once: the
    differences are one-sided, on the negative side, Richardson-extrapolated."""
    cfg = load_config(None, [f"control.law={law}", "control.kvs=2", "sim.rtol=1e-12", "sim.atol=1e-12"])
    problem = Problem.from_config(cfg)
    fl = floquet(problem)
    g = gait_sensitivity(problem, fl)
    j = DISTURBANCES.index("ankle_torque")
    x0 = problem.state(fl.fixed_state[:5], fl.fixed_state[5:10], 0.0)

    def step(bias):
        sim = run(problem.with_ctrl(K_ANKLE_BIAS=bias, K_NOMINAL=0.0), 1, record=False, x0=x0)
        if sim.outcome != Outcome.COMPLETED:
            return sim.outcome, None
        return sim.outcome, np.concatenate([sim.final_state[:10], indicators(sim)[0]])

    assert step(1e-3)[0] == Outcome.COP_OUTSIDE  # the heel edge
    f0 = step(0.0)[1]
    # Law 1: Richardson on one-sided differences, 2e-8 of the response. Law 2 responds 1e3 times less
    # (its s does not see the robot away from the CoP limits), and its runs differ by ~2e-10 from one
    # offset to the next (the located switches of branch), so its differences agree to ~1e-4 only.
    h = 0.05
    d = [(f0 - step(-e)[1]) / e for e in (h, h / 2)]
    exact = np.concatenate([g.B[:, j], g.D[:, j]])
    ref, tol = (2 * d[1] - d[0], 1e-6) if law == 1 else (d[1], 5e-4)
    assert np.max(np.abs(ref - exact)) <= tol * np.max(np.abs(exact)), np.max(np.abs(ref - exact))
    assert np.max(np.abs(g.B[:, j])) > (1e-3 if law == 1 else 1e-5)  # the offset does move the gait
