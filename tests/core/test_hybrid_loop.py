"""The hybrid loop's kernels (copwalk.core.hybrid, copwalk.core.events): the guards that end a run at a
step's start, the internal codes, and the bookkeeping of the driver's Result (one recorded point per
accepted step, the switch counts, the step rows chained by their impacts)."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.analysis.simulate import no_push, run
from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import events as ev
from copwalk.core import hybrid as hy
from copwalk.core import status
from copwalk.core import step_table as st
from copwalk.outcomes import Outcome
from copwalk.problem import Problem


def _guards(**nonpositive):
    g = np.ones(ev.N_G)
    for name, value in nonpositive.items():
        g[getattr(cl, name) if name != "E_PHASE" else ev.E_PHASE] = value
    return g


def test_violated_names_the_first_guard_that_ends_the_run():
    """A guard at <= 0 ends the run with its outcome, the lowest index first; the impact, law 2's switch
    and the push are not outcomes (they are handled as events)."""
    assert ev.violated(_guards()) == status.CONTINUE
    assert ev.violated(_guards(E_IMPACT=-1.0, E_MODE=-1.0, E_PHASE=-1.0)) == status.CONTINUE
    assert ev.violated(_guards(E_TOOK_OFF=0.0)) == status.TOOK_OFF  # <= 0: on the guard is past it
    assert ev.violated(_guards(E_FELL=-1.0, E_HEEL=-1.0)) == status.COP_OUTSIDE  # E_HEEL < E_FELL
    assert ev.violated(_guards(E_FELL=-1.0, E_MISSED=-1.0, E_MODE=-1.0)) == status.FELL_BACK
    assert ev.violated(_guards(E_MISSED=-1e-300)) == status.GUARD_MISSED
    assert ev.violated(_guards(E_SING=np.nan)) == status.CONTINUE  # nan is not <= 0 (the finiteness check's)


def test_internal_codes_are_never_outcomes():
    internal = {status.CONTINUE, status.IMPACT, status.SECTION}
    assert len(internal) == 3
    assert not internal & {int(o) for o in Outcome}


@pytest.fixture(scope="module", params=[1, 2], ids=["law1", "law2"])
def result(request):
    law = request.param
    cfg = load_config(None, [f"control.law={law}", "control.kvs=2"])
    problem = Problem.from_config(cfg)
    sim = cfg.sim
    n = 3
    out = hy.simulate_steps(problem.initial_state(), 0.0, np.zeros(2), problem.pc, problem.pp,
                            problem.reference.coeffs, problem.cop, problem.lp, problem.ctrl, n, sim.rtol, sim.atol,
                            sim.max_time, True, 0, np.zeros(n), problem.restart, no_push(), *hy.tangent_work(0))
    return law, out


def test_the_result_is_a_named_tuple_of_the_run(result):
    law, out = result
    assert isinstance(out, hy.Result)
    code, *_ = out  # callers unpack it as a tuple
    assert code == out.code == status.COMPLETED
    assert out.step == 3 and out.table.shape == (3, st.N_T)
    assert out.counts.dtype == np.int64 and out.counts.shape == (hy.N_C,)
    if law == 2:  # law 2 at K_vs = 2 switches branch in the first step (docs/simulation.md)
        assert out.counts[hy.C_SWITCHES] > 0
    assert out.counts[hy.C_SWITCHES] == out.table[:, st.T_SWITCHES].sum()


def test_each_accepted_step_records_one_point(result):
    """Each step's start, then one point per accepted step: its end, or the event on it (an impact, a
    switch of law 2's branch): a point lost or doubled by the driver shows here."""
    _, out = result
    rows = out.table.shape[0]
    assert out.rec.shape == (st.N_TS, rows + out.counts[hy.C_ACCEPTED])
    t = out.rec[st.TS_T]
    assert np.all(np.diff(t) >= 0.0)
    starts = np.flatnonzero(np.diff(out.rec[st.TS_STEP]) != 0) + 1
    assert np.array_equal(t[starts], out.table[1:, st.T_T0])  # a step starts at its predecessor's impact
    assert np.array_equal(out.table[:-1, st.T_TIMPACT], out.table[1:, st.T_T0])
    assert out.counts[hy.C_RHS] >= 6 * (out.counts[hy.C_ACCEPTED] + out.counts[hy.C_REJECTED])


@pytest.mark.parametrize("s_push, outcome", [(0.5, Outcome.GUARD_MISSED), (0.4999, Outcome.COMPLETED),
                                             (0.5001, Outcome.GUARD_MISSED)])
def test_the_earliest_guard_wins_and_a_tie_goes_to_the_lower(s_push, outcome):
    """A missed-impact guard crafted at s = 0.5 (E_MISSED = 0.5 - s) and a Poincare section (E_PHASE =
    s_push - s with PU_STOP): the earlier root ends the run; at s_push = 0.5 the two guards are the same
    function of the state, their roots tie, and the lower guard index (E_MISSED) wins."""
    problem = Problem.from_config(load_config()).with_ctrl(K_MISSED_S=0.5)
    push = no_push()
    push[hy.PU_STEP] = 1
    push[hy.PU_S] = s_push
    push[hy.PU_STOP] = 1.0
    sim = run(problem, steps=2, record=False, push=push)
    assert sim.outcome == outcome and sim.outcome_step == 1
    assert sim.outcome_s == pytest.approx(min(s_push, 0.5), abs=1e-9)


def test_a_grown_record_buffer_loses_no_point():
    """One step at rtol = 1e-11 takes more accepted steps than the 1024 points the buffer of a one-step
    run starts with, so the record grows mid-step (the integration returns to the driver to grow it);
    a three-step run, whose buffer holds its first step, records the same first-step points."""
    cfg = load_config(None, ["sim.rtol=1e-11", "sim.atol=1e-11"])
    problem = Problem.from_config(cfg)
    sim = cfg.sim

    def walk(n):
        return hy.simulate_steps(problem.initial_state(), 0.0, np.zeros(2), problem.pc, problem.pp,
                                 problem.reference.coeffs, problem.cop, problem.lp, problem.ctrl, n, sim.rtol,
                                 sim.atol, sim.max_time, True, 0, np.zeros(n), problem.restart, no_push(),
                                 *hy.tangent_work(0))

    one, three = walk(1), walk(3)
    assert one.code == three.code == status.COMPLETED
    points = one.rec.shape[1]
    assert points > 1024 and points == 1 + one.counts[hy.C_ACCEPTED]
    assert np.array_equal(one.rec, three.rec[:, :points])
    assert np.array_equal(one.table[0], three.table[0], equal_nan=True)


def test_plain_and_tangent_runs_share_one_compiled_loop(result):
    """A plain run passes the tangents' scratch arrays too (hy.tangent_work(0)) and prunes its tangents at
    run time (ncol = 0), so the core laws' plain runs and their runs with tangent columns are one
    specialisation of the driver, not two (docs/compile.md, "The cold test suite": the suite's Floquet
    setup 104.2 -> 84.4 s CPU cold)."""
    import numba

    from copwalk.analysis.floquet import one_step
    from copwalk.core.cl_laws import tag_of

    law, _ = result
    problem = Problem.from_config(load_config(None, [f"control.law={law}", "control.kvs=2"]))
    outcome, *_ = one_step(problem, problem.initial_state()[:10], np.eye(12)[:, :2])
    assert outcome == Outcome.COMPLETED
    core = numba.typeof(tag_of(problem.closed_loop_lp))
    loops = [sig for sig in hy._simulate_steps.signatures if sig[-1] == core]
    assert len(loops) == 1, loops
