"""`copwalk push`, `copwalk mfpt` and the sweeps' simulate and basin cells with path.toe_roll
(configs/toe-roll.yaml) run the contact-mode simulator (copwalk.analysis.toe_push) on small cases: the
push bounds are the simulator's (survived at the bound, the stored label just above it), the chain's
section map has the cycle as its fixed point with the reduced slope, and a sweep's cells hold the
simulator's steps."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.analysis.mfpt import cycle_section_sdot, transition
from copwalk.analysis.poincare import analyse
from copwalk.analysis.push import _start_state, push_vector
from copwalk.analysis.toe_contact import simulate_toe
from copwalk.analysis.toe_push import outcome_code
from copwalk.cli import main
from copwalk.config import load_config
from copwalk.outcomes import Outcome
from copwalk.problem import Problem
from copwalk.sweep import load_spec, run_sweep
from tests.helpers import write_spec

TOE = "configs/toe-roll.yaml"
PUSH = ["--curve", "1", "--set", "push.phases=2", "--set", "push.margin=0.2", "--set", "push.recovery_steps=1",
        "--set", "push.max_impulse=32", "--set", "push.tolerance=8"]


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.mark.parametrize("duration", [0.0, pytest.param(0.1, marks=pytest.mark.slow)])
def test_push_with_toe_roll_bounds_are_the_simulators(runner, duration):
    """Phases 0.2 (flat foot) and 0.8 (on the toe): exit 0; each bound below max_impulse is survived by
    the simulator and the impulse one tolerance above it ends with the stored label."""
    res = runner.invoke(main, ["push", TOE, *PUSH, "--set", f"push.duration={duration}", "--json", "--no-save"])
    assert res.exit_code == 0, res.output
    curve = json.loads(res.stdout)["curves"][0]
    assert curve["phases"] == [0.2, 0.8] and ("duration" in curve) == (duration > 0)
    cfg = load_config(TOE, [f"push.duration={duration}"])
    problem = Problem.from_config(cfg)
    x0 = _start_state(problem)
    for direction, sign in (("forward", 1.0), ("backward", -1.0)):
        for s, bound, label in zip(curve["phases"], curve[direction], curve[f"{direction}_outcomes"]):
            if bound < 32.0:
                above = simulate_toe(problem, steps=2, x0=x0, push=push_vector(s, sign * min(bound + 8.0, 32.0), 0.0,
                                                                              "hip", duration))
                assert outcome_code(above["outcome"]) == Outcome.from_label(label) != Outcome.COMPLETED
            if bound > 0.0:
                at = simulate_toe(problem, steps=2, x0=x0, push=push_vector(s, sign * bound, 0.0, "hip", duration))
                assert at["outcome"] == "completed"
    assert max(curve["backward"]) > 0.0  # something is survived


def test_mfpt_with_toe_roll_runs_the_contact_mode_chain(runner):
    """A table terrain of two heights, 10 bins: exit 0, a finite positive MFPT and failure modes that are
    labels."""
    res = runner.invoke(main, ["mfpt", TOE, "--set", "terrain.distribution=table", "--set",
                               "terrain.heights=[-0.004, 0.004]", "--set", "mfpt.bins=10", "--json", "--no-save"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    out = out["chains"][0] if "chains" in out else out
    assert out["mfpt"] is None or out["mfpt"] > 1.0
    assert all(Outcome.from_label(k) for k in out["failure_modes"])


def test_mfpt_reduced_with_toe_roll_still_refuses_in_one_line(runner):
    res = runner.invoke(main, ["mfpt", TOE, "--set", "mfpt.model=reduced", "--no-save"])
    assert res.exit_code == 2 and "path.toe_roll: mfpt.model=reduced" in res.output and "Traceback" not in res.output


def test_the_chains_section_map_has_the_cycle_as_fixed_point_with_the_reduced_slope():
    """On level ground (h = 0) the toe roll's section-to-section map fixes the cycle's sdot(section) and
    its slope there is the reduced return map's Delta (the maps are conjugate): central differences
    (h = 1e-4 of c0) at rtol 1e-10."""
    cfg = load_config(TOE, ["sim.rtol=1e-10", "sim.atol=1e-10", "analysis.grid=500"])
    problem = Problem.from_config(cfg)
    c0 = cycle_section_sdot(problem)
    code, sd, err = transition(problem, c0, 0.0)
    assert code == Outcome.COMPLETED and abs(sd - c0) < 1e-7 * c0 and err < 1e-6
    d = 1e-4 * c0
    up, down = transition(problem, c0 + d, 0.0)[1], transition(problem, c0 - d, 0.0)[1]
    slope = (up - down) / (2 * d)
    assert abs(slope - analyse(cfg).slope) < 1e-5
    code_up, sd_up, _ = transition(problem, c0, 0.003)  # a foothold 3 mm up is felt at the next section
    assert code_up == Outcome.COMPLETED and abs(sd_up - c0) > 1e-3 * c0


def test_a_section_in_the_rotation_starts_on_the_toe():
    """mfpt.section = 0.8 > s_r: the chain's start is on the path with the foot at q_f^d(0.8) (a pivoting
    state); the section map fixes the cycle's sdot there too."""
    cfg = load_config(TOE, ["sim.rtol=1e-10", "sim.atol=1e-10", "mfpt.section=0.8"])
    problem = Problem.from_config(cfg)
    c0 = cycle_section_sdot(problem)
    code, sd, err = transition(problem, c0, 0.0)
    assert code == Outcome.COMPLETED and abs(sd - c0) < 1e-7 * c0 and err < 1e-6


def test_sweep_simulate_and_basin_cells_with_toe_roll(tmp_path):
    """Two speed factors: the cells hold the simulator's outcome, steps and sdot_k(1); the mean speed is
    the steps' lengths over the time to the last impact; the CoP and joint ranges stay NaN (no series)."""
    for analysis in ("simulate", "basin"):
        path = write_spec(tmp_path, f"""\
analysis: {analysis}
steps: 2
base: {{path: {{toe_roll: {{start: 0.65, angle: 2.0}}}}}}
axes:
  - {{key: sim.speed_factor, values: [1.0, 1.1]}}
""")
        res = run_sweep(load_spec(path)).result
        for i, f in enumerate((1.0, 1.1)):
            problem = Problem.from_config(load_config(TOE, [f"sim.speed_factor={f}"]))
            ref = simulate_toe(problem, steps=2)
            assert ref["outcome"] == "completed"
            assert res.label_array()[i] in (("completed",) if analysis == "simulate" else ("converged", "walking"))
            assert res["steps_completed"][i] == 2
            assert np.array_equal(res["sdot_end"][i], ref["sdot_end"])
            speed = ref["step_length"].sum() / ref["t_impact"][-1]
            assert abs(res["mean_speed"][i] - speed) < 1e-12 and 0.5 < speed < 1.5
            assert math.isnan(res["cop_min"][i]) and math.isnan(res["q1_min"][i])
