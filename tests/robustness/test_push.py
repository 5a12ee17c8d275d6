"""Push recovery: the bisection's bound is survived and the next impulse up is not; pushes act as
impulses (a forward push speeds law 1's step up)."""

from __future__ import annotations

import numpy as np

from copwalk.analysis.push import _start_state, push_curve, pushed_walk
from copwalk.config import load_config
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

FAST = ["push.phases=1", "push.tolerance=2", "push.recovery_steps=2", "push.max_impulse=40"]


def test_the_bound_is_survived_and_one_tolerance_above_is_not(tmp_path):
    cfg = load_config(None, FAST)
    curve = push_curve(cfg)
    problem = Problem.from_config(cfg)
    x0 = _start_state(problem)
    s = float(curve.phases[0])
    for bound, sign, code in ((curve.forward[0], 1.0, curve.forward_outcome[0]),
                              (curve.backward[0], -1.0, curve.backward_outcome[0])):
        assert 0.0 < bound < cfg.push.max_impulse
        assert pushed_walk(problem, x0, s, bound, sign)[0] == Outcome.COMPLETED
        above = pushed_walk(problem, x0, s, bound + cfg.push.tolerance, sign)[0]
        assert above != Outcome.COMPLETED and above == code
    from copwalk.storage.robustness import read_push, write_push

    write_push(tmp_path / "p.h5", [curve], curve.config_yaml, "0" * 16)
    back = read_push(tmp_path / "p.h5")[0]
    assert np.array_equal(back.forward, curve.forward) and back.point == "hip" and back.law == 1


def test_a_forward_push_speeds_law_1_up():
    """Law 1 lets a push through to sdot (the GSN's push_x column: +0.09 1/s per N s summed over the
    steps); the next impact's sdot_k(1) rises with a forward impulse and falls with a backward one."""
    from copwalk.analysis.push import push_vector
    from copwalk.core import hybrid as hy

    cfg = load_config(None, FAST)
    problem = Problem.from_config(cfg)
    x0 = _start_state(problem)
    ends = []
    for ix in (-5.0, 0.0, 5.0):
        out = hy.simulate_steps(x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
                                problem.lp, problem.ctrl, 1, 1e-9, 1e-9, 30.0, False, 0, np.zeros(1), 0.0,
                                push_vector(0.5, ix, 0.0, "hip"))
        assert out[0] == Outcome.COMPLETED
        ends.append(out[6][0, hy.T_SD1])
    assert ends[0] < ends[1] < ends[2]
