"""`copwalk sweep`: spec validation, cells assembled by index (serial == pool == Dask), labels, the
HDF5 file's crash safety (SIGKILL at several moments, then resume) and refusal of another spec."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main
from copwalk.config import ConfigError, config_hash, load_config, with_overrides
from copwalk.storage import read_result
from copwalk.storage.sweep import SweepMismatchError, SweepWriter, read_sweep
from copwalk.sweep import (
    LABELS,
    SweepError,
    SweepResult,
    auto_chunk,
    load_spec,
    run_sweep,
    spec_from_dict,
    warm,
)

FAST = {"analysis": {"grid": 200, "phase_curves": 3, "map_samples": 10}}  # poincare in ~7 ms per cell
CLI = [sys.executable, "-c", "from copwalk.cli import main; main()"]


def write_spec(folder: Path, text: str, name: str = "spec.yaml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


POINCARE_SPEC = """\
base:
  analysis: {grid: 200, phase_curves: 3, map_samples: 10}
analysis: poincare
axes:
  - key: cop.start
    linspace: [-0.06, 0.08, %d]
  - key: cop.end
    values: [0.1, 0.18, 0.21]    # 0.21 m is beyond the toe: invalid cells
"""


def datasets(path: Path) -> dict[str, bytes]:
    """Every dataset of a file as raw bytes (bit-for-bit comparison), by HDF5 path."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()].tobytes()
        f.visititems(visit)
    return out


def same_result(a: SweepResult, b: SweepResult) -> None:
    assert a.status.tobytes() == b.status.tobytes()
    assert a.done.tobytes() == b.done.tobytes()
    assert list(a.config_hash) == list(b.config_hash)
    assert list(a.message) == list(b.message)
    assert a.data.keys() == b.data.keys()
    for name in a.data:
        assert a.data[name].tobytes() == b.data[name].tobytes(), name


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="module")
def spec7(tmp_path_factory):
    """A 7 x 3 law-1 CoP grid (21 cells, 7 of them invalid)."""
    path = write_spec(tmp_path_factory.mktemp("spec"), POINCARE_SPEC % 7)
    spec = load_spec(path)
    warm(spec)
    return spec


@pytest.fixture(scope="module")
def serial7(spec7):
    return run_sweep(spec7, chunk_size=1).result


# ---- the spec ---------------------------------------------------------------------------------------


def test_axes_expand_in_c_order_and_zip(tmp_path):
    spec = spec_from_dict({"base": FAST, "analysis": "poincare", "axes": [
        {"key": "cop.start", "linspace": [-0.06, 0.0, 3]},
        {"key": "control.kvs", "logspace": [0.5, 50, 3]},
        {"key": ["plant_error.shank.mass", "plant_error.shank.inertia"], "values": [0.1, [0.2, 0.3]]},
    ]})
    assert spec.shape == (3, 3, 2) and spec.n_cells == 18
    assert spec.axes[0].values == (-0.06, -0.03, 0.0)
    assert spec.axes[1].values == pytest.approx((0.5, 5.0, 50.0), rel=1e-12)
    assert spec.coords(1) == (0, 0, 1) and spec.coords(17) == (2, 2, 1)  # last axis fastest
    assert spec.overrides(1) == {"cop.start": -0.06, "control.kvs": 0.5, "plant_error.shank.mass": 0.2,
                                 "plant_error.shank.inertia": 0.3}
    assert spec.overrides(0)["plant_error.shank.inertia"] == 0.1  # one value for all the keys
    cfg = spec.cell_config(1)
    assert cfg == with_overrides(load_config(overrides={f"analysis.{k}": v for k, v in FAST["analysis"].items()}),
                                 spec.overrides(1))
    zipped = spec_from_dict({"analysis": "poincare", "combine": "zip", "axes": [
        {"key": "cop.start", "values": [-0.06, 0.0]}, {"key": "cop.end", "values": [0.18, 0.1]}]})
    assert zipped.shape == (2,) and zipped.overrides(1) == {"cop.start": 0.0, "cop.end": 0.1}
    ints = spec_from_dict({"analysis": "simulate", "axes": [{"key": "sim.steps", "linspace": [2, 6, 3]}]})
    assert ints.axes[0].values == (2, 4, 6) and ints.step_width == 6
    assert spec_from_dict({"analysis": "poincare"}).n_cells == 1  # no axes: the base alone


