"""A short toe-roll run shared by the storage, plot and CLI tests of its result file: configs/toe-roll.yaml
from its reduced cycle (sim.speed_factor = 1), 2 steps, the simulator's own output beside the stored one."""

from __future__ import annotations

from functools import lru_cache

OVERRIDES = {"sim.speed_factor": 1.0, "sim.steps": 2}
CLI_SETS = ("--set", "sim.speed_factor=1", "--steps", "2")


@lru_cache(maxsize=1)
def toe_problem():
    from copwalk.config import load_config
    from copwalk.problem import Problem

    return Problem.from_config(load_config("configs/toe-roll.yaml", overrides=OVERRIDES))


@lru_cache(maxsize=1)
def toe_runs():
    """(the simulator's dict with its segments, the recorded ToeSimulation, the unrecorded one)."""
    from copwalk.analysis.toe_contact import simulate_toe
    from copwalk.analysis.toe_run import simulate_toe_roll

    problem = toe_problem()
    raw = simulate_toe(problem, steps=2, x0=problem.initial_state(), record=True)
    return raw, simulate_toe_roll(problem, 2, record=True), simulate_toe_roll(problem, 2)


def write_toe_file(path):
    from copwalk.config import config_hash
    from copwalk.storage.toe_simulate import write_toe_simulation

    _, sim, _ = toe_runs()
    write_toe_simulation(path, sim, config_hash(toe_problem().config))
    return path
