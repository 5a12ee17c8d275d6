"""Push recovery: the bisection's bound is survived and one tolerance above is not; an instantaneous
push whose impulsive CoP falls off the foot tips it at any size; pushes act as impulses (a forward
push speeds law 1's step up)."""

from __future__ import annotations

import numpy as np

from copwalk.analysis.push import _start_state, push_curve, push_vector, pushed_walk, survivable
from copwalk.config import load_config
from copwalk.core import hybrid as hy
from copwalk.core import step_table
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

FAST = ["push.phases=2", "push.margin=0.1", "push.tolerance=2", "push.recovery_steps=2", "push.max_impulse=40"]


def _setup():
    cfg = load_config(None, FAST)
    problem = Problem.from_config(cfg)
    return cfg, problem, _start_state(problem)


def test_the_bound_is_survived_and_one_tolerance_above_is_not():
    cfg, problem, x0 = _setup()
    for s, sign in ((0.1, 1.0), (0.5, -1.0)):
        bound, code, step, _ = survivable(problem, x0, s, sign)
        assert 0.0 < bound < cfg.push.max_impulse
        assert pushed_walk(problem, x0, s, bound, sign)[0] == Outcome.COMPLETED
        above = pushed_walk(problem, x0, s, bound + cfg.push.tolerance, sign)
        assert above[0] != Outcome.COMPLETED and above == (code, step)


def test_an_infeasible_direction_tips_the_foot_at_any_size():
    """With the massless foot and no impulsive ankle torque (the paper's impact assumptions), the
    impulsive ground reaction is linear in the impulse: its sign (I_Rz > 0, the ground pushes) and its
    centre -h_p I_Rx / I_Rz (on the foot) do not depend on the size. A forward push at the hip at
    mid-step would need the ground to pull: the foot lifts however small the push."""
    _, problem, x0 = _setup()
    for impulse in (0.01, 1.0, 10.0):
        assert pushed_walk(problem, x0, 0.5, impulse, 1.0) == (Outcome.TOOK_OFF, 1)


def test_a_forward_push_speeds_law_1_up(tmp_path):
    """Law 1 lets a push through to sdot (the GSN's push_x column: +0.09 1/s per N s summed over the
    steps): the next impact's sdot_k(1) rises with the forward impulse."""
    cfg, problem, x0 = _setup()
    ends = []
    for ix in (0.0, 2.0, 5.0):
        out = hy.simulate_steps(x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
                                problem.lp, problem.ctrl, 1, 1e-9, 1e-9, 30.0, False, 0, np.zeros(1), 0.0,
                                push_vector(0.1, ix, 0.0, "hip"), *hy.tangent_work(0))
        assert out[0] == Outcome.COMPLETED
        ends.append(out[6][0, step_table.T_SD1])
    assert ends[0] < ends[1] < ends[2]
    curve = push_curve(cfg)
    from copwalk.storage.robustness import read_push, write_push

    write_push(tmp_path / "p.h5", [curve], curve.config_yaml, "0" * 16)
    back = read_push(tmp_path / "p.h5")[0]
    assert np.array_equal(back.forward, curve.forward) and back.point == "hip" and back.law == 1
    assert np.array_equal(back.forward_outcome, curve.forward_outcome)
