"""Every kind of result opens in xarray (h5netcdf) with named dimensions and coordinates, CF flag
meanings on outcome codes and units on every variable; old files open through copwalk.open_result."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

xr = pytest.importorskip("xarray")
pytest.importorskip("h5netcdf")

import copwalk  # noqa: E402
from copwalk.outcomes import Outcome  # noqa: E402
from copwalk.storage import read_result  # noqa: E402
from copwalk.storage.sweep import SweepWriter  # noqa: E402
from copwalk.sweep import ChunkResult, load_spec, spec_from_dict  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "v0.1"


def _fill(path, spec, status_of=lambda i: i % 3):
    """Write every cell with synthetic values (value of field = flat cell index + 0.5)."""
    n = spec.n_cells
    idx = np.arange(n, dtype=np.int64)
    width = max(spec.step_width, 1)
    values = {}
    for f in spec.fields:
        base = (idx + 0.5) if f.dtype == "f8" else idx.copy()
        values[f.name] = np.repeat(base[:, None], width, axis=1) if f.per_step else base
    with SweepWriter(path, spec) as w:
        w.write(ChunkResult(idx, np.array([status_of(i) for i in idx], np.int8), ["0" * 16] * n, [""] * n, values))


def _units_everywhere(ds):
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert "units" in var.attrs, name


def test_the_27_by_27_cop_profile_sweep_opens_on_its_axes(tmp_path):
    spec = load_spec(ROOT / "configs" / "sweeps" / "cop-profile.yaml")
    path = tmp_path / "cop.h5"
    _fill(path, spec)
    ds = xr.open_dataset(path, engine="h5netcdf")
    assert ds["fixed_point"].dims == ("cop.start", "cop.end") and ds.sizes == {"cop.start": 27, "cop.end": 27}
    np.testing.assert_allclose(ds["cop.start"].values, spec.axes[0].numeric())
    assert ds["cop.start"].attrs["units"] == "m"
    # the grid is the flat cells in C order: cell (i, j) is flat index 27 i + j
    assert ds["fixed_point"].values[3, 5] == 3 * 27 + 5 + 0.5
    st = ds["status"]
    meanings = st.attrs["flag_meanings"].split()
    assert list(st.attrs["flag_values"]) == list(range(-1, len(spec.labels)))
    assert meanings == ["pending", *spec.labels]
    assert meanings[list(st.attrs["flag_values"]).index(int(st.values[0, 1]))] == spec.labels[1]
    _units_everywhere(ds)
    ds.close()
    assert read_result(path).n_done == 729  # copwalk's own reader is unchanged


def test_a_per_step_sweep_has_a_step_dim_and_outcome_flags(tmp_path):
    spec = spec_from_dict({"analysis": "simulate", "steps": 3, "axes": [
        {"key": "control.kvs", "values": [2, 20]}, {"key": "cop.end", "values": [0.15, 0.18]}]})
    path = tmp_path / "sim.h5"
    _fill(path, spec, status_of=lambda i: 0)
    ds = xr.open_dataset(path, engine="h5netcdf")
    per_step = [v for v in ds.data_vars.values() if "step" in v.dims]
    assert per_step and per_step[0].dims == ("control.kvs", "cop.end", "step")
    assert list(ds["step"].values) == [1, 2, 3]
    outcome = ds["outcome"]
    pairs = dict(zip(outcome.attrs["flag_values"], outcome.attrs["flag_meanings"].split()))
    assert pairs[int(Outcome.FELL_BACK)] == Outcome.FELL_BACK.label and pairs[-1] == "not_run"
    assert ds["control.kvs"].attrs["units"] == "1/s"
    _units_everywhere(ds)
    ds.close()


def test_a_zipped_sweep_runs_along_cell_with_its_axes_as_coordinates(tmp_path):
    spec = spec_from_dict({"analysis": "poincare", "combine": "zip", "axes": [
        {"key": "cop.start", "values": [-0.06, -0.04, -0.02]}, {"key": "cop.end", "values": [0.1, 0.14, 0.18]}]})
    path = tmp_path / "zip.h5"
    _fill(path, spec)
    ds = xr.open_dataset(path, engine="h5netcdf")
    assert ds["fixed_point"].dims == ("cell",)
    assert "cop.start" in ds.coords and list(ds["cop.end"].values) == [0.1, 0.14, 0.18]
    ds.close()


def _rewrite(kind: str, tmp_path: Path) -> Path:
    """A v0.1 file read back and written by this copwalk (so: labelled)."""
    result = read_result(DATA / f"{kind}-v0.1.h5")
    out = tmp_path / f"{kind}.h5"
    if kind.startswith("poincare"):
        from copwalk.storage.poincare import write_poincare
        from copwalk.storage.stability import read_floquet, write_stability

        write_poincare(out, result, "0" * 16)
        floquet = read_floquet(DATA / f"{kind}-v0.1.h5")
        if floquet is not None:
            write_stability(out, floquet)
    else:
        from copwalk.storage.simulate import write_simulation

        write_simulation(out, result, "0" * 16)
    return out


@pytest.mark.parametrize("fresh", [True, False], ids=["written-now", "v0.1"])
def test_poincare_files_open_as_a_tree_of_named_dims(tmp_path, fresh):
    path = _rewrite("poincare-full", tmp_path) if fresh else DATA / "poincare-full-v0.1.h5"
    tree = copwalk.open_result(path)
    pp = tree["phase_plane"].ds
    assert pp["curves"].dims == ("sdot0", "point", "column")
    assert list(pp["column"].values) == ["s", "sdot", "sddot", "cop", "R_z", "R_x", "t"]
    codes = dict(zip(pp["outcomes"].attrs["flag_values"], pp["outcomes"].attrs["flag_meanings"].split()))
    assert codes[int(Outcome.TOOK_OFF)] == "took_off"
    assert tree["return_map"].ds["sdot_k1"].dims == ("sdot_k",)
    assert tree["region"].ds["admissible"].dims == ("s", "sdot")
    assert tree["floquet"].ds["jacobian"].dims == ("state", "state_from")
    for group in ("phase_plane", "return_map", "region", "summary", "floquet"):
        _units_everywhere(tree[group].ds)
    if fresh:  # the file itself, without copwalk
        assert xr.open_dataset(path, engine="h5netcdf", group="return_map")["sdot_k1"].dims == ("sdot_k",)


@pytest.mark.parametrize("fresh", [True, False], ids=["written-now", "v0.1"])
def test_simulate_files_have_steps_and_samples(tmp_path, fresh):
    path = _rewrite("simulate", tmp_path) if fresh else DATA / "simulate-v0.1.h5"
    tree = copwalk.open_result(path)
    steps = tree["steps"].ds
    assert steps["sdot_end"].dims == ("step",) and list(steps["step"].values) == [1, 2]
    series = tree["series"].ds
    assert series["q"].dims == ("sample", "joint") and "t" in series["q"].coords
    assert series["reaction"].dims == ("sample", "component")
    assert series["q"].attrs["units"] == "rad"
    _units_everywhere(series)
    _units_everywhere(steps)


def test_an_old_sweep_file_opens_on_its_axes():
    ds = copwalk.open_result(DATA / "sweep-v0.1.h5")
    old = read_result(DATA / "sweep-v0.1.h5")
    names = [a.name for a in old.axes]
    assert ds["status"].dims == tuple(names) and ds.sizes == dict(zip(names, old.shape))
    np.testing.assert_array_equal(ds["status"].values.ravel(), old.status)
    assert ds["status"].attrs["flag_meanings"].split()[1:] == list(old.labels)


def test_the_stability_groups_get_named_dims(tmp_path):
    """/gsn and /sensitivity (as storage.stability writes them) open with their names as coordinates."""
    import h5py

    from copwalk.storage.labels import label_stability

    path = tmp_path / "st.h5"
    with h5py.File(path, "w") as f:
        g = f.create_group("gsn")
        g["disturbances"] = np.array(["push", "ground"], dtype=h5py.string_dtype())
        g["indicators"] = np.array(["step_time", "speed", "clearance"], dtype=h5py.string_dtype())
        g["norm"] = np.ones(2)
        g["error"] = np.zeros(2)
        g["pair"] = np.ones((3, 2))
        g["A"] = np.eye(10)
        s = f.create_group("sensitivity")
        s["keys"] = np.array(["cop.end"], dtype=h5py.string_dtype())
        s["quantities"] = np.array(["fixed_point", "slope"], dtype=h5py.string_dtype())
        s["key_values"] = np.array([0.18])
        s["values"] = np.array([3.7, 0.68])
        s["derivatives"] = np.array([[1.0, 2.0]])
        label_stability(f)
    tree = xr.open_datatree(path, engine="h5netcdf")
    assert tree["gsn"].ds["pair"].dims == ("indicators", "disturbances")
    assert list(tree["gsn"].ds["disturbances"].values) == ["push", "ground"]
    assert tree["gsn"].ds["A"].dims == ("A_dim0", "A_dim1")
    assert tree["sensitivity"].ds["derivatives"].sel(keys="cop.end", quantities="slope") == 2.0
    _units_everywhere(tree["gsn"].ds)
