"""netCDF4-compatible labels on the result files: HDF5 dimension scales, CF ``flag_values`` /
``flag_meanings`` on outcome codes, ``units`` everywhere; and :func:`open_result`, the xarray view.

``xarray.open_dataset(path, engine="h5netcdf")`` then reads a sweep file's root as the grid: one
dimension per axis, named after its config key (``cop.start``, ``cop.end``) with the axis values as
coordinates, and every per-cell dataset (``status``, ``done``, the results) along them. Those root
variables are HDF5 virtual datasets over the flat ``/cells`` and ``/results`` datasets, made once
at creation, so the sweep file's crash safety (only raw bytes change after creation) is untouched.
Poincaré and simulation files get scales on the datasets they already have (``xarray.open_datatree``
reads every group). Layout: docs/hdf5.md, "Labelled view".
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

from copwalk.config import unit_of
from copwalk.outcomes import Outcome

CONVENTIONS = "CF-1.8"
NOT_A_VARIABLE = "This is a netCDF dimension but not a netCDF variable."
OUTCOME_FLAGS = tuple((int(o), o.label) for o in Outcome)

def key_units(key: str) -> str:
    """The units of a dotted config key, from the config schema (copwalk.config.unit_of; '' for a name
    or a key copwalk does not know)."""
    try:
        return unit_of(key)
    except KeyError:
        return ""


def flags(ds, pairs) -> None:
    """CF flag attributes: ``flag_values`` (the codes) and ``flag_meanings`` (their names)."""
    ds.attrs["flag_values"] = np.array([v for v, _ in pairs], dtype=ds.dtype)
    ds.attrs["flag_meanings"] = " ".join(name for _, name in pairs)


def scale(group: h5py.Group, name: str, values, units: str = "1", description: str = "") -> h5py.Dataset:
    """A dimension scale (a netCDF coordinate variable) ``name`` in ``group``."""
    values = np.asarray(values)
    ds = group.create_dataset(name, data=values, dtype=h5py.string_dtype() if values.dtype.kind in "OUS" else None)
    ds.make_scale(name)
    ds.attrs["units"] = units
    if description:
        ds.attrs["description"] = description
    return ds


def attach(ds: h5py.Dataset, *scales: h5py.Dataset) -> None:
    for j, sc in enumerate(scales):
        ds.dims[j].attach_scale(sc)


def _units(ds: h5py.Dataset, default: str = "1") -> None:
    if not ds.attrs.get("units", ""):
        ds.attrs["units"] = default


# ---- sweeps ------------------------------------------------------------------------------------


def dim_names(spec) -> list[str]:
    """The netCDF dimension of each axis: its name (keys joined by '+'), made unique."""
    names, seen = [], set()
    for axis in spec.axes:
        name = axis.name.replace(" ", "").replace("/", "_")
        while name in seen or name in ("status", "done", "cells", "results", "axes", "cell", "step"):
            name += "_"
        seen.add(name)
        names.append(name)
    return names


def label_sweep(f: h5py.File, spec) -> None:
    """The root grid view of a sweep file being created (virtual datasets, scales, flags)."""
    f.attrs["Conventions"] = CONVENTIONS
    if not spec.axes:
        return
    names = dim_names(spec)
    zipped = spec.combine == "zip"
    scales = []
    cell = scale(f, "cell", np.arange(spec.n_cells), "1", "cell index along the zipped axes") if zipped else None
    for axis, name in zip(spec.axes, names):
        num = axis.numeric()
        values = num if num is not None else np.arange(len(axis))
        units = key_units(axis.keys[0]) if num is not None else "1"
        desc = f"values of {axis.name}" if num is not None else (
            f"index of the value of {axis.name} in the attribute 'values' (JSON)")
        if zipped:
            ds = f.create_dataset(name, data=values)
            ds.attrs.update(units=units, description=desc)
            attach(ds, cell)
        else:
            ds = scale(f, name, values, units, desc)
        if num is None:
            ds.attrs["values"] = json.dumps(list(axis.values))
        ds.attrs["keys"] = json.dumps(list(axis.keys))
        scales.append(ds)
    grid = [cell] if zipped else scales
    shape = tuple(spec.shape)
    width = max(spec.step_width, 1)
    step = None
    if any(fld.per_step for fld in spec.fields):
        step = scale(f, "step", np.arange(1, width + 1), "1", "step number (1-based)")

    def view(name: str, source: str, dtype, per_step: bool, fill, attrs: dict) -> h5py.Dataset:
        vshape = shape + ((width,) if per_step else ())
        layout = h5py.VirtualLayout(shape=vshape, dtype=dtype)
        layout[...] = h5py.VirtualSource(".", source, shape=(spec.n_cells,) + ((width,) if per_step else ()))
        ds = f.create_virtual_dataset(name, layout, fillvalue=fill)
        attach(ds, *grid, *([step] if per_step else []))
        ds.attrs.update(attrs)
        if zipped:
            ds.attrs["coordinates"] = " ".join(names)
        return ds

    st = view("status", "cells/status", np.int8, False, -1,
              {"units": "1", "description": "outcome of each cell (see flag_meanings); -1 not computed"})
    flags(st, [(-1, "pending"), *enumerate(spec.labels)])
    done = view("done", "cells/done", np.uint8, False, 0,
                {"units": "1", "description": "1 once the cell's data is written; 0: not a result"})
    flags(done, [(0, "not_done"), (1, "done")])
    for fld in spec.fields:
        ds = view(fld.name, f"results/{fld.name}", np.dtype(fld.dtype), fld.per_step,
                  np.nan if fld.dtype == "f8" else -1,
                  {"units": fld.units or "1", "description": fld.description})
        if "outcome" in fld.name:
            flags(ds, [(-1, "not_run"), *OUTCOME_FLAGS])


# ---- poincare and simulate files ----------------------------------------------------------------

CURVE_COLUMNS = ("s", "sdot", "sddot", "cop", "R_z", "R_x", "t")
CURVE_UNITS = ("1", "1/s", "1/s^2", "m", "N", "N", "s")
STATE = ("q1", "q2", "q3", "q4", "q5", "dq1", "dq2", "dq3", "dq4", "dq5")
JOINTS = ("q1", "q2", "q3", "q4", "q5")


def label_poincare(f: h5py.File) -> None:
    """Scales on a poincare file's datasets (called by the writer, before the file is closed)."""
    f.attrs["Conventions"] = CONVENTIONS
    col = scale(f, "column", np.array(CURVE_COLUMNS, dtype=object), "1", "column of the curves and the cycle")
    col.attrs["column_units"] = " ".join(CURVE_UNITS)
    rows = f["phase_plane/curves"].shape[1]
    point = scale(f, "point", np.arange(rows), "1", "table point (row of the zero-dynamics grid)")
    n_cycle = f["cycle"].shape[0]
    attach(f["cycle"], point if n_cycle == rows else scale(f, "cycle_point", np.arange(n_cycle), "1"), col)
    pp = f["phase_plane"]
    sd0 = pp["sdot0"]
    sd0.make_scale("sdot0")
    attach(pp["curves"], sd0, point, col)
    attach(pp["outcomes"], sd0)
    flags(pp["outcomes"], OUTCOME_FLAGS)
    rm = f["return_map"]
    rm["sdot_k"].make_scale("sdot_k")
    for name in ("sdot_k1", "outcomes"):
        attach(rm[name], rm["sdot_k"])
    flags(rm["outcomes"], OUTCOME_FLAGS)
    rg = f["region"]
    rg["s"].make_scale("s")
    rg["sdot"].make_scale("sdot")
    attach(rg["admissible"], rg["s"], rg["sdot"])
    flags(rg["admissible"], [(0, "inadmissible"), (1, "admissible")])
    sm = f["summary"]
    k = scale(sm, "fixed_point_index", np.arange(sm["fixed_points"].shape[0]), "1", "index of the fixed point")
    for name in ("fixed_points", "slopes"):
        attach(sm[name], k)
    for g in (f, pp, rm, rg, sm):
        label_rest(g)
    label_stability(f)