def test_spec_hash_is_the_content_not_the_name(tmp_path):
    a = spec_from_dict({"name": "a", "analysis": "poincare", "axes": [{"key": "cop.end", "values": [0.1, 0.2]}]})
    b = spec_from_dict({"name": "b", "description": "x", "analysis": "poincare",
                        "axes": [{"key": "cop.end", "values": [0.1, 0.2]}]})
    c = spec_from_dict({"analysis": "poincare", "axes": [{"key": "cop.end", "values": [0.1, 0.19]}]})
    d = spec_from_dict({"analysis": "poincare", "base": {"control": {"nu": 0.6}},
                        "axes": [{"key": "cop.end", "values": [0.1, 0.2]}]})
    assert a.spec_hash == b.spec_hash != c.spec_hash != d.spec_hash != a.spec_hash
    again = load_spec(write_spec(tmp_path, a.to_yaml()))
    assert again.spec_hash == a.spec_hash and again.axes == a.axes


def test_base_path_is_relative_to_the_spec(tmp_path):
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "law2.yaml").write_text("control: {law: 2, kvs: 3}\n")
    spec = load_spec(write_spec(tmp_path, "base: cfg/law2.yaml\nanalysis: poincare\n"))
    assert spec.base.control.law == 2 and spec.base.control.kvs == 3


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


def test_spec_errors_are_config_errors(tmp_path):
    with pytest.raises(ConfigError) as info:
        spec_from_dict({"analysis": "poincare", "combine": "grid"}, "s.yaml")
    assert str(info.value) == "s.yaml: combine: expected product or zip, got 'grid'"


# ---- running: labels, chunks, sinks -----------------------------------------------------------------


def test_cells_are_labelled_and_assembled_by_index(spec7, serial7):
    r = serial7
    assert r.complete and r.n_cells == 21 and r.labels == LABELS["poincare"]
    labels = r.label_array().reshape(7, 3)
    assert (labels[:, 2] == "invalid").all()  # cop.end = 0.21 m is beyond the toe
    assert "beyond the toe" in r.message[2] and r.config_hash[2] == ""
    assert labels[0, 1] == "cycle"  # the paper's profile, -0.06 -> 0.18 m
    assert r.grid("fixed_point")[0, 1] == pytest.approx(3.72, abs=0.02)
    for i in (0, 4, 10):  # each cell is exactly the analysis of its own config
        cfg = spec7.cell_config(i)
        assert r.config_hash[i] == config_hash(cfg)
        from copwalk.analysis.poincare import analyse

        ref = analyse(cfg)
        assert r.label(i) == ref.status
        np.testing.assert_array_equal(r["fixed_point"][i], ref.fixed_point)
        np.testing.assert_array_equal(r["slope"][i], ref.slope)


def test_chunk_size_and_sink_do_not_change_the_datasets(spec7, serial7, tmp_path):
    in_memory = run_sweep(spec7, chunk_size=5).result
    same_result(serial7, in_memory)
    with SweepWriter(tmp_path / "s.h5", spec7) as w:
        run_sweep(spec7, w, chunk_size=4)
    same_result(serial7, read_sweep(tmp_path / "s.h5"))
    assert isinstance(read_result(tmp_path / "s.h5"), SweepResult)


def test_a_cell_that_raises_is_recorded_and_the_sweep_goes_on(spec7, serial7, monkeypatch):
    import dataclasses

    from copwalk.sweep import CELLS

    real = CELLS["poincare"]

    def buggy(cfg, task):
        if cfg.cop.start > 0.05:
            raise ZeroDivisionError("a bug")
        return real.run(cfg, task)

    monkeypatch.setitem(CELLS, "poincare", dataclasses.replace(real, run=buggy))
    r = run_sweep(spec7, chunk_size=3).result
    bad = np.array([spec7.overrides(i)["cop.start"] > 0.05 and spec7.overrides(i)["cop.end"] <= 0.2
                    for i in range(r.n_cells)])
    assert bad.sum() == 4
    assert (r.label_array()[bad] == "error").all()
    assert all(m.startswith("ZeroDivisionError: a bug (at test_sweep.py:") for m in r.message[bad])
    assert np.isnan(r["fixed_point"][bad]).all()
    keep = ~bad
    assert r.status[keep].tobytes() == serial7.status[keep].tobytes()
    assert r["fixed_point"][keep].tobytes() == serial7["fixed_point"][keep].tobytes()


