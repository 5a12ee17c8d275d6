"""A sweep against its environment (issue 14, slow): the disk full at creation (a file-size limit, no root),
kills at random moments, a resume to the uninterrupted file; pool workers end with a killed parent."""

from __future__ import annotations

import os
import random
import resource
import signal
import subprocess
import time
from pathlib import Path

import pytest

from copwalk.storage.sweep import SweepWriter, file_size, read_sweep
from copwalk.sweep import load_spec, run_sweep
from tests.helpers import CLI, POINCARE_SPEC, datasets, write_spec

pytestmark = pytest.mark.slow


def _limit(nbytes: int):
    def pre():
        os.setsid()
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # past the limit, write() fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return pre


def _sweep(spec: Path, out: Path, *extra: str, preexec=os.setsid) -> subprocess.Popen:
    return subprocess.Popen([*CLI, "sweep", str(spec), "-o", str(out), "--chunk", "1", "--quiet", *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=preexec)


def test_disk_full_once_and_five_kills_resume_to_the_uninterrupted_file(tmp_path):
    spec_path = write_spec(tmp_path, POINCARE_SPEC % 30)  # 90 cells
    spec = load_spec(spec_path)
    reference = tmp_path / "reference.h5"
    with SweepWriter(reference, spec) as sink:
        run_sweep(spec, sink)
    out = tmp_path / "out.h5"

    # 1. the disk "fills" while the pre-allocated file is written: one line, exit 1, nothing left
    proc = _sweep(spec_path, out, "--workers", "1", preexec=_limit(file_size(spec) // 3))
    err = proc.communicate(timeout=120)[1].decode()
    assert proc.returncode == 1, err
    assert err.count("\n") == 1 and "Traceback" not in err and str(out) in err and "EFBIG" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["reference.h5", "spec.yaml"]

    # 2. five kills at random moments of the computation, each resumed by the next run
    rng = random.Random(14)
    done = []
    kills = 0
    while kills < 5:
        mtime = os.stat(out).st_mtime_ns if out.exists() else 0
        proc = _sweep(spec_path, out, "--workers", rng.choice(["1", "2"]))
        t0 = time.monotonic()
        # one kill while the run starts; the others at a random moment after it touched the file
        wrote = (lambda: True) if kills == 1 else (lambda: out.exists() and os.stat(out).st_mtime_ns != mtime)
        while not wrote() and proc.poll() is None and time.monotonic() - t0 < 60:
            time.sleep(0.001)
        time.sleep(rng.uniform(0.0, 1.5))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait(30)
        if out.exists():
            part = read_sweep(out)
            done.append(part.n_done)
            assert (part.status[~part.done] == -1).all()
        if done and done[-1] == spec.n_cells:
            break
    assert done == sorted(done)
    assert any(30 < n < spec.n_cells for n in done), done  # some kills landed mid-computation
    proc = _sweep(spec_path, out, "--workers", "1")
    assert proc.wait(120) == 0, proc.stderr.read().decode()
    assert datasets(out) == datasets(reference)
    assert not list(tmp_path.glob(".*.part"))
    print("kills", kills, "cells done after each run", done)
    assert kills == 5 or done[-1] == spec.n_cells


def _children(pid: int) -> list[int]:
    kids = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        kids += [int(k) for k in text]
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs /proc (Linux)")
def test_pool_workers_end_when_the_sweep_is_killed(tmp_path):
    spec_path = write_spec(tmp_path, POINCARE_SPEC % 200)  # long enough to be killed mid-run
    out = tmp_path / "out.h5"
    proc = _sweep(spec_path, out, "--workers", "2")
    t0 = time.monotonic()
    workers: list[int] = []
    while time.monotonic() - t0 < 90 and proc.poll() is None:
        workers = [k for k in _children(proc.pid)]
        if len(workers) >= 2 and out.exists():
            break
        time.sleep(0.05)
    assert proc.poll() is None and len(workers) >= 2, "the pool did not start"
    os.kill(proc.pid, signal.SIGKILL)  # the parent only: the workers must notice by themselves
    proc.wait(10)
    t_end = time.monotonic() + 10
    while time.monotonic() < t_end and any(_alive(w) for w in workers):
        time.sleep(0.1)
    left = [w for w in workers if _alive(w)]
    for w in left:  # leave nothing behind even when failing
        os.kill(w, signal.SIGKILL)
    assert not left, f"workers {left} outlived their parent"
