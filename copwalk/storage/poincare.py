"""`copwalk poincare` result files (format ``copwalk-poincare``, docs/hdf5.md)."""

from __future__ import annotations

import dataclasses
import os

import h5py
import numpy as np

from copwalk.analysis.poincare import PoincareResult
from copwalk.outcomes import Outcome
from copwalk.storage.labels import label_floquet, label_poincare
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
    names = {fld.name for fld in dataclasses.fields(PoincareResult)}
    return PoincareResult(**{k: v for k, v in values.items() if k in names})


# ---------------------------------------------------------------------------------------------------
# /floquet: the full-order multipliers of `copwalk poincare --full-order` (copwalk.analysis.floquet)

_FLOQUET_SCALARS = {  # attributes of /floquet: (units, type)
    "converged": ("", bool), "sdot_start": ("1/s", float), "sdot_end": ("1/s", float), "period": ("s", float),
    "fd_step": ("", float), "fd_change": ("", float), "dominant_change": ("", float),
    "newton_iterations": ("", int), "residual": ("", float), "reduced_fixed_point": ("1/s", float),
    "reduced_slope": ("", float), "law": ("", int), "rtol": ("", float), "atol": ("", float),
}


def write_floquet(path: str | os.PathLike, result) -> None:
    """Add (or replace) the group /floquet of an existing poincare file, atomically (on a copy of the
    file renamed over the original, so an interruption leaves the file as it was)."""
    with atomic_h5(path, update=True) as f:
        if "floquet" in f:
            del f["floquet"]
        g = f.create_group("floquet")
        g.attrs["outcome"] = int(result.outcome)
        g.attrs["outcome_label"] = result.outcome.label
        put_attrs(g, {key: getattr(result, key) for key in _FLOQUET_SCALARS}, _FLOQUET_SCALARS)
        g.attrs["section"] = "post-impact state z = (q [rad], dq [rad/s]) at s = 0, new labels"
        put(g, "multipliers_real", np.real(result.multipliers), "", "Floquet multipliers (eigenvalues of "
            "DP at the fixed point), by decreasing modulus: real parts")
        put(g, "multipliers_imag", np.imag(result.multipliers), "", "imaginary parts")
        put(g, "multipliers_half_real", np.real(result.multipliers_half), "",
            "the same with half the finite-difference step: real parts")
        put(g, "multipliers_half_imag", np.imag(result.multipliers_half), "", "imaginary parts")
        put(g, "jacobian", result.jacobian, "", "DP(z*) by central differences (10 x 10)")
        put(g, "jacobian_half", result.jacobian_half, "", "DP(z*) with half the difference step")
        put(g, "fixed_state", result.fixed_state, "", "z* = (q [rad], dq [rad/s]) just after the impact")
        label_floquet(g)


def read_floquet(path: str | os.PathLike):
    """The :class:`copwalk.analysis.floquet.FloquetResult` stored in a poincare file, or None if there is none."""
    from copwalk.analysis.floquet import FloquetResult

    with h5py.File(path, "r") as f:
        if "floquet" not in f:
            return None
        g = f["floquet"]
        values = read_attrs(g, _FLOQUET_SCALARS)
        values.update(
            outcome=Outcome(int(get_attr(g, "outcome"))),
            multipliers=get(g, "multipliers_real") + 1j * get(g, "multipliers_imag"),
            multipliers_half=get(g, "multipliers_half_real") + 1j * get(g, "multipliers_half_imag"),
            jacobian=get(g, "jacobian"), jacobian_half=get(g, "jacobian_half"), fixed_state=get(g, "fixed_state"),
            config_yaml=str(get_attr(f, "config")),
        )
    return FloquetResult(**values)
