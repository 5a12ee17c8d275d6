"""The one atomic writer of result files: nothing under the name until complete, no temporary left,
an update keeps the original when interrupted, an exclusive write never replaces a file."""

from __future__ import annotations

import os
import subprocess
import sys

import h5py
import pytest

from copwalk.storage import FORMAT_VERSION, atomic_h5, write_header


def parts(folder):
    return sorted(p.name for p in folder.glob(".*.part"))


def test_a_failed_write_leaves_nothing(tmp_path):
    path = tmp_path / "sub" / "r.h5"
    with pytest.raises(RuntimeError), atomic_h5(path) as f:
        f["x"] = [1.0, 2.0]
        assert not path.exists()  # built in memory: nothing on disk before the block ends
        raise RuntimeError("interrupted")
    assert not path.exists() and parts(path.parent) == []


def test_a_complete_write_is_renamed_into_place_with_the_umask(tmp_path):
    path = tmp_path / "r.h5"
    with atomic_h5(path) as f:
        write_header(f, "poincare", "robot: {}\n", "0123")
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~umask
    with h5py.File(path) as f:
        assert f.attrs["format"] == "copwalk-poincare" and f.attrs["format_version"] == FORMAT_VERSION
        assert {"copwalk_version", "created", "config", "config_hash"} <= set(f.attrs)
    assert parts(tmp_path) == []


def test_an_interrupted_update_keeps_the_original(tmp_path):
    path = tmp_path / "r.h5"
    with atomic_h5(path) as f:
        f["a"] = 1
    before = path.read_bytes()
    with pytest.raises(KeyboardInterrupt), atomic_h5(path, update=True) as f:
        assert "a" in f  # the block starts from a copy
        f["b"] = 2
        raise KeyboardInterrupt
    assert path.read_bytes() == before and parts(tmp_path) == []
    with atomic_h5(path, update=True) as f:
        f["b"] = 2
    with h5py.File(path) as f:
        assert sorted(f) == ["a", "b"]


def test_an_exclusive_write_never_replaces_a_file(tmp_path):
    path = tmp_path / "r.h5"
    path.write_bytes(b"someone else's")
    with pytest.raises(FileExistsError), atomic_h5(path, exclusive=True) as f:
        f["a"] = 1
    assert path.read_bytes() == b"someone else's" and parts(tmp_path) == []


def test_temporaries_of_dead_processes_are_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True).stdout.strip()
    path = tmp_path / "r.h5"
    stale = [tmp_path / f".r.h5.{dead}.part", tmp_path / f".r.h5.{dead}.x1y2.part"]  # 0.1's and today's names
    alive = tmp_path / ".r.h5.1.abcd.part"  # pid 1 is alive
    other = tmp_path / f".other.h5.{dead}.part"
    for p in (*stale, alive, other):
        p.write_bytes(b"")
    with atomic_h5(path) as f:
        f["a"] = 1
    assert not any(p.exists() for p in stale)
    assert alive.exists() and other.exists()


def test_an_output_under_a_regular_file_is_a_result_file_error(tmp_path):
    from copwalk.errors import ResultFileError

    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ResultFileError, match="is a file, not a folder"), atomic_h5(blocker / "r.h5"):
        pass
