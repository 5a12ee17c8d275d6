"""The control-law contract (copwalk.problem.laws.ControlLaw), checked on every registered law: laws 1
and 2 and the test-only law 3 of tests/law3.py, which is defined there and nowhere else (the proof
that docs/architecture.md's file count for a new law is true).

For each law: the exact slope of the reduced map against central differences of the map, the closed
loop against the zero dynamics on the cycle, the full-order dominant Floquet multiplier against the
reduced slope, and the JSON summary and titles naming the law. Every law brings its closed-loop hooks
(LawKernels.cl_sddot, cl_gradient), compiled into the full-order loop by its tag (laws 1 and 2 of
copwalk.core share one loop, dispatched at run time on the code; law 3 has its own): a law without one
is refused at its declaration, an unregistered code before anything runs, never run as another law."""

from __future__ import annotations

import json
import math

import numba
import numpy as np
import pytest
from click.testing import CliRunner
from numba import types
from numba.core.errors import TypingError

from copwalk.analysis.floquet import floquet
from copwalk.analysis.poincare import analyse
from copwalk.analysis.simulate import no_push, simulate
from copwalk.cli import main
from copwalk.config import load_config
from copwalk.core import cl_laws
from copwalk.core import closed_loop as cl
from copwalk.core import closed_loop_jacobian as clj
from copwalk.core import hybrid as hy
from copwalk.core import laws as core_laws
from copwalk.core import status
from copwalk.core import zd_laws
from copwalk.core import zd_table as zt
from copwalk.core.laws import LP_FLAGS, LawKernels
from copwalk.plots.common import law_label
from copwalk.problem import Problem
from copwalk.problem.laws import LAWS, ControlLaw, law_of
from tests import law3

CODES = sorted({*LAWS, law3.LAW_SERVO})  # every registered law, and the test-only law 3
# the full-order items: a law outside copwalk compiles its own closed loop (about 60 s cold, plain and with
# tangents), so law 3's run with the slow checks (pytest -m slow); laws 1 and 2 in the fast default
FULL_ORDER_CODES = [pytest.param(c, marks=pytest.mark.slow) if c not in LAWS else c for c in CODES]


@pytest.fixture(scope="module", autouse=True)
def with_law3():
    """Law 3 registered while this module runs (for the rest of the suite code 3 stays unknown)."""
    with law3.registered():
        yield
SMALL = ("analysis.grid=200", "analysis.phase_curves=2", "analysis.map_samples=6")


def config(code: int, *extra: str):
    return load_config(None, [f"control.law={code}", *law_of(code).example, *extra])


@pytest.fixture(scope="module")
def cycles():
    """The reduced analysis of each law's example, at the default grid."""
    return {code: analyse(config(code)) for code in CODES}


def test_the_test_law_is_registered_with_the_others():
    assert CODES == sorted(LAWS) == [1, 2, law3.LAW_SERVO]
    assert core_laws.KERNELS[law3.LAW_SERVO] is law3.KERNELS
    # its step is compiled (and cached by numba) under a hash of its definition, not its bare code: a
    # changed law 3 never runs a step compiled from an older one
    key = core_laws.STEP_KEYS[law3.LAW_SERVO]
    assert key not in (1, 2, 3) and core_laws.STEP_KEYS[1] == 1 and core_laws.STEP_KEYS[2] == 2
    other = LawKernels(0, *law3.KERNELS[1:])
    assert core_laws.compile_key(law3.LAW_SERVO, other) != key


@pytest.mark.parametrize("code", CODES)
def test_exact_slope_is_the_central_difference_of_the_map(code, cycles):
    r = cycles[code]
    assert r.status == "cycle"
    zdyn = Problem.from_config(config(code)).zero_dynamics()
    x = r.fixed_point
    # law 2's map converges to first order only at its cycle (differences off by 2.3e-4, 2.3e-5, 2.3e-6
    # of the slope at h = 1e-3, 1e-4, 1e-5 x: its second derivative jumps there), so a small step
    h = 1e-7 * x
    fd = (zdyn.return_map(x + h)[0] - zdyn.return_map(x - h)[0]) / (2.0 * h)
    assert zdyn.return_map(x)[0] == pytest.approx(x, rel=1e-10)  # a fixed point of the map
    assert r.slope == pytest.approx(fd, rel=1e-6, abs=1e-9)


def test_law3_slope_is_its_closed_form(cycles):
    """d zeta(1) / d zeta(0) = exp(-K_3 T), so Delta = exp(-K_3 T) / alpha^2 (tests/law3.py)."""
    r = cycles[law3.LAW_SERVO]
    k3 = config(law3.LAW_SERVO).control.kvs
    assert r.slope == pytest.approx(math.exp(-k3 * r.step_duration) / r.alpha ** 2, rel=1e-8)