def label_floquet(g: h5py.Group) -> None:
    mode = scale(g, "mode", np.arange(g["multipliers_real"].shape[0]), "1", "multiplier, by decreasing modulus")
    for name in ("multipliers_real", "multipliers_imag", "multipliers_half_real", "multipliers_half_imag",
                 "multiplier_error"):
        if name in g:
            attach(g[name], mode)
    state = scale(g, "state", np.array(STATE, dtype=object), "1", "post-impact state component (rad, rad/s)")
    state_from = scale(g, "state_from", np.array(STATE, dtype=object), "1", "component DP is differentiated by")
    for name in ("jacobian", "jacobian_half"):
        attach(g[name], state, state_from)
    attach(g["fixed_state"], state)
    label_rest(g)


def label_stability(f: h5py.File) -> None:
    """Scales on the groups /floquet, /gsn, /sensitivity of a poincare file (after they were written)."""
    if "floquet" in f and not f["floquet/multipliers_real"].dims[0]:
        label_floquet(f["floquet"])
    if "gsn" in f and not f["gsn/norm"].dims[0]:
        g = f["gsn"]
        g["disturbances"].make_scale("disturbances")
        g["indicators"].make_scale("indicators")
        for name in ("norm", "error"):
            if g[name].shape == g["disturbances"].shape:
                attach(g[name], g["disturbances"])
        if g["pair"].shape == g["indicators"].shape + g["disturbances"].shape:
            attach(g["pair"], g["indicators"], g["disturbances"])
        label_rest(g)
    if "sensitivity" in f and not f["sensitivity/derivatives"].dims[0]:
        g = f["sensitivity"]
        g["keys"].make_scale("keys")
        g["quantities"].make_scale("quantities")
        attach(g["key_values"], g["keys"])
        attach(g["values"], g["quantities"])
        if g["derivatives"].shape == g["keys"].shape + g["quantities"].shape:
            attach(g["derivatives"], g["keys"], g["quantities"])
        label_rest(g)


