"""copwalk.analysis.simulate, copwalk.analysis.floquet, their storage and CLI: the full-order closed loop against the
reduced model (Sects. 3.3, 4), the energy balance, every outcome label provoked, the paper's
experiments of Figs. 7, 11-13, Floquet multipliers against Delta, and the commands."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main
from copwalk.config import config_hash, load_config
from copwalk.analysis.simulate import Simulation, simulate
from copwalk.outcomes import Outcome
from copwalk.problem import Problem
from copwalk.problem.model import Biped

MODEL_ERROR = "configs/paper-model-error.yaml"


@pytest.fixture(scope="module")
def nominal():
    """Fig. 7: law 1, no model error, sdot(0) 60 % above the cycle, 20 steps."""
    return simulate(load_config())


@pytest.fixture(scope="module")
def nominal2():
    """Fig. 11: law 2, K_vs = 20."""
    return simulate(load_config(None, ["control.law=2"]))


def _reduced_iteration(zdyn, sdot0: float, n: int) -> np.ndarray:
    """sdot_1(1) from sdot0, then sdot_{k+1}(1) = phi(sdot_k(1))."""
    out = [zdyn.step(sdot0).sdot1]
    for _ in range(n - 1):
        out.append(float(zdyn.return_map(out[-1])[0]))
    return np.array(out)


# ---- agreement with the reduced model ----------------------------------------------------------------


@pytest.mark.parametrize("law", [1, 2])
def test_nominal_run_is_the_reduced_return_map(law, nominal, nominal2):
    sim = nominal if law == 1 else nominal2
    assert sim.outcome == Outcome.COMPLETED and sim.steps_completed == 20
    zdyn = Problem.from_config(load_config(None, [f"control.law={law}"])).zero_dynamics()
    expected = _reduced_iteration(zdyn, sim.sdot0, 20)
    np.testing.assert_allclose(sim.sdot_end, expected, rtol=1e-6)
    assert np.all(sim.steps.error_end < 1e-9)  # perfect tracking all along
    np.testing.assert_allclose(sim.steps.s_end, 1.0, atol=1e-9)  # the impacts happen at s = 1
    if law == 2:
        # law 2 lands on the cycle itself, so the comparison is at the integrator's accuracy: at the
        # default rtol = 1e-9 its error on sdot_k(1) is itself ~1e-8; 1e-10 resolves the 1e-8 below
        sim = simulate(load_config(None, ["control.law=2", "sim.rtol=1e-10", "sim.atol=1e-10"]), record=False)
    np.testing.assert_allclose(sim.sdot_end[-1], sim.cycle_sdot_end, rtol=2e-3 if law == 1 else 1e-8)


@pytest.mark.parametrize("law", [1, 2])
def test_initial_tracking_error_converges_within_the_first_step(law):
    cfg = load_config(None, [f"control.law={law}", "sim.steps=6", "sim.joint_offset=[2, -2, 1.5, -1, 1]",
                             "sim.velocity_error=[10, -10, 20, 0, 5]"])
    sim = simulate(cfg)
    assert sim.outcome == Outcome.COMPLETED
    assert sim.steps.error_start[0] == pytest.approx(np.radians(2.0))
    assert sim.steps.error_end[0] < 1e-9 and np.all(sim.steps.error_start[1:] < 1e-9)
    zdyn = Problem.from_config(cfg).zero_dynamics()
    expected = [sim.sdot_end[0]]
    for _ in range(5):
        expected.append(float(zdyn.return_map(expected[-1])[0]))
    np.testing.assert_allclose(sim.sdot_end[1:], expected[1:], rtol=1e-6)
    assert abs(sim.sdot_end[0] / _reduced_iteration(zdyn, sim.sdot0, 1)[0] - 1) > 1e-4  # the error mattered


def test_record_false_gives_the_same_run(nominal):
    quick = simulate(load_config(), steps=20, record=False)
    assert quick.outcome == nominal.outcome and quick.steps_completed == nominal.steps_completed
    np.testing.assert_array_equal(quick.sdot_end, nominal.sdot_end)
    assert quick.cop_min == nominal.cop_min and quick.cop_max == nominal.cop_max
    assert quick.t.shape == (0,) and quick.q.shape == (0, 5)


def test_runs_are_deterministic(nominal):
    again = simulate(load_config())
    np.testing.assert_array_equal(again.t, nominal.t)
    np.testing.assert_array_equal(again.q, nominal.q)


# ---- energy ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("config", [None, MODEL_ERROR])
def test_energy_balance_per_step(config):
    """Work of the torques (integrated as a state) minus the impact loss = change of mechanical energy,
    with the energies recomputed here from the recorded states of the plant."""
    cfg = load_config(config, ["sim.steps=5", "sim.joint_offset=[1, 0, 0, 0, -1]"])
    sim = simulate(cfg)
    assert sim.outcome == Outcome.COMPLETED
    plant = Biped.from_config(cfg, plant=True)
    mg = plant.mass * plant.gravity

    def energy(i, k):
        kin, pot = plant.energy(sim.q[i], sim.dq[i])
        return kin + pot + mg * sim.steps.ankle_z[k]

    scale = abs(sim.steps.energy_start[0])
    for k in range(5):
        rows = np.where(sim.step == k + 1)[0]
        first, last = rows[0], rows[-1]
        work = sim.work[last]
        e_start, e_end = energy(first, k), energy(last, k)
        assert work == pytest.approx(sim.steps.work[k])
        assert work == pytest.approx(e_end - e_start, abs=1e-7 * scale)
        imp = plant.impact(sim.q[last], sim.dq[last])
        loss = plant.energy(sim.q[last], sim.dq[last])[0] - plant.energy(imp.q_plus, imp.dq_plus)[0]
        assert loss == pytest.approx(sim.steps.impact_loss[k], rel=1e-9) and loss > 0
        if k < 4:
            e_next = energy(np.where(sim.step == k + 2)[0][0], k + 1)
            assert e_next - e_start == pytest.approx(work - loss, abs=1e-7 * scale)


# ---- every outcome provoked -----------------------------------------------------------------------------

LOW_CLEARANCE = "path.q_mid=[19.97, 161.22, 25.6409, 154.93, 17.72]"  # swing foot 30 um above at s ~ 0.4

OUTCOME_CASES = {
    Outcome.COMPLETED: (None, ["sim.steps=2"]),
    Outcome.FELL_BACK: (None, ["sim.speed_factor=0.3"]),  # too slow a start
    Outcome.TOOK_OFF: (None, ["sim.speed_factor=2.2"]),  # too fast: R_z reaches 0
    # a lighter robot than the model: its CoP goes beyond l^d, here past the toe (Sect. 6.1's warning)
    Outcome.COP_OUTSIDE: (None, ["cop.start=-0.05", "cop.end=0.19", "plant_error.torso.mass=-0.3",
                                 "plant_error.torso.inertia=-0.3"]),
    # a path with 30 um of clearance, followed with the tracking errors of the heavier plant: the sole
    # grazes the ground at s = 0.41, a landing whose normal impulse is not positive on level ground ...
    Outcome.IMPOSSIBLE_IMPACT: (MODEL_ERROR, [LOW_CLEARANCE]),
    # ... and a touch-down on the stance foothold short of the step's edge when the next foothold is 1 mm lower
    Outcome.SCUFF: (MODEL_ERROR, [LOW_CLEARANCE, "terrain.distribution=table", "terrain.heights=[-0.001]"]),
    Outcome.SLIPPED: (None, ["terrain.friction=0.2"]),  # step 1 needs |R_x/R_z| up to 0.268
    Outcome.STUBBED: (None, ["terrain.distribution=table", "terrain.heights=[0.06]"]),
    Outcome.MAX_TIME: (None, ["sim.max_time=0.2"]),
    Outcome.NO_CYCLE: (None, ["cop.start=0.2", "cop.end=0.2"]),  # CoP too far forward: no cycle
}


@pytest.mark.parametrize("outcome", list(OUTCOME_CASES), ids=lambda o: o.label)
def test_outcome_is_provoked(outcome):
    config, overrides = OUTCOME_CASES[outcome]
    sim = simulate(load_config(config, ["sim.steps=3", *overrides]), record=False)
    assert sim.outcome == outcome
    assert sim.summary()["outcome"] == outcome.label
    if outcome not in (Outcome.COMPLETED, Outcome.NO_CYCLE):
        assert sim.steps_completed == 0 and sim.outcome_step == 1
        assert 0.0 < sim.outcome_s < 1.0
        assert len(sim.steps) == 1  # the failing step has its row
    if outcome == Outcome.TOOK_OFF:
        assert sim.min_rz == pytest.approx(0.0, abs=1e-6)
    if outcome == Outcome.COP_OUTSIDE:
        assert sim.cop_max == pytest.approx(0.2 + 1e-6, abs=1e-9)
    if outcome == Outcome.MAX_TIME:
        assert sim.outcome_time == 0.2
    if outcome == Outcome.SCUFF:
        assert sim.outcome_s < 0.9


def test_every_outcome_label_is_covered():
    """The ones not in OUTCOME_CASES are provoked with crafted kernel inputs in test_hybrid.py."""
    from copwalk.outcomes import SIMULATION

    crafted = {Outcome.SINGULAR, Outcome.GUARD_MISSED, Outcome.NOT_FINITE}
    assert set(OUTCOME_CASES) | crafted == set(SIMULATION)


def test_the_low_clearance_path_completes_without_model_error():
    sim = simulate(load_config(None, [LOW_CLEARANCE, "sim.steps=2"]), record=False)
    assert sim.outcome == Outcome.COMPLETED


# ---- the paper's experiments ----------------------------------------------------------------------------


def test_fig7_law1_nominal(nominal):
    """CoP linear from -0.06 to 0.18 m every step; sdot_k(1) decreases to the cycle."""
    np.testing.assert_allclose(nominal.steps.cop_min, -0.06, atol=1e-9)
    np.testing.assert_allclose(nominal.steps.cop_max, 0.18, atol=1e-9)
    assert np.all(np.diff(nominal.sdot_end) < 0)
    assert np.all(np.diff(nominal.steps.duration) > 0)  # the steps slow down towards the cycle


def test_fig11_law2_nominal(nominal2):
    """The first step on the front limit l_max; the cycle reached in one step, then the linear CoP."""
    first = nominal2.steps
    assert first.cop_min[0] == pytest.approx(0.2, abs=1e-6) and first.cop_max[0] == pytest.approx(0.2, abs=2e-6)
    np.testing.assert_allclose(nominal2.sdot_end[1:], nominal2.cycle_sdot_end, rtol=2e-5)
    np.testing.assert_allclose(first.cop_min[2:], -0.06, atol=1e-4)
    np.testing.assert_allclose(first.cop_max[2:], 0.18, atol=1e-4)
    np.testing.assert_allclose(first.cop_min[3:], -0.06, atol=1e-6)


@pytest.mark.parametrize("law", [1, 2])
def test_fig12_13_model_error(law, nominal, nominal2):
    """A heavier robot than the model: a stable cycle; law 1's is faster than the nominal one with a CoP
    range smaller in absolute value (Fig. 12b); law 2 keeps sdot near sdot_c (Fig. 13c)."""
    sim = simulate(load_config(MODEL_ERROR, [f"control.law={law}"]), record=False)
    assert sim.outcome == Outcome.COMPLETED
    v = sim.sdot_end
    assert abs(v[-1] / v[-2] - 1) < 2e-4  # converged
    if law == 1:
        assert v[-1] > nominal.sdot_end[-1] * 1.05
        assert -0.06 < sim.steps.cop_min[-1] < -0.04 and 0.12 < sim.steps.cop_max[-1] < 0.18
        assert sim.mean_speed > nominal.mean_speed
    else:
        assert v[-1] == pytest.approx(sim.cycle_sdot_end, rel=5e-3)
        assert -0.06 <= sim.steps.cop_min[-1] and sim.steps.cop_max[-1] <= 0.2
        assert sim.mean_speed == pytest.approx(nominal2.mean_speed, rel=0.01)


# ---- storage ------------------------------------------------------------------------------------------------


def test_hdf5_round_trip(tmp_path, nominal):
    from copwalk.storage import read_result
    from copwalk.storage.simulate import write_simulation

    path = tmp_path / "sim.h5"
    write_simulation(path, nominal, "abc")
    back = read_result(path)
    assert isinstance(back, Simulation)
    for name in ("outcome", "outcome_time", "outcome_step", "steps_completed", "law", "sdot0", "rhs_evaluations"):
        assert getattr(back, name) == getattr(nominal, name)
    for name in ("sdot_end", "t", "q", "dq", "ddq", "torque", "cop", "reaction", "s", "ds", "step", "work"):
        np.testing.assert_array_equal(getattr(back, name), getattr(nominal, name))
    np.testing.assert_array_equal(back.steps.t_impact, nominal.steps.t_impact)
    assert back.summary() == nominal.summary()
    with h5py.File(path) as f:
        assert f.attrs["format"] == "copwalk-simulate" and f.attrs["config_hash"] == "abc"
        assert f["series/q"].attrs["units"] == "rad" and f["steps/sdot_end"].attrs["units"] == "1/s"
        assert load_config(None).to_dict() == __import__("yaml").safe_load(f.attrs["config"])


# ---- CLI ------------------------------------------------------------------------------------------------------


@pytest.fixture
def runner():
    return CliRunner()


def test_cli_simulate_json_and_file(runner, tmp_path):
    out = tmp_path / "run.h5"
    result = runner.invoke(main, ["simulate", "--steps", "3", "-o", str(out), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    for key in ("outcome", "steps", "sdot_end", "mean_speed", "cop_min", "cop_max", "max_torque",
                "friction_needed"):
        assert key in data
    assert data["outcome"] == "completed" and data["steps"] == 3 and len(data["sdot_end"]) == 3
    with h5py.File(out) as f:
        assert f["summary"].attrs["steps_completed"] == 3
        assert "sim:\n  steps: 3" in f.attrs["config"]
        assert f.attrs["config_hash"] == config_hash(load_config(None, ["sim.steps=3"]))
        for name in ("t", "q", "dq", "ddq", "torque", "cop", "reaction", "s", "ds", "step"):
            assert "units" in f[f"series/{name}"].attrs
        for name in ("sdot_end", "duration", "t_impact", "impulse_z", "min_rz", "max_friction", "cop_min",
                     "cop_max", "max_torque"):
            assert len(f[f"steps/{name}"]) == 3


def test_cli_simulate_human_summary_and_failure_is_not_an_error(runner):
    result = runner.invoke(main, ["simulate", "--set", "sim.speed_factor=0.3", "--no-save"])
    assert result.exit_code == 0, result.output
    assert "fell_back" in result.output and "0 of 20 steps" in result.output
    result = runner.invoke(main, ["simulate", MODEL_ERROR, "--steps", "2", "--no-save"])
    assert result.exit_code == 0 and "plant error: torso mass +50%" in result.output


@pytest.mark.parametrize("args", [["--steps", "0"], ["--set", "sim.stpes=3"], ["missing.yaml"],
                                  ["--set", "control.nu=1.5"]])
def test_cli_simulate_bad_input_exits_2(runner, args):
    result = runner.invoke(main, ["simulate", "--no-save", *args])
    assert result.exit_code == 2
    assert "Traceback" not in result.output


def test_cli_poincare_full_order(runner, tmp_path):
    from copwalk.storage.stability import read_floquet

    out = tmp_path / "p.h5"
    result = runner.invoke(main, ["poincare", "--full-order", "--json", "-o", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert len(data["floquet_multipliers"]) == 10
    assert data["floquet_dominant"] == pytest.approx(data["slope"], rel=1e-4)
    fl = read_floquet(out)
    assert fl.converged and fl.dominant.real == pytest.approx(data["floquet_dominant"])
    from copwalk.storage.poincare import read_poincare

    back = read_poincare(out)
    assert back.slope == data["slope"]  # the poincare content is intact
    np.testing.assert_allclose(back.floquet, fl.multipliers)  # and the multipliers come back with it
    text = runner.invoke(main, ["poincare", "--full-order", "--no-save"])
    assert text.exit_code == 0 and "dominant multiplier" in text.output and "Delta" in text.output
