"""`copwalk optimize` result files (format ``copwalk-optimize``, docs/optimize.md).

    /                      header (format, versions, created, config YAML of the start, config_hash)
    /attrs                 objective, speed [m/s], best_start (-1: none feasible), error
    /starts/<i>/           one group per start: attrs (feasible, success, message, iterations,
                           evaluations, seconds, objective_start, objective, max_violation)
        start, values      the decision variables at the start and at the end (config units)
        history/objective  (iterations,) scaled objective, row 0 the start
        history/violation/<group>   (iterations,) largest scaled violation of each constraint group
        history/parameters (iterations, n) decision variables, config units
    /keys                  the decision variables' keys
    /before, /after        attrs: the summary (J, mean_speed, fixed_point, slope, basin_min, ...);
                           active (the active constraint groups); config (YAML); datasets s, sdot,
                           torque (n, 5), rz, rx, cop on analysis.grid, coeffs (5, 5) of the path;
                           fine_check/ attrs: each constraint group's largest scaled violation
                           re-checked on analysis.grid and 4001 clearance points
    /verification          attrs: passed, outcome, steps, converged_from (-1: no), max_torque, cop_min,
                           cop_max, message (the full-order check of the optimum)
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import h5py
import numpy as np

from copwalk.storage import atomic_h5, get, get_attr, group, put, write_header

_UNITS = {"J": "N^2 m s", "mean_speed": "m/s", "fixed_point": "1/s", "slope": "", "basin_min": "1/s",
          "basin_max": "1/s", "max_torque": "N m", "min_rz": "N", "max_friction": "", "min_clearance_margin": "m",
          "step_duration": "s", "step_length": "m", "gsn": "(1/s, s) per m of CoP offset"}


def _gait(f, name, rep) -> None:
    g = f.create_group(name)
    for k, v in rep.summary.items():
        g.attrs[k] = v
        if _UNITS.get(k):
            g.attrs[f"{k}_units"] = _UNITS[k]
    g.attrs["active"] = ", ".join(rep.active)
    fine = g.create_group("fine_check")
    for k, v in rep.fine_violations.items():
        fine.attrs[k] = v
    g.attrs["config"] = rep.config_yaml
    c = rep.curves
    put(g, "s", c["s"], "", "table points of the cyclic step (analysis.grid)")
    put(g, "sdot", c["sdot"], "1/s")
    put(g, "torque", c["torque"], "N m", "Gamma_1..Gamma_5 along the cyclic step")
    put(g, "rz", c["rz"], "N")
    put(g, "rx", c["rx"], "N")
    put(g, "cop", c["cop"], "m", "the CoP along the cyclic step (law 1: l^d(s); law 2: the CoP reached)")
    put(g, "coeffs", rep.coeffs, "rad", "q^d(s) polynomial coefficients, coeffs[i, k] multiplies s**k")


def write_optimize(path: str | os.PathLike, result, config_yaml: str, config_hash: str) -> None:
    opt = result.optimisation
    with atomic_h5(path) as f:
        write_header(f, "optimize", config_yaml, config_hash)
        f.attrs["objective"] = opt.design.opt.objective
        f.attrs["speed"] = result.speed
        f.attrs["speed_units"] = "m/s"
        f.attrs["best_start"] = -1 if opt.best is None else opt.best.index
        f.attrs["error"] = result.error
        put(f, "keys", np.array([k.encode() for k in (v.key for v in opt.design.vars)]), "", "decision variables")
        starts = f.create_group("starts")
        for o in opt.starts:
            g = starts.create_group(str(o.index))
            for k in ("feasible", "success", "message", "iterations", "evaluations", "seconds", "objective_start",
                      "objective", "max_violation"):
                g.attrs[k] = getattr(o, k)
            put(g, "start", o.start, "config units")
            put(g, "values", o.values, "config units")
            h = g.create_group("history")
            put(h, "objective", o.history.objective, "", "scaled objective per iteration (row 0: the start)")
            put(h, "parameters", o.history.parameters, "config units")
            v = h.create_group("violation")
            for name, arr in o.history.violations.items():
                put(v, name, arr, "", f"largest scaled violation of the {name} constraints")
        _gait(f, "before", result.before)
        if result.after is not None:
            _gait(f, "after", result.after)
        if result.verification is not None:
            ver = f.create_group("verification")
            vr = result.verification
            for k in ("passed", "outcome", "steps", "max_torque", "cop_min", "cop_max", "message"):
                ver.attrs[k] = getattr(vr, k)
            ver.attrs["converged_from"] = -1 if vr.converged_from is None else vr.converged_from


@dataclass(frozen=True)
class OptimizeFile:
    """A stored optimisation, read back for the figures."""

    source: str
    objective: str
    speed: float
    keys: tuple
    histories: list  # per start: {"objective": array, "violation": {group: array}}
    gaits: dict  # "before" / "after" -> {"summary": dict, "s", "sdot", "torque", "cop", "coeffs", ...}
    verification: dict
    config_yaml: str


def read_optimize(path: str | os.PathLike) -> OptimizeFile:
    with h5py.File(path, "r") as f:
        hist = []
        starts = group(f, "starts")
        for name in sorted(starts, key=int):
            h = group(starts[name], "history")
            hist.append({"objective": get(h, "objective"),
                         "violation": {k: get(h["violation"], k) for k in h["violation"]},
                         "feasible": bool(get_attr(starts[name], "feasible"))})
        gaits = {}
        for name in ("before", "after"):
            if name in f:
                g = f[name]
                gaits[name] = {k: g[k][()] for k in g if isinstance(g[k], h5py.Dataset)}
                gaits[name]["fine_check"] = dict(g["fine_check"].attrs) if "fine_check" in g else {}
                gaits[name]["summary"] = {k: g.attrs[k] for k in g.attrs if not k.endswith("_units")}
        ver = dict(f["verification"].attrs) if "verification" in f else {}
        return OptimizeFile(str(path), str(get_attr(f, "objective")), float(get_attr(f, "speed")),
                            tuple(k.decode() for k in get(f, "keys")), hist, gaits, ver, str(get_attr(f, "config")))
