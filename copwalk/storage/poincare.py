"""`copwalk poincare` result files (format ``copwalk-poincare``, docs/hdf5.md)."""

from __future__ import annotations

import dataclasses
import os

import h5py
import numpy as np

from copwalk.analysis.poincare import PoincareResult
from copwalk.outcomes import Outcome
from copwalk.storage.labels import label_poincare
from copwalk.storage.stability import read_sensitivity
from copwalk.storage import atomic_h5, get, get_attr, group, put, put_attrs, read_attrs, write_header

# scalar fields stored as attributes of /summary: (units, type)
_SCALARS = {
    "law": ("", int), "kvs": ("1/s", float), "target": ("", str), "alpha": ("", float), "status": ("", str),
    "fixed_point": ("1/s", float), "slope": ("", float), "basin_min": ("1/s", float), "basin_max": ("1/s", float),
    "step_duration": ("s", float), "step_length": ("m", float), "mean_speed": ("m/s", float),
    "min_clearance": ("m", float), "min_rz": ("N", float), "max_friction": ("", float), "cop_min": ("m", float),
    "cop_max": ("m", float), "max_torque": ("N m", float),
}
_CURVE_COLUMNS = "s, sdot [1/s], sddot [1/s^2], cop l [m], R_z [N], R_x [N], t [s]"


def write_poincare(path: str | os.PathLike, result: PoincareResult, config_hash: str) -> None:
    with atomic_h5(path) as f:
        write_header(f, "poincare", result.config_yaml, config_hash)
        summary = f.create_group("summary")
        put_attrs(summary, {key: getattr(result, key) for key in _SCALARS}, _SCALARS)
        put(summary, "fixed_points", result.fixed_points, "1/s", "every fixed point of the return map")
        put(summary, "slopes", result.slopes, "", "phi' at each fixed point")
        put(f, "cycle", result.cycle, "", f"the cyclic step at the table points; columns: {_CURVE_COLUMNS}")
        phase = f.create_group("phase_plane")
        put(phase, "sdot0", result.phase_sdot0, "1/s", "initial sdot(0) of each curve")
        put(phase, "curves", result.phase_curves, "", f"(curve, point, column); columns: {_CURVE_COLUMNS}; "
            "NaN after the step ended")
        put(phase, "outcomes", result.phase_outcomes, "", "copwalk.outcomes.Outcome code of each curve")
        rmap = f.create_group("return_map")
        put(rmap, "sdot_k", result.map_x, "1/s", "sdot_k(1)")
        put(rmap, "sdot_k1", result.map_y, "1/s", "sdot_{k+1}(1) = phi(sdot_k(1)); NaN if the step fails")
        put(rmap, "outcomes", result.map_outcomes, "", "Outcome code of the step")
        region = f.create_group("region")
        put(region, "s", result.region_s, "", "path parameter s of the mask rows")
        put(region, "sdot", result.region_sdot, "1/s", "sdot of the mask columns")
        put(region, "admissible", result.region.astype(np.uint8), "",
            "1 where the CoP can stay on the foot with R_z > 0 (law 1: at l^d(s); law 2: for some l)")
        label_poincare(f)


def read_poincare(path: str | os.PathLike) -> PoincareResult:
    with h5py.File(path, "r") as f:
        summary = group(f, "summary")
        values = read_attrs(summary, _SCALARS)
        values["outcome"] = Outcome.from_label(values.pop("status"))
        values.update(
            fixed_points=get(summary, "fixed_points"), slopes=get(summary, "slopes"), cycle=get(f, "cycle"),
            phase_sdot0=get(group(f, "phase_plane"), "sdot0"), phase_curves=get(f["phase_plane"], "curves"),
            phase_outcomes=get(f["phase_plane"], "outcomes"), map_x=get(group(f, "return_map"), "sdot_k"),
            map_y=get(f["return_map"], "sdot_k1"), map_outcomes=get(f["return_map"], "outcomes"),
            region_s=get(group(f, "region"), "s"), region_sdot=get(f["region"], "sdot"),
            region=get(f["region"], "admissible").astype(bool), config_yaml=str(get_attr(f, "config")),
        )
        if "floquet" in f:  # written by `copwalk poincare --full-order`
            values["floquet"] = get(f["floquet"], "multipliers_real") + 1j * get(f["floquet"], "multipliers_imag")
    values["sensitivity"] = read_sensitivity(path)
    names = {fld.name for fld in dataclasses.fields(PoincareResult)}
    return PoincareResult(**{k: v for k, v in values.items() if k in names})