def test_law2_without_a_law1_cycle_is_a_no_cycle_cell():
    spec = spec_from_dict({"base": {**FAST, "control": {"law": 2}}, "analysis": "poincare",
                           "axes": [{"key": "cop.start", "values": [-0.06, 0.2]}]})
    r = run_sweep(spec).result
    assert list(r.label_array()) == ["cycle", "no_cycle"]


def test_every_cell_invalid_is_refused():
    spec = spec_from_dict({"analysis": "poincare", "axes": [{"key": "cop.end", "values": [0.3, 0.4]}]}, "s.yaml")
    with pytest.raises(SweepError, match="every one of the 2 cells is invalid"):
        run_sweep(spec)


def test_auto_chunk_keeps_chunks_long_and_balanced():
    assert auto_chunk(10_000, 2, 0.03) == 17  # ~0.5 s of work per chunk
    assert auto_chunk(40, 2, 0.03) == 5  # at least 4 chunks per worker
    assert auto_chunk(3, 8, 10.0) == 1


def test_basin_cells_label_the_full_simulation(tmp_path):
    spec = spec_from_dict({"base": {**FAST, "control": {"law": 2}}, "analysis": "basin", "steps": 3,
                           "converged_tol": 1e-3, "axes": [
                               {"key": "control.kvs", "values": [2.0, 20.0]},
                               {"key": "sim.speed_factor", "values": [1.0, 1.6, 3.0]}]})
    warm(spec)
    r = run_sweep(spec, chunk_size=2).result
    labels = r.label_array().reshape(2, 3)
    assert labels[1, 0] == labels[1, 1] == "converged"  # K_vs = 20 joins the cycle in about one step
    assert labels[1, 2] != "converged"  # three times the cyclic speed: no
    cycle = r["cycle_sdot1"]
    assert np.allclose(cycle, cycle[0]) and cycle[0] == pytest.approx(3.72, abs=0.02)
    assert abs(r.grid("cycle_slope")[1, 0]) < 0.01 < abs(r.grid("cycle_slope")[0, 0]) < 1
    conv = labels == "converged"
    assert (r.grid("rel_error")[conv] <= 1e-3).all()
    assert (r.grid("steps_to_converge")[conv] >= 1).all()
    assert (r.grid("steps_completed")[conv] == 3).all()
    assert r["sdot_end"].shape == (6, 3)
    np.testing.assert_array_equal(r["sdot_end"][:, -1][conv.ravel()], r["sdot_final"][conv.ravel()])


# ---- the file: crash safety, resume, refusal --------------------------------------------------------


def _raw_extents(path: Path) -> list[tuple[int, int]]:
    out = []
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out.append((obj.id.get_offset(), obj.id.get_storage_size()))
        f.visititems(visit)
    return out


def test_writes_after_creation_touch_only_raw_data(spec7, tmp_path):
    """The crash-safety premise: once created, the file's HDF5 metadata is never rewritten (only the
    superblock's 'open for writing' flag byte is set and cleared)."""
    path = tmp_path / "m.h5"
    w = SweepWriter(path, spec7)
    w.begin()
    w.close()
    before = np.frombuffer(path.read_bytes(), np.uint8).copy()
    extents = _raw_extents(path)
    assert all(offset is not None and size > 0 for offset, size in extents)
    with SweepWriter(path, spec7) as w:  # resume: computes every pending cell
        run_sweep(spec7, w, chunk_size=2)
    after = np.frombuffer(path.read_bytes(), np.uint8)
    assert after.size == before.size  # nothing allocated, nothing resized
    metadata = np.ones(before.size, bool)
    for offset, size in extents:
        metadata[offset:offset + size] = False
    metadata[20:24] = False  # superblock v0 file consistency flags
    changed = np.flatnonzero(metadata & (before != after))
    assert changed.size == 0, changed[:10]
    with h5py.File(path, "r") as f:
        for name in ("cells/done", "cells/status", "results/fixed_point"):
            assert f[name].chunks is None and f[name].compression is None  # contiguous


