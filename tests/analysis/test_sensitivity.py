"""Derivatives of the gait with respect to config keys (complex step + implicit-function theorem)
against central differences of the whole pipeline (copwalk.analysis.poincare.analyse), Richardson
extrapolated so that their own truncation error is far below the tolerance."""

from __future__ import annotations

import pytest

from copwalk.analysis.poincare import analyse
from copwalk.analysis.sensitivity import QUANTITIES, key_value, numeric_keys, sensitivities
from copwalk.config import load_config, with_overrides
from copwalk.errors import ConfigError

TOL = 1e-6  # relative (issue 10)
# A derivative that is zero in the physics (e.g. the step duration's on K_vs when the cycle ends on the
# target) has no relative error: below an elasticity of 1e-3 it is compared to 1e-9 in elasticity
# (the differences' rounding noise is ~1e-12 there).
ELASTICITY_FLOOR = 1e-3


def central_difference(cfg, key, quantities=QUANTITIES, one_sided=False):
    v0 = key_value(cfg, key)
    e = 1e-4 * max(abs(v0), 1e-2)

    def at(v):
        r = analyse(with_overrides(cfg, {key: v}))
        return {q: getattr(r, q) for q in quantities}

    if one_sided:  # cop.start sits on the heel: the profile is only defined inside the foot
        f0 = at(v0)
        d = [{q: (at(v0 + h)[q] - f0[q]) / h for q in quantities} for h in (e, e / 2)]
        return {q: 2 * d[1][q] - d[0][q] for q in quantities}
    d = []
    for h in (e, e / 2):
        p, m = at(v0 + h), at(v0 - h)
        d.append({q: (p[q] - m[q]) / (2 * h) for q in quantities})
    return {q: (4 * d[1][q] - d[0][q]) / 3 for q in quantities}


def assert_agrees(sens, cfg, key, quantities=QUANTITIES, one_sided=False):
    fd = central_difference(cfg, key, quantities, one_sided)
    v0 = key_value(cfg, key)
    for q in quantities:
        exact, ref = sens.derivatives[key][q], fd[q]
        floor = ELASTICITY_FLOOR * abs(sens.values[q]) / max(abs(v0), 1e-3)
        assert abs(exact - ref) <= TOL * max(abs(ref), floor), (key, q, exact, ref)


# Law 2's complex-typed step (its sub-steps and switches in complex arithmetic) is a compile of its own,
# about 20 CPU s cold, that nothing else in the fast suite needs: the complex step keeps law 1 (the
# default) in the fast suite (here, and `poincare --sensitivity` in tests/cli), law 2's cases are slow
# checks (docs/compile.md).
LAW2_SLOW = pytest.mark.slow
FAST_CASES = [  # law, key, quantities
    (1, "robot.shank.inertia", ("fixed_point", "slope", "basin_max")),  # the upper edge's binding s moves
    pytest.param(2, "control.kvs", ("slope", "fixed_point"), marks=LAW2_SLOW),
    pytest.param(2, "cop.end", ("fixed_point", "mean_speed", "step_duration"), marks=LAW2_SLOW),
]


@pytest.mark.parametrize("law,key,quantities", FAST_CASES)
def test_derivatives_equal_central_differences(law, key, quantities):
    cfg = load_config(None, [f"control.law={law}", "control.kvs=2"])
    assert_agrees(sensitivities(cfg, [key]), cfg, key, quantities)


def test_a_complex_step_compiles_one_complex_step_per_law():
    """A key that leaves alpha real (a robot key) starts the complex table's step from a real zeta(0) (the
    real fixed point); it goes in complex, so the law's step has one complex specialisation, not two
    (docs/compile.md: a second one was about a third of the complex step's compile)."""
    from numba import types

    from copwalk.core import zd_laws
    from copwalk.problem import Problem

    cfg = load_config(None, ["control.law=1"])
    sensitivities(cfg, ["robot.shank.inertia", "path.alpha"])  # alpha real, then complex
    run = zd_laws.law_entries(Problem.from_config(cfg).lp).run
    complex_table = [sig for sig in run.signatures if sig[0].dtype == types.complex128]
    assert complex_table and all(sig[2] == types.complex128 for sig in complex_table), run.signatures


KEYS = ["robot.thigh.mass", "robot.torso.com", "robot.shank.inertia", "robot.foot.height", "robot.rotor_inertia",
        "path.alpha", "path.q_end[1]", "path.q_mid[2]", "path.dq_end[4]", "cop.start", "cop.end"]


@pytest.mark.slow
@pytest.mark.parametrize("law", [1, 2])
def test_every_quantity_on_eleven_keys(law):
    cfg = load_config(None, [f"control.law={law}", "control.kvs=2"])
    keys = KEYS + (["control.kvs"] if law == 2 else [])
    sens = sensitivities(cfg, keys)
    for key in keys:
        assert_agrees(sens, cfg, key, one_sided=key == "cop.start")


@LAW2_SLOW
def test_slope_derivative_in_kvs_is_the_closed_form():
    """Delta = exp(-K_vs T) / alpha with T the step duration: d Delta / d K_vs = -(T + K_vs dT/dK_vs) Delta."""
    cfg = load_config(None, ["control.law=2", "control.kvs=2"])
    sens = sensitivities(cfg, ["control.kvs"])
    d, v = sens.derivatives["control.kvs"], sens.values
    closed = -(v["step_duration"] + 2.0 * d["step_duration"]) * v["slope"]
    assert d["slope"] == pytest.approx(closed, rel=1e-9)


def test_all_expands_to_every_numeric_key_and_full_order_keys_are_zero():
    cfg = load_config(None, ["control.law=2"])
    keys = numeric_keys(cfg)
    assert "control.kvs" in keys and "path.alpha" in keys and "robot.thigh.mass" in keys
    assert not any(k.startswith(("sim.", "plant_error.")) for k in keys)
    sens = sensitivities(cfg, ["plant_error.thigh.mass", "sim.speed_factor"])  # the plant never reaches (36)
    assert all(v == 0.0 for k in sens.keys for v in sens.derivatives[k].values())


@pytest.mark.parametrize("key,message", [
    ("path.alpah", "did you mean 'path.alpha'"),
    ("path.q_end", "give one item"),
    ("path.q_end[9]", "out of range"),
    ("robot", "is a section"),
    ("control.law", "not a real number"),
])
def test_bad_keys_are_one_clear_error(key, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace("[", r"\[")):
        sensitivities(load_config(), [key])