@pytest.mark.parametrize("code", FULL_ORDER_CODES)
def test_closed_loop_walks_the_reduced_cycle(code, cycles):
    cfg = config(code, "sim.speed_factor=1", "sim.steps=3")
    sim = simulate(cfg)
    assert sim.outcome.label == "completed"
    assert sim.cycle_sdot_end == cycles[code].fixed_point
    np.testing.assert_allclose(sim.sdot_end, cycles[code].fixed_point, rtol=2e-3)


@pytest.mark.parametrize("code", FULL_ORDER_CODES)
def test_full_order_dominant_multiplier_is_the_reduced_slope(code, cycles):
    fl = floquet(config(code))
    assert fl.converged
    slope = cycles[code].slope
    assert abs(fl.dominant.real - slope) <= fl.multiplier_error[0] + 1e-8 * abs(slope)


@pytest.mark.parametrize("code", CODES)
def test_json_and_titles_name_the_law(code, cycles):
    law = law_of(code)
    sets = [a for s in (f"control.law={code}", *law.example, *SMALL) for a in ("--set", s)]
    res = CliRunner().invoke(main, ["poincare", *sets, "--no-save", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["law"] == code
    cfg = config(code)
    for key in law.keys:  # the law's parameters, as configured
        want, got = getattr(cfg.control, key), data[key]
        assert got == want or (isinstance(want, float) and got == f"{want:g}")  # a target as its label
    text = CliRunner().invoke(main, ["poincare", *sets, "--no-save"])
    assert text.exit_code == 0 and law.label in text.stdout.splitlines()[0]
    title = law_label(cycles[code])
    assert title.startswith(f"law {code}")
    for p in law.shown:
        if p.brief:
            assert p.tex in title


@pytest.mark.parametrize("code", FULL_ORDER_CODES)
def test_simulate_json_names_the_law(code):
    law = law_of(code)
    sets = [a for s in (f"control.law={code}", *law.example, *SMALL) for a in ("--set", s)]
    sim = CliRunner().invoke(main, ["simulate", *sets, "--steps", "1", "--no-save", "--json"])  # the full order
    assert sim.exit_code == 0, sim.output
    assert json.loads(sim.stdout)["law"] == code and json.loads(sim.stdout)["outcome"] == "completed"


def test_an_unknown_code_is_one_line_and_exit_2():
    res = CliRunner().invoke(main, ["poincare", "--set", "control.law=9", "--no-save"])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "control.law" in lines[0] and "9 is not a control law" in lines[0], res.output


def test_a_law_without_a_hook_is_refused_at_its_declaration():
    for i, hook in enumerate(LawKernels._fields[1:], start=1):  # each hook dropped in turn
        kernels = LawKernels(*(None if j == i else k for j, k in enumerate(law3.KERNELS)))
        with pytest.raises(TypeError, match=f"LawKernels without the hook.*{hook}"):
            ControlLaw(7, "broken", "here", (), law3.pack, kernels)
    with pytest.raises(TypeError):  # a hook left out altogether
        LawKernels(law3.KERNELS.flags, law3.servo_row, law3.servo_dsdd)
    with pytest.raises(TypeError, match="missing pack"):
        ControlLaw(7, "broken", "here", (), None, law3.KERNELS)


def test_the_step_refuses_an_unregistered_code_or_foreign_flags():
    problem = Problem.from_config(config(1))
    zdyn = problem.zero_dynamics(200)
    lp = zdyn.lp.copy()
    lp[core_laws.LP_CODE] = 9.0
    with pytest.raises(zd_laws.UnknownLawError, match="law code 9"):
        zd_laws.run_step(zdyn.table, lp, 2.0, zdyn.l_min, zdyn.l_max, False, zdyn.p, zdyn.reference.coeffs,
                         zdyn.cop)
    lp = zdyn.lp.copy()
    lp[LP_FLAGS] = float(core_laws.LF_READS_SPEED)  # law 1 packed with another law's flags
    with pytest.raises(zd_laws.UnknownLawError, match="flags"):
        zd_laws.run_step(zdyn.table, lp, 2.0, zdyn.l_min, zdyn.l_max, False, zdyn.p, zdyn.reference.coeffs,
                         zdyn.cop)
    with pytest.raises(TypingError, match="no zero-dynamics kernels registered for law code 9"):
        zt.kernels_of(types.literal(9))
    with pytest.raises(TypingError, match="must be a literal"):
        zt.kernels_of(types.int64)


def test_the_closed_loop_refuses_an_unregistered_code_or_foreign_flags():
    """The full-order loop is compiled for the law of its tag: an unknown code or flags that are not its
    kernels' are refused before anything runs; an untagged or unregistered law is a typing error."""
    problem = Problem.from_config(config(1))
    lp = problem.lp.copy()
    lp[core_laws.LP_CODE] = 9.0
    args = (problem.initial_state(), 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop)
    rest = (problem.ctrl, 1, 1e-6, 1e-6, 10.0, False, 0, np.zeros(1), 0.0, no_push(), None, None)
    with pytest.raises(cl_laws.UnknownClosedLoopLaw, match="law code 9"):
        hy.simulate_steps(*args, lp, *rest)
    lp = problem.lp.copy()
    lp[LP_FLAGS] = float(core_laws.LF_READS_SPEED)
    with pytest.raises(cl_laws.UnknownClosedLoopLaw, match="flags"):
        hy.simulate_steps(*args, lp, *rest)
    with pytest.raises(TypingError, match="pass its tag"):
        cl_laws.closed_loop_kernels(types.literal(1))
    with pytest.raises(TypingError, match="no closed-loop kernels registered for law key 9"):
        cl_laws.closed_loop_kernels(cl_laws.LawTagType(9))
    with pytest.raises(TypingError, match="law key 1 is a core law's"):  # no loop of its own for a core law
        cl_laws.closed_loop_kernels(cl_laws.LawTagType(1))


@pytest.mark.slow  # 7 s cold: law 3's own closed loop and its Jacobian, compiled for this test alone
def test_law3s_closed_loop_is_its_own_hooks():
    """Law 3's closed loop is its own hooks' (a servo on sdot), not another law's."""
    law = Problem.from_config(config(law3.LAW_SERVO))
    x = law.initial_state()
    dx, aux, code = cl.closed_loop(x, law.pc, law.pp, law.reference.coeffs, law.cop, law.lp, law.ctrl,
                                   core_laws.NATURAL)
    kvs, ref = law.lp[core_laws.LP_KVS], law.lp[core_laws.LP_SEG]
    assert code == 0 and dx[cl.X_SD] == kvs * (ref - x[cl.X_SD])
    jac, _, code = clj.closed_loop_jacobian(x, law.pc, law.pp, law.reference.coeffs, law.cop, law.lp, law.ctrl,
                                            core_laws.NATURAL)
    assert code == 0 and list(jac[5]) == [0.0] * 11 + [-kvs]


def test_the_core_laws_share_one_loop_and_another_law_has_its_own():
    """Laws 1 and 2 (copwalk.core) run in one compiled closed loop, their hooks chosen at run time by
    lp's code; law 3 (registered outside copwalk.core) in its own, under its compile key."""
    lps = {code: Problem.from_config(config(code)).lp for code in CODES}
    tags = {code: cl_laws.tag_of(lp) for code, lp in lps.items()}
    assert tags[1] is tags[2] and tags[1].key == cl_laws.CORE_KEY
    assert numba.typeof(tags[1]) == numba.typeof(tags[2]) == cl_laws.LawTagType(cl_laws.CORE_KEY)
    assert tags[law3.LAW_SERVO].key == core_laws.STEP_KEYS[law3.LAW_SERVO]
    assert numba.typeof(tags[law3.LAW_SERVO]) != numba.typeof(tags[1])


@pytest.mark.parametrize("code", [9, law3.LAW_SERVO])
def test_the_core_loop_refuses_a_code_it_does_not_dispatch(code):
    """Inside the core laws' loop a code other than 1 or 2 (an unknown one, or law 3, which has its own
    loop) is SINGULAR with sddot NaN, never run as law 1 or 2 (tag_of refuses it before, so this is
    the compiled dispatch itself, called with the core tag)."""
    problem = Problem.from_config(config(1))
    x = problem.initial_state()
    core = cl_laws.tag_of(problem.lp)
    ok_dx, _, ok_code = cl._closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.lp,
                                        problem.ctrl, core_laws.NATURAL, core)
    assert ok_code == 0 and np.isfinite(ok_dx[cl.X_SD])  # law 1 at the same state: a number
    lp = problem.lp.copy()
    lp[core_laws.LP_CODE] = float(code)
    args = (x, problem.pc, problem.pp, problem.reference.coeffs, problem.cop, lp, problem.ctrl, core_laws.NATURAL, core)
    dx, _, status_code = cl._closed_loop(*args)
    assert status_code == status.SINGULAR and np.isnan(dx[cl.X_SD])
    _, _, status_code = clj._closed_loop_jacobian(*args)
    assert status_code == status.SINGULAR
