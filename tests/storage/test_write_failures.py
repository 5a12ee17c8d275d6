"""Write failures end in one line naming the path and the cause, and leave nothing behind: a file-size
limit (``ulimit -f`` with SIGXFSZ ignored, as a full disk without root), no permission, no free space."""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys

import pytest

from copwalk.errors import OutputRefused, WriteFailure
from copwalk.storage import atomic_h5
from copwalk.storage.safety import check_overwrite, write_bytes


def _limited(limit: int):
    def pre():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return pre


WRITER = """
import numpy as np, sys
from copwalk.storage import atomic_h5
with atomic_h5(sys.argv[1]) as f:
    f["x"] = np.random.default_rng(0).random(200_000)   # 1.6 MB, above the 100 kB limit
"""


def test_a_file_size_limit_is_one_line_and_leaves_nothing(tmp_path):
    out = tmp_path / "r.h5"
    res = subprocess.run([sys.executable, "-c", WRITER, str(out)], capture_output=True, text=True,
                         preexec_fn=_limited(100_000), env={**os.environ, "PYTHONPATH": os.getcwd()})
    assert res.returncode != 0 and res.returncode != -signal.SIGSEGV
    last = res.stderr.strip().splitlines()[-1]
    assert "WriteFailure" in last and str(out) in last and "EFBIG" in last, res.stderr
    assert list(tmp_path.iterdir()) == []  # no result, no .part


def test_no_free_space_is_refused_before_writing(tmp_path, monkeypatch):
    import copwalk.storage.safety as safety

    monkeypatch.setattr(safety, "free_bytes", lambda folder: 1000)
    with pytest.raises(WriteFailure, match=r"not enough free space: the file needs .* 1 kB free"):
        write_bytes(tmp_path / "r.h5", b"x" * 5000)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_a_read_only_folder_is_one_line(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(WriteFailure, match="permission denied"), atomic_h5(ro / "r.h5") as f:
            f["a"] = 1
    finally:
        ro.chmod(0o700)
    assert list(ro.iterdir()) == []


def test_an_eacces_while_writing_is_one_line_without_part(tmp_path, monkeypatch):
    """As root cannot be denied a write, the OS failure is injected at the write itself."""
    import errno

    def denied(fd, data):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(os, "write", denied)
    with pytest.raises(WriteFailure, match=r"r\.h5: cannot write: permission denied \(EACCES\)"):
        write_bytes(tmp_path / "r.h5", b"abc")
    assert list(tmp_path.iterdir()) == []


def test_overwrite_only_a_rerun_or_forced(tmp_path):
    path = tmp_path / "r.h5"
    with atomic_h5(path) as f:
        f.attrs["format"] = "copwalk-sweep"
        f.attrs["config_hash"] = "abc"
    check_overwrite(path, "sweep", "abc")  # a rerun: allowed
    with pytest.raises(OutputRefused, match="is a copwalk-sweep file; refusing to overwrite"):
        check_overwrite(path, "poincare", "abc")
    with pytest.raises(OutputRefused, match="another config"):
        check_overwrite(path, "sweep", "def")
    check_overwrite(path, "poincare", "abc", force=True)
    other = tmp_path / "notes.txt"
    other.write_text("mine")
    with pytest.raises(OutputRefused, match="not a copwalk result"):
        check_overwrite(other, "simulate", "abc")


def _synthetic(cells: int = 12, size: int = 3):
    """A poincare sweep spec and synthetic chunks (no analysis runs: only the writing is tested)."""
    import numpy as np

    from copwalk.sweep import ChunkResult, spec_from_dict

    spec = spec_from_dict({"analysis": "poincare", "axes": [{"key": "cop.start", "linspace": [-0.06, 0.0, cells]}]})
    chunks = []
    for lo in range(0, cells, size):
        idx = np.arange(lo, min(cells, lo + size), dtype=np.int64)
        values = {f.name: (idx + 0.5) if f.dtype == "f8" else idx.copy() for f in spec.fields}
        chunks.append(ChunkResult(idx, np.zeros(idx.size, np.int8), ["0123456789abcdef"] * idx.size,
                                  [f"cell {i}" for i in idx], values))
    return spec, chunks


def test_a_write_failure_mid_sweep_keeps_the_done_cells_and_resumes(tmp_path, monkeypatch):
    """ENOSPC at a checkpoint (the fsync, where a full disk or a lost device reports): one WriteFailure
    line, the cells flagged done before it intact, and the resumed file equals an uninterrupted one."""
    import errno

    from copwalk.storage.sweep import SweepWriter, read_sweep
    from tests.helpers import datasets

    spec, chunks = _synthetic()
    reference = tmp_path / "ref.h5"
    with SweepWriter(reference, spec) as w:
        for c in chunks:
            w.write(c)
    path = tmp_path / "w.h5"
    calls = {"n": 0}
    real = os.fsync

    def failing(fd):
        calls["n"] += 1
        if calls["n"] == 2 + 2 * 2 + 1:  # creation (file, folder), two chunks, then the third chunk's data
            raise OSError(errno.ENOSPC, "No space left on device")
        real(fd)

    monkeypatch.setattr(os, "fsync", failing)
    with pytest.raises(WriteFailure, match=r"w\.h5: cannot write: no space left on device \(ENOSPC\); the cells "
                                           r"already done are kept"), SweepWriter(path, spec) as w:
        for c in chunks:
            w.write(c)
    monkeypatch.setattr(os, "fsync", real)
    partial = read_sweep(path)
    assert partial.n_done == 6 and list(tmp_path.glob(".*.part")) == []
    with SweepWriter(path, spec) as w:
        assert list(w.pending()) == list(range(6, 12))
        for c in chunks:
            if c.indices[0] >= 6:
                w.write(c)
    assert datasets(path) == datasets(reference)


def test_sweep_checkpoints_are_fsynced(tmp_path, monkeypatch):
    from copwalk.storage.sweep import SweepWriter

    spec, chunks = _synthetic()
    seen = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (seen.append(fd), real(fd)))
    with SweepWriter(tmp_path / "f.h5", spec) as w:
        for c in chunks:
            w.write(c)
    assert len(seen) == 2 + 2 * len(chunks)  # the creation (file, folder); data then done flags per chunk
    seen.clear()
    with SweepWriter(tmp_path / "g.h5", spec, fsync=False) as w:
        for c in chunks:
            w.write(c)
    assert len(seen) == 2  # only the creation's
