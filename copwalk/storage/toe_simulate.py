"""`copwalk simulate` files of a toe-roll run (the contact-mode simulator, copwalk.analysis.toe_run).

A ``copwalk-simulate`` file (the same header, atomic writer and labels as the flat run's) told apart by
its ``/toe_roll`` group; :func:`copwalk.storage.simulate.read_simulation` reads it back as the
:class:`~copwalk.analysis.toe_run.ToeSimulation`:

    /                  header attributes; ``simulator`` = ``toe_contact``
    /summary           attributes: outcome_label, outcome_time, steps_requested, steps_completed, law,
                       sdot0, cycle_sdot_end, rhs_evaluations; dataset sdot_end (per completed step)
    /steps/<field>     per completed step: number, t_impact, sdot_end, rotation_s, rotation_t,
                       rotation_start (code, CF flags early / at_s_r / late / none / given), qf_impact,
                       toe_velocity_x, toe_velocity_z (the old toe's just after the landing)
    /series/<name>     copwalk.analysis.toe_record.SERIES: t, q, dq, qf, dqf, s, ds, torque, cop,
                       reaction, mode (flat / late / pivot), contact (flat / pivot), step
    /toe_roll          attributes start (s_r) and angle (q_f^d(1), rad)
"""

from __future__ import annotations

import math
import os

import h5py
import numpy as np

from copwalk.storage import ResultFileError, atomic_h5, get, get_attr, group, put, put_attrs, read_attrs, write_header
from copwalk.storage.labels import CONVENTIONS, JOINTS, attach, flags, label_rest, scale

SIMULATOR = "toe_contact"
START_MODES = ("none", "early", "at_s_r", "late", "given")  # rotation_start codes: the index
_SUMMARY = {"outcome_time": ("s", float), "steps_requested": ("", int), "steps_completed": ("", int),
            "law": ("", int), "sdot0": ("1/s", float), "cycle_sdot_end": ("1/s", float),
            "rhs_evaluations": ("", int)}
_STEPS = {  # field: (attribute of ToeSimulation, units, description)
    "t_impact": ("t_impact", "s", "time of the landing"),
    "sdot_end": ("sdot_end", "1/s", "sdot_k(1): sdot just before the landing"),
    "rotation_s": ("rotation_s", "1", "s where the plant started pivoting (NaN: landed flat)"),
    "rotation_t": ("rotation_t", "s", "time the plant started pivoting (NaN: landed flat)"),
    "qf_impact": ("qf_impact", "rad", "foot angle q_f at the landing"),
    "toe_velocity_x": ("v_toe_x", "m/s", "the old stance toe's horizontal velocity just after the landing"),
    "toe_velocity_z": ("v_toe_z", "m/s", "the old stance toe's vertical velocity just after the landing (> 0: lifts)"),
}
_SERIES = {  # name: (units, description)
    "t": ("s", "time of each recorded point (a mode switch or an impact gives two rows at the same t)"),
    "q": ("rad", "q1..q5 (q5: the stance shank's absolute angle, the path's)"),
    "dq": ("rad/s", "velocities of q"),
    "qf": ("rad", "stance foot angle q_f about its toe (heel up; 0: flat)"),
    "dqf": ("rad/s", "rate of q_f"),
    "s": ("1", "path parameter s"),
    "ds": ("1/s", "sdot"),
    "torque": ("N m", "joint torques Gamma1..Gamma5 (Gamma5: the ankle joint)"),
    "cop": ("m", "plant CoP l along the sole from the ankle's foot normal (at the toe, l_max, while pivoting)"),
    "reaction": ("N", "plant ground reaction (R_x, R_z), world axes (at the toe while pivoting)"),
    "mode": ("1", "run mode: flat (flat plant, flat law), late (flat plant, pivot law), pivot"),
    "contact": ("1", "the plant's contact: flat or pivot (about the toe)"),
    "step": ("1", "step number (1-based) of each row"),
}


