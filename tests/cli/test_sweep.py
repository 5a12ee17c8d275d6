"""`copwalk sweep`: one-line errors for bad specs, refusal of another spec's file, the summary line and
JSON, and serial == process pool == Dask, bit for bit."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main
from copwalk.storage.sweep import SweepMismatchError, SweepWriter, read_sweep
from copwalk.sweep import load_spec, run_sweep, warm
from tests.helpers import POINCARE_SPEC, datasets, same_result, write_spec

@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


BAD_SPECS = [
    ("analysis: poincare\naxis: []\n", "axis", "did you mean 'axes'?"),
    ("analysis: poincaré\n", "analysis", "did you mean 'poincare'?"),
    ("analysis: poincare\naxes: [{key: cop.strat, values: [0]}]\n", "axes[0].key",
     "cop.strat: unknown key (did you mean 'start'?)"),
    ("analysis: poincare\naxes: [{key: cop.end, lnspace: [0, 1, 2]}]\n", "axes[0].lnspace", "did you mean 'linspace'?"),
    ("analysis: poincare\naxes: [{key: cop.end, values: [0.1], linspace: [0, 1, 2]}]\n", "axes[0]", "exactly one"),
    ("analysis: poincare\naxes: [{key: control.kvs, logspace: [0, 10, 3]}]\n", "axes[0].logspace", "> 0"),
    ("analysis: poincare\naxes: [{key: cop.end, linspace: [0, 0.1, 2.5]}]\n", "axes[0].linspace", "count"),
    ("analysis: poincare\ncombine: zip\naxes: [{key: cop.end, values: [0.1, 0.2]}, "
     "{key: cop.start, values: [0]}]\n", "axes[1]", "equal length"),
    ("analysis: poincare\naxes: [{key: cop.end, values: [0.1]}, {key: cop.end, values: [0.2]}]\n",
     "axes[1].key", "already swept"),
    ("analysis: poincare\nsteps: 5\n", "steps", "only for the simulate and basin"),
    ("analysis: basin\nconverged_tol: 2\n", "converged_tol", "0 < tol < 1"),
    ("analysis: poincare\nbase: {control: {law: 3}}\n", "base.control.law", "expected 1"),
    ("analysis: poincare\nbase: nowhere.yaml\n", "base", "nowhere.yaml: cannot read file"),
    ("analysis: poincare\naxes: [{key: 'sim.joint_offset[7]', values: [1]}]\n", "axes[0].key", "out of range"),
    ("analysis: poincare\naxes: [{key: cop.end, values: [0.25]}]\n", "axes", "every one of the 1 cells is invalid"),
]


@pytest.mark.parametrize("text, key, fragment", BAD_SPECS)
def test_bad_specs_are_one_line_exit_2(runner, tmp_path, text, key, fragment):
    path = write_spec(tmp_path, text)
    res = runner.invoke(main, ["sweep", str(path), "-o", str(tmp_path / "out.h5"), "--workers", "1"])
    assert res.exit_code == 2, res.output
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in res.output, res.stderr
    assert fragment in lines[0]
    if key:
        assert lines[0].startswith(f"Error: {path}: {key}: ")
    assert not (tmp_path / "out.h5").exists()


def test_another_spec_is_refused(runner, spec7, tmp_path):
    path = tmp_path / "x.h5"
    with SweepWriter(path, spec7) as w:
        run_sweep(spec7, w)
    before = datasets(path)
    other = write_spec(tmp_path, POINCARE_SPEC % 5, "other.yaml")
    res = runner.invoke(main, ["sweep", str(other), "-o", str(path), "--workers", "1"])
    assert res.exit_code == 2
    assert "holds a different sweep" in res.stderr and "never mixed" in res.stderr
    assert len(res.stderr.splitlines()) == 1
    assert datasets(path) == before
    with pytest.raises(SweepMismatchError):
        SweepWriter(path, load_spec(other))
    (tmp_path / "p.h5").write_bytes(b"")
    with h5py.File(tmp_path / "p.h5", "w") as f:
        f.attrs["format"] = "copwalk-poincare"
    res = runner.invoke(main, ["sweep", str(other), "-o", str(tmp_path / "p.h5"), "--workers", "1"])
    assert res.exit_code == 2 and "is a copwalk-poincare file; refusing to overwrite" in res.stderr


def test_resume_flag_needs_the_file(runner, tmp_path):
    spec = write_spec(tmp_path, POINCARE_SPEC % 2)
    res = runner.invoke(main, ["sweep", str(spec), "-o", str(tmp_path / "none.h5"), "--resume"])
    assert res.exit_code == 2 and "nothing to resume" in res.stderr


def test_cli_summary_json_and_rerun(runner, tmp_path, serial7, spec7):
    spec = write_spec(tmp_path, spec7.to_yaml())
    out = tmp_path / "c.h5"
    res = runner.invoke(main, ["sweep", str(spec), "-o", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    assert res.stdout.count("\n") == 1  # one summary line, no progress bar (not a terminal)
    line = res.stdout.strip()
    assert line.startswith("copwalk sweep spec: 21 cells, 21 computed now: cycle ")
    assert "invalid 7" in line and "error 0" in line and f"-> {out}" in line
    assert "7 cells are invalid configurations" in res.stderr
    same_result(serial7, read_sweep(out))
    res = runner.invoke(main, ["sweep", str(spec), "-o", str(out), "--workers", "1", "--json", "--quiet"])
    assert res.exit_code == 0 and res.stderr == ""
    data = json.loads(res.stdout)
    assert data["computed"] == 0 and data["done"] == 21 and data["counts"]["invalid"] == 7


@pytest.fixture(scope="module")
def small_spec_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("par")
    path = write_spec(folder, POINCARE_SPEC % 6)
    warm(load_spec(path))
    return path


@pytest.fixture(scope="module")
def pool_file(small_spec_file):
    out = small_spec_file.parent / "pool.h5"
    res = CliRunner().invoke(main, ["sweep", str(small_spec_file), "-o", str(out), "--workers", "2",
                                    "--chunk", "2"])
    assert res.exit_code == 0, res.output
    assert "on 2 workers" in res.stdout
    return out


def test_two_workers_equal_serial(small_spec_file, pool_file, runner):
    out = small_spec_file.parent / "serial.h5"
    res = runner.invoke(main, ["sweep", str(small_spec_file), "-o", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    assert datasets(out) == datasets(pool_file)


@pytest.mark.slow  # 15-35 s: kept out of the fast default (pytest -m slow runs it)
def test_dask_cluster_equals_the_process_pool(small_spec_file, pool_file, runner):
    from distributed import LocalCluster

    out = small_spec_file.parent / "dask.h5"
    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        res = runner.invoke(main, ["sweep", str(small_spec_file), "-o", str(out), "--scheduler",
                                   cluster.scheduler_address, "--chunk", "3"])
    assert res.exit_code == 0, res.output
    assert "Dask cluster" in res.stdout
    assert datasets(out) == datasets(pool_file)


@pytest.mark.slow  # 15-35 s: kept out of the fast default (pytest -m slow runs it)
def test_simulate_cells_two_workers_equal_serial(runner, tmp_path):
    path = write_spec(tmp_path, """\
analysis: simulate
steps: 2
base: {plant_error: {torso: {mass: 0.5, inertia: 0.3}}}
axes:
  - {key: control.law, values: [1, 2]}
  - {key: [plant_error.shank.mass, plant_error.shank.inertia], values: [-0.3, 0.3]}
""")
    spec = load_spec(path)
    warm(spec)
    serial = run_sweep(spec).result
    out = tmp_path / "pool.h5"
    res = runner.invoke(main, ["sweep", str(path), "-o", str(out), "--workers", "2", "--chunk", "1"])
    assert res.exit_code == 0, res.output
    same_result(serial, read_sweep(out))
    assert set(serial.label_array()) <= {"completed", "cop_outside"}
    done = serial.label_array() == "completed"
    assert done.any() and (serial["steps_completed"][done] == 2).all()
    assert np.isfinite(serial["cop_saturation"][done]).all()