def test_resume_computes_only_the_missing_cells(spec7, serial7, tmp_path):
    path = tmp_path / "r.h5"

    class Stop(Exception):
        pass

    class StopAfter(SweepWriter):
        writes = 0

        def write(self, chunk):
            if StopAfter.writes == 3:
                raise Stop
            StopAfter.writes += 1
            super().write(chunk)

    with pytest.raises(Stop), StopAfter(path, spec7) as w:
        run_sweep(spec7, w, chunk_size=2)
    partial = read_sweep(path)
    assert 0 < partial.n_done < partial.n_cells
    assert (partial.status[~partial.done] == -1).all()
    with SweepWriter(path, spec7) as w:
        assert not w.fresh and len(w.pending()) == partial.n_cells - partial.n_done
        run = run_sweep(spec7, w, chunk_size=2)
    assert run.n_todo == partial.n_cells - partial.n_done
    same_result(serial7, run.result)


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


# ---- serial == process pool == Dask -----------------------------------------------------------------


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


# ---- SIGKILL at several moments, then resume --------------------------------------------------------


def _start(spec: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([*CLI, "sweep", str(spec), "-o", str(out), "--chunk", "1", "--quiet", *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)


def _wait_for(proc: subprocess.Popen, condition, timeout: float = 60.0) -> bool:
    """Poll ``condition()`` until it holds (True) or the process ends (False)."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if condition():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.0005)
    raise AssertionError("timeout")


def _kill(proc: subprocess.Popen) -> int:
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its worker processes (our own session)
    except ProcessLookupError:
        pass
    proc.wait(30)
    return proc.returncode


def test_sigkill_at_any_moment_then_resume_equals_an_uninterrupted_run(tmp_path):
    spec = write_spec(tmp_path, POINCARE_SPEC % 30)  # 90 cells, 30 invalid, ~10 ms each, one per chunk
    reference = tmp_path / "reference.h5"
    with SweepWriter(reference, load_spec(spec)) as sink:  # uninterrupted, in this process
        run_sweep(load_spec(spec), sink)
    out = tmp_path / "killed.h5"
    part = lambda: any(tmp_path.glob(f".{out.name}.*.part"))  # noqa: E731
    exists = out.exists

    def first_write(t0):  # the file's mtime moves: this run has written a chunk
        return lambda: out.exists() and os.stat(out).st_mtime_ns != t0

    moments = [  # (what to wait for, then how long to wait before SIGKILL, extra options)
        ("start", 0.25, ("--workers", "1")),  # during the interpreter's imports
        ("part", 0.0, ("--workers", "1")),  # while the pre-allocated file is being created
        ("exists", 0.0, ("--workers", "1")),  # just after creation: reopening, first writes
        ("write", 0.0, ("--workers", "1")),  # as a resumed run reopens the file for writing
        ("write", 0.03, ("--workers", "1")),  # while it writes its first chunks
        ("write", 0.12, ("--workers", "2")),  # a pool run: its workers die with it
        ("write", 0.1, ("--workers", "1")),
    ]
    done_counts, killed = [], 0
    for event, delay, extra in moments:
        t0 = os.stat(out).st_mtime_ns if out.exists() else 0
        proc = _start(spec, out, *extra)
        condition = {"start": lambda: True, "part": part, "exists": exists, "write": first_write(t0)}[event]
        if _wait_for(proc, condition):
            time.sleep(delay)
            code = _kill(proc)
        else:
            code = proc.returncode
        killed += code == -signal.SIGKILL
        if out.exists():  # never corrupt: always readable, a prefix of the work done
            partial = read_sweep(out)
            done_counts.append(partial.n_done)
            assert (partial.status[~partial.done] == -1).all()
    print("kills:", killed, "cells done after each:", done_counts)
    assert killed >= 5
    assert done_counts == sorted(done_counts)
    assert any(30 < n < 90 for n in done_counts), done_counts  # some kills landed mid-computation
    proc = _start(spec, out, "--workers", "1")
    assert proc.wait(120) == 0, proc.stderr.read().decode()
    assert datasets(out) == datasets(reference)
    assert not list(tmp_path.glob(".*.part"))  # the killed creation's temporary file was removed