def label_rest(g: h5py.Group) -> None:
    """Every dataset of ``g`` without scales gets ``<name>_dim<j>`` (indices), and ``units``: so that
    netCDF readers open the group whatever new dataset it holds."""
    for name, ds in list(g.items()):
        if not isinstance(ds, h5py.Dataset):
            continue
        if not ds.is_scale:
            for j in range(ds.ndim):
                if not len(ds.dims[j]):
                    attach_one = scale(g, f"{name}_dim{j}", np.arange(ds.shape[j]), "1", f"index of {name}, axis {j}")
                    ds.dims[j].attach_scale(attach_one)
        _units(ds)


def label_simulate(f: h5py.File) -> None:
    """Scales on a simulate file's datasets: per-step tables along ``step``, series along ``sample``."""
    f.attrs["Conventions"] = CONVENTIONS
    steps = f["steps"]
    n = steps["number"].shape[0]
    step = scale(steps, "step", np.arange(1, n + 1), "1", "step number (1-based)")
    for name, ds in steps.items():
        if name != "step":
            attach(ds, step)
            _units(ds)
    series = f["series"]
    rows = series["t"].shape[0]
    sample = scale(series, "sample", np.arange(rows), "1", "recorded point (an impact gives two, at the same t)")
    joint = scale(series, "joint", np.array(JOINTS, dtype=object), "1", "joint (q5: stance shank)")
    component = scale(series, "component", np.array(["R_x", "R_z"], dtype=object), "1", "reaction component")
    for name, ds in list(series.items()):
        if name in ("sample", "joint", "component"):
            continue
        extra = (component,) if name == "reaction" else (joint,) if ds.ndim == 2 else ()
        attach(ds, sample, *extra)
        if name != "t":
            ds.attrs["coordinates"] = "t"
        _units(ds)
    sm = f["summary"]
    done = scale(sm, "completed_step", np.arange(1, sm["sdot_end"].shape[0] + 1), "1", "completed step number")
    attach(sm["sdot_end"], done)
    comp = scale(sm, "state", np.array([*STATE, "s", "sdot", "W"], dtype=object), "1",
                 "component of the final state (rad, rad/s, 1, 1/s, J)")
    attach(sm["final_state"], comp)
    groups = [f]
    f.visititems(lambda name, obj: groups.append(obj) if isinstance(obj, h5py.Group) else None)
    for g in groups:  # every other dataset (a writer's new group) still opens in netCDF readers
        label_rest(g)


