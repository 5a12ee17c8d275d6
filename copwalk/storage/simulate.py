"""`copwalk simulate` result files (format ``copwalk-simulate``, layout in docs/simulation.md).

    /                  header attributes (format, versions, created, config YAML, config_hash)
    /summary           attributes: outcome (code), outcome_label, outcome_message, outcome_time,
                       outcome_step, outcome_s, steps_requested, steps_completed, law, alpha, sdot0,
                       cycle_sdot_end, rhs_evaluations, accepted_steps, rejected_steps, and the derived
                       mean_speed, cop_min, cop_max, max_torque, friction_needed, min_rz (for h5ls);
                       datasets sdot_end (per completed step) and final_state
    /steps/<field>     one dataset per column of the per-step table (copwalk.analysis.simulate.STEP_FIELDS)
    /series/<name>     time series t, q, dq, ddq, torque, cop, reaction, s, ds, step, work
"""

from __future__ import annotations

import math
import os

import h5py
import numpy as np

from copwalk.outcomes import Outcome
from copwalk.analysis.simulate import STEP_FIELDS, Simulation, StepTable
from copwalk.storage.labels import label_simulate
from copwalk.storage import ResultFileError, atomic_h5, get, get_attr, group, put, put_attrs, read_attrs, write_header

_SUMMARY = {  # attribute: (units, type)
    "outcome_time": ("s", float), "outcome_step": ("", int), "outcome_s": ("", float),
    "steps_requested": ("", int), "steps_completed": ("", int), "law": ("", int), "alpha": ("", float),
    "sdot0": ("1/s", float), "cycle_sdot_end": ("1/s", float), "rhs_evaluations": ("", int),
    "accepted_steps": ("", int), "rejected_steps": ("", int),
}
_DERIVED = {"mean_speed": ("m/s", float), "cop_min": ("m", float), "cop_max": ("m", float),
            "max_torque": ("N m", float), "friction_needed": ("", float), "min_rz": ("N", float)}
_ADDED_STEP_FIELDS = ("saturation_time",)  # issue 12: absent from older files
_SERIES = {  # name: (units, description)
    "t": ("s", "time of each recorded point (an impact gives two rows at the same t)"),
    "q": ("rad", "joint angles q1..q5 (stance knee, stance hip, swing knee, swing hip, stance shank)"),
    "dq": ("rad/s", "joint velocities"),
    "ddq": ("rad/s^2", "plant joint accelerations"),
    "torque": ("N m", "joint torques Gamma1..Gamma5 (Gamma5: stance ankle)"),
    "cop": ("m", "plant CoP l from the foot balance (9), from the stance ankle"),
    "reaction": ("N", "plant ground reaction (R_x, R_z) on the stance foot"),
    "s": ("", "path parameter s"),
    "ds": ("1/s", "sdot"),
    "step": ("", "step number (1-based) of each row"),
    "work": ("J", "work of the torques since the step began"),
}


def write_simulation(path: str | os.PathLike, sim: Simulation, config_hash: str) -> None:
    """Write ``sim`` to ``path`` atomically (temporary file renamed into place)."""
    with atomic_h5(path) as f:
        write_header(f, "simulate", sim.config_yaml, config_hash)
        summary = f.create_group("summary")
        summary.attrs["outcome"] = int(sim.outcome)
        summary.attrs["outcome_label"] = sim.outcome.label
        summary.attrs["outcome_message"] = sim.outcome.message
        put_attrs(summary, {key: getattr(sim, key) for key in _SUMMARY}, _SUMMARY)
        put_attrs(summary, {key: float(getattr(sim, key)) for key in _DERIVED}, _DERIVED)
        put(summary, "sdot_end", sim.sdot_end, "1/s", "sdot_k(1), just before each completed step's impact")
        put(summary, "final_state", sim.final_state, "", "q [rad], dq [rad/s], s, sdot [1/s], W [J] at the end "
            "(just after the last impact if completed)")
        steps = f.create_group("steps")
        for name, _, units, description in STEP_FIELDS:
            put(steps, name, getattr(sim.steps, name), units, description)
        series = f.create_group("series")
        for name, (units, description) in _SERIES.items():
            put(series, name, getattr(sim, name), units, description)
        put(summary, "ground", sim.ground, "m", "each step's landing height above its stance sole (terrain)")
        summary.attrs["torque_limit"] = float(sim.torque_limit)
        summary.attrs["torque_limit_units"] = "N m"
        summary.attrs["terrain_seed"] = int(sim.terrain_seed)
        label_simulate(f)


def read_simulation(path: str | os.PathLike) -> Simulation:
    """Read a ``copwalk-simulate`` file back as the :class:`~copwalk.analysis.simulate.Simulation` (a
    toe-roll run's, with its /toe_roll group, as its ToeSimulation: copwalk.storage.toe_simulate)."""
    with h5py.File(path, "r") as f:
        fmt = str(get_attr(f, "format"))
        if fmt != "copwalk-simulate":
            raise ResultFileError(f"{path}: not a copwalk simulate file (format {fmt!r})")
        toe = "toe_roll" in f
    if toe:
        from copwalk.storage.toe_simulate import read_toe_simulation

        return read_toe_simulation(path)
    with h5py.File(path, "r") as f:
        summary = group(f, "summary")
        values = read_attrs(summary, _SUMMARY)
        values["outcome"] = Outcome(int(get_attr(summary, "outcome")))
        values["sdot_end"] = get(summary, "sdot_end")
        values["final_state"] = get(summary, "final_state")
        steps = group(f, "steps")
        # fields added later are NaN in older files; any other missing one is an error naming it
        n_rows = len(get(steps, "number"))
        table = {name: np.full(n_rows, np.nan) if name in _ADDED_STEP_FIELDS and name not in steps
                 else get(steps, name) for name, _, _, _ in STEP_FIELDS}
        table["number"] = table["number"].astype(np.int64)
        values["steps"] = StepTable(**table)
        series = group(f, "series")
        for name in _SERIES:
            values[name] = get(series, name)
        values["step"] = values["step"].astype(np.int64)
        values["config_yaml"] = str(get_attr(f, "config"))
        values["ground"] = get(summary, "ground") if "ground" in summary else np.zeros(0)
        values["torque_limit"] = float(summary.attrs.get("torque_limit", math.inf))
        values["terrain_seed"] = int(summary.attrs.get("terrain_seed", 0))
    for key in ("outcome_time", "outcome_s", "alpha", "sdot0", "cycle_sdot_end"):
        values[key] = float(values[key]) if values[key] is not None else math.nan
    return Simulation(**values)
