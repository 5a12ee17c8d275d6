"""The CoP behind docs/robustness.md's "Finite pushes": the plant's largest CoP in the pushed step and
law 2's time on a foot limit, for forward 0.2 s pushes at s = 0.5, and the outcome of small backward
0.2 s pushes that span the impact.

    python tools/push_finite_cop.py
"""

from __future__ import annotations

import numpy as np

from copwalk.analysis.push import _start_state, push_vector
from copwalk.config import load_config
from copwalk.core import hybrid as hy
from copwalk.core.step_table import T_COPMAX, T_LIMIT_TIME
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

D = 0.2


def walk(problem, s, impulse, n=3):
    out = hy.simulate_steps(_start_state(problem), 0.0, np.zeros(2), problem.pc, problem.pp,
                            problem.reference.coeffs, problem.cop, problem.closed_loop_lp, problem.ctrl, n,
                            problem.config.sim.rtol, problem.config.sim.atol, problem.config.sim.max_time, False, 0,
                            np.zeros(n), problem.restart, push_vector(s, impulse, 0.0, "hip", D), *hy.tangent_work(0))
    return Outcome(int(out[0])).label, int(out[2]), out[6]


if __name__ == "__main__":
    for law in (1, 2):
        problem = Problem.from_config(load_config(None, [f"control.law={law}"]))
        for impulse in (0.5, 1.5):
            label, step, table = walk(problem, 0.5, impulse)
            print(f"law {law}: forward {impulse} N s over {D} s at s = 0.5: {label} (step {step}), plant CoP max in "
                  f"step 1 {table[0, T_COPMAX]:.4f} m, law 2's time on a foot limit {table[0, T_LIMIT_TIME]:.3g} s")
        for impulse in (0.001, 0.06):
            label, step, _ = walk(problem, 0.7, -impulse)
            print(f"law {law}: backward {impulse} N s over {D} s at s = 0.7: {label} (step {step})")
