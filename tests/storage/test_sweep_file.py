"""The sweep file's crash safety: writes after creation touch only raw data, resume computes only the
missing cells, and a SIGKILL at several moments then a resume gives the uninterrupted run's file."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from copwalk.storage.sweep import SweepWriter, read_sweep
from copwalk.sweep import load_spec, run_sweep
from tests.helpers import CLI, POINCARE_SPEC, datasets, same_result, write_spec

def _raw_extents(path: Path) -> list[tuple[int, int]]:
    out = []
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not obj.is_virtual:  # the root grid view has no storage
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


@pytest.mark.slow  # 15-35 s: kept out of the fast default (pytest -m slow runs it)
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


def test_a_large_sweep_file_is_contiguous_and_carries_the_header(tmp_path):
    """Above 1024 cells too, every dataset is contiguous and uncompressed (written in place on
    resume); the root attributes are those of every result file, with the base config's hash."""
    from copwalk.config import config_hash
    from copwalk.storage import FORMAT_VERSION
    from copwalk.sweep import spec_from_dict

    spec = spec_from_dict({"analysis": "simulate", "steps": 2, "axes": [
        {"key": "cop.start", "linspace": [-0.06, 0.0, 40]}, {"key": "cop.end", "linspace": [0.1, 0.18, 30]}]})
    path = tmp_path / "big.h5"
    SweepWriter(path, spec).begin()
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "copwalk-sweep" and f.attrs["format_version"] == FORMAT_VERSION
        assert f.attrs["config_hash"] == config_hash(spec.base) and "robot:" in f.attrs["config"]
        assert {"copwalk_version", "created", "spec", "spec_hash", "labels"} <= set(f.attrs)
        sizes = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                assert obj.chunks is None and obj.compression is None, name
                sizes.append(obj.size)

        f.visititems(visit)
    assert max(sizes) == 1200 * 2
