"""The step a closed form of law 2 with a toe roll would use (copwalk optimize refuses law 2 with a toe
roll; docs/toe-rotation.md): law 2's free branch on [0, s_r] in closed form (Lambert's W, as
copwalk.optimize.gait.law2_step), then the rotation sub-phase's rows, affine in zeta (the CoP at the toe
whatever the law), chained by the RK4 of law 1's closed form (gait._rk4_affine on the toe rows). Where law
2's CoP stays inside the foot in the flat sub-phase (a foot long enough, as tests/optimize/
test_law2_and_gsn.py's) this composite is the kernel's law-2 step to 1e-10 at grid 500, the difference
falling as h^4 (the kernel's RK4 on the free branch); on the paper's foot law 2's CoP saturates at both
edges before s_r for these targets and the composite is not the motion (the design's COP_MARGIN
constraint would exclude those gaits)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import lambertw

from copwalk.config import load_config, with_overrides
from copwalk.core import zd_table as zt
from copwalk.core import zero_dynamics as zd
from copwalk.optimize import gait as G
from copwalk.problem import Problem

BIG_FOOT = ["robot.foot.heel=0.6", "robot.foot.toe=0.8"]
TARGET = 3.0


def _composite(extra, kvs, target, grid, x0s):
    """sdot(1) of the composite step from each sdot(0) in x0s, on the optimiser's toe-roll table."""
    cfg = with_overrides(load_config("configs/toe-roll.yaml"), [*extra, "control.law=1", f"analysis.grid={grid}"])
    seen = {}
    cyclic_step = G.cyclic_step

    def keep(table, alpha, *args, **kw):  # the table the evaluator builds (law 1's rows, toe rows after s_r)
        seen["table"] = table
        return cyclic_step(table, alpha, *args, **kw)

    ev = G.Evaluator(cfg, grid)
    try:
        G.cyclic_step = keep
        ev.gait(cfg)
    finally:
        G.cyclic_step = cyclic_step
    table = seen["table"]
    toe = table[3 * ev.n_flat:]
    s = toe[:, zt.C_S]
    P, Q = G._coefficients(toe)
    M, N, _ = G._rk4_affine(P, Q, s[2::3] - s[0::3])
    A, B = G._chain(M, N)
    s_r = float(toe[0, zt.C_S])
    out = []
    for x0 in x0s:
        beta = 1.0 - x0 / target
        y = float(np.real(-lambertw(-beta * np.exp(-beta - kvs * s_r / target)) / beta))
        sd_r = target - (target - x0) * y
        out.append(float(np.sqrt(2.0 * (A[-1] * 0.5 * sd_r * sd_r + B[-1]))))
    return np.array(out), s_r


def _kernel(extra, target, grid, x0s, s_r):
    cfg = with_overrides(load_config("configs/toe-roll.yaml"),
                         [*extra, "control.law=2", f"control.target={target}", f"analysis.grid={grid}"])
    pr = Problem.from_config(cfg)
    ends, cops = [], []
    for x0 in x0s:
        st = pr.zero_dynamics().step(x0, record=True)
        assert st.outcome.name == "COMPLETED"
        cur = np.real(st.curve)
        flat = cur[:, zd.RC_S] < s_r
        ends.append(st.sdot1)
        cops.append((cur[flat, zd.RC_COP].min(), cur[flat, zd.RC_COP].max()))
    return np.array(ends), cops, float(pr.config.control.kvs)


@pytest.mark.parametrize("grid", [500])
def test_law2_toe_step_is_the_free_branch_then_the_affine_toe_rows(grid):
    x0s = np.array([0.8, 0.9, 1.1]) * TARGET
    kvs = float(load_config().control.kvs)
    comp, s_r = _composite(BIG_FOOT, kvs, TARGET, grid, x0s)
    kern, cops, kvs_k = _kernel(BIG_FOOT, TARGET, grid, x0s, s_r)
    assert kvs_k == kvs
    assert all(-0.6 < lo and hi < 0.8 for lo, hi in cops)  # the free branch: the CoP inside the foot before s_r
    assert np.max(np.abs(kern - comp)) < 1e-10, kern - comp
    comp2, _ = _composite(BIG_FOOT, kvs, TARGET, 2 * grid, x0s)
    kern2, _, _ = _kernel(BIG_FOOT, TARGET, 2 * grid, x0s, s_r)
    assert np.max(np.abs(kern2 - comp2)) < np.max(np.abs(kern - comp)) / 8  # the kernel's RK4: h^4


def test_on_the_paper_foot_law_2_saturates_before_s_r_and_the_composite_misses():
    """configs/toe-roll.yaml with a constant target 2.4: law 2's CoP reaches both foot edges in the flat
    sub-phase, so its motion is not the free branch and the composite misses the kernel by far."""
    x0s = np.array([0.7554 * 2.4])
    kvs = float(load_config().control.kvs)
    comp, s_r = _composite([], kvs, 2.4, 500, x0s)
    kern, cops, _ = _kernel([], 2.4, 500, x0s, s_r)
    assert cops[0][0] <= -0.06 + 1e-9 and cops[0][1] >= 0.2 - 1e-9
    assert abs(kern[0] - comp[0]) > 1e-2