# ---- the xarray view -----------------------------------------------------------------------------


def open_result(path: str | os.PathLike):
    """A copwalk result file as an xarray object with named dimensions and coordinates.

    A sweep: an ``xarray.Dataset`` over the grid (one dimension per axis, named after its config key;
    ``status`` with CF flag meanings). A poincare or simulate file: an ``xarray.DataTree`` of its
    groups. Files written before the labels (format 1 without ``Conventions``) are labelled on the
    fly from what copwalk reads back, so old files open the same way.
    """
    import xarray as xr

    from copwalk.storage import open_h5, read_result, result_kind

    path = Path(path)
    kind = result_kind(path)
    with open_h5(path) as f:
        labelled = "Conventions" in f.attrs
    if labelled:
        if kind == "sweep":
            return xr.open_dataset(path, engine="h5netcdf")
        return xr.open_datatree(path, engine="h5netcdf")
    result = read_result(path)
    if kind == "sweep":
        return _sweep_dataset(result)
    return _in_memory(path, kind)


def _sweep_dataset(result):
    """An old (unlabelled) sweep file's grid view, from its SweepResult."""
    import xarray as xr

    from copwalk.sweep import spec_from_yaml

    spec = spec_from_yaml(result.spec_yaml)
    names = dim_names(spec)
    shape = tuple(result.shape)
    zipped = result.combine == "zip"
    dims = ["cell"] if zipped else names
    coords = {}
    for axis, name in zip(result.axes, names):
        num = axis.numeric()
        values = num if num is not None else np.arange(len(axis))
        coords[name] = (("cell",) if zipped else (name,), values, {"units": key_units(axis.keys[0]) if num is not None
                                                                       else "1"})
    meanings = ("pending", *result.labels)
    data = {"status": (dims, result.status.reshape(shape),
                       {"units": "1", "flag_values": np.arange(-1, len(result.labels), dtype=np.int8),
                        "flag_meanings": " ".join(meanings)}),
            "done": (dims, result.done.reshape(shape).astype(np.uint8), {"units": "1"})}
    for fld in result.fields:
        arr = result.data[fld.name]
        d = dims + (["step"] if arr.ndim == 2 else [])
        attrs = {"units": fld.units or "1", "description": fld.description}
        if "outcome" in fld.name:
            attrs.update(flag_values=np.array([-1, *(v for v, _ in OUTCOME_FLAGS)]),
                         flag_meanings=" ".join(["not_run", *(m for _, m in OUTCOME_FLAGS)]))
        data[fld.name] = (d, arr.reshape(shape + arr.shape[1:]), attrs)
    return xr.Dataset(data, coords=coords, attrs={"format": "copwalk-sweep", "name": result.name})


def _in_memory(path: Path, kind: str):
    """An old poincare or simulate file, labelled in a copy in memory, opened as a DataTree."""
    import io

    import xarray as xr

    buf = io.BytesIO(path.read_bytes())
    with h5py.File(buf, "r+") as f:
        (label_poincare if kind == "poincare" else label_simulate)(f)
    buf.seek(0)
    return xr.open_datatree(buf, engine="h5netcdf").load()