def write_toe_simulation(path: str | os.PathLike, sim, config_hash: str) -> None:
    """Write the recorded ToeSimulation ``sim`` to ``path`` atomically (copwalk.storage.atomic_h5)."""
    if not sim.series:
        raise ValueError("the toe-roll run recorded no time series (simulate_toe_roll(record=True))")
    with atomic_h5(path) as f:
        write_header(f, "simulate", sim.config_yaml, config_hash)
        f.attrs["simulator"] = SIMULATOR
        summary = f.create_group("summary")
        summary.attrs["outcome_label"] = sim.outcome
        put_attrs(summary, {"steps_completed": sim.steps_completed, **{k: getattr(sim, k) for k in _SUMMARY
                                                                       if k != "steps_completed"}}, _SUMMARY)
        put(summary, "sdot_end", sim.sdot_end, "1/s", "sdot_k(1), just before each completed step's landing")
        steps = f.create_group("steps")
        put(steps, "number", np.arange(1, sim.steps_completed + 1, dtype=np.int64), "1", "step number, 1-based")
        for name, (attr, units, description) in _STEPS.items():
            put(steps, name, np.asarray(getattr(sim, attr), float), units, description)
        put(steps, "rotation_start", np.array([START_MODES.index(m) for m in sim.start_mode], dtype=np.uint8), "1",
            "where the rotation started: early (CoP at the toe before s_r), at_s_r, late, none (landed flat)")
        series = f.create_group("series")
        for name, (units, description) in _SERIES.items():
            put(series, name, sim.series[name], units, description)
        toe = f.create_group("toe_roll")
        toe.attrs["start"] = float(sim.s_r)
        toe.attrs["angle"] = _angle(sim)
        toe.attrs["angle_units"] = "rad"
        _label(f)


def _angle(sim) -> float:
    """q_f^d(1) in rad, from the run's config."""
    import yaml

    return math.radians(float(yaml.safe_load(sim.config_yaml)["path"]["toe_roll"]["angle"]))


def _label(f: h5py.File) -> None:
    """netCDF scales: per-step fields along ``step``, series along ``sample``, flags on the codes."""
    f.attrs["Conventions"] = CONVENTIONS
    steps = f["steps"]
    step = scale(steps, "step", np.arange(1, steps["number"].shape[0] + 1), "1", "completed step number")
    for name, ds in list(steps.items()):
        if name != "step":
            attach(ds, step)
    flags(steps["rotation_start"], list(enumerate(START_MODES)))
    series = f["series"]
    sample = scale(series, "sample", np.arange(series["t"].shape[0]), "1",
                   "recorded point (a mode switch or an impact gives two, at the same t)")
    joint = scale(series, "joint", np.array(JOINTS, dtype=object), "1", "joint (q5: stance shank)")
    component = scale(series, "component", np.array(["R_x", "R_z"], dtype=object), "1", "reaction component")
    for name, ds in list(series.items()):
        if name in ("sample", "joint", "component"):
            continue
        attach(ds, sample, *((component,) if name == "reaction" else (joint,) if ds.ndim == 2 else ()))
        if name != "t":
            ds.attrs["coordinates"] = "t"
    from copwalk.analysis.toe_record import CONTACTS, MODES

    flags(series["mode"], list(enumerate(MODES)))
    flags(series["contact"], list(enumerate(CONTACTS)))
    sm = f["summary"]
    attach(sm["sdot_end"], scale(sm, "completed_step", np.arange(1, sm["sdot_end"].shape[0] + 1), "1",
                                 "completed step number"))
    for g in (f, sm, steps, series):
        label_rest(g)


def is_toe_file(f: h5py.File) -> bool:
    return "toe_roll" in f


def read_toe_simulation(path: str | os.PathLike):
    """Read a toe-roll ``copwalk-simulate`` file back as its ToeSimulation."""
    from copwalk.analysis.toe_run import ToeSimulation

    with h5py.File(path, "r") as f:
        if not is_toe_file(f):
            raise ResultFileError(f"{path}: not a toe-roll simulate file (no /toe_roll group)")
        summary = group(f, "summary")
        values = read_attrs(summary, _SUMMARY)
        n = values.pop("steps_completed")
        values["outcome"] = str(get_attr(summary, "outcome_label"))
        values["sdot_end"] = get(summary, "sdot_end")
        steps = group(f, "steps")
        for name, (attr, _, _) in _STEPS.items():
            values[attr] = get(steps, name)
        values["start_mode"] = tuple(START_MODES[int(c)] for c in get(steps, "rotation_start"))
        series = group(f, "series")
        values["series"] = {name: get(series, name) for name in _SERIES}
        values["s_r"] = float(get_attr(group(f, "toe_roll"), "start"))
        values["config_yaml"] = str(get_attr(f, "config"))
    if len(values["sdot_end"]) != n:
        raise ResultFileError(f"{path}: /summary steps_completed {n} but {len(values['sdot_end'])} sdot_end values")
    return ToeSimulation(**values)
