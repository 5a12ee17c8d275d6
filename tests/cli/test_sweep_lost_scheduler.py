"""`copwalk sweep --scheduler`: a Dask scheduler lost mid-sweep is one stderr line (which scheduler, what
is saved, the command that continues), exit 1; that command then completes the file a serial run writes.

The sweep runs in a subprocess, so that everything it prints (distributed's logging handlers write to
the real stderr) is seen; the cluster runs in this process, its scheduler closed by a plugin's signal
once a few cells have been computed."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import threading

import pytest
from click.testing import CliRunner

from copwalk.cli import main
from copwalk.storage.sweep import SweepWriter, read_sweep
from copwalk.sweep import load_spec, run_sweep, warm
from tests.helpers import CLI, POINCARE_SPEC, datasets, write_spec

CLOSE_AFTER = 4  # computed chunks (of one cell) before the scheduler is closed, of 16


@pytest.fixture
def restored_environ():
    """The cluster's worker runs in this process and its initialiser sets NUMBA_NUM_THREADS & co."""
    before = dict(os.environ)
    yield
    os.environ.clear()
    os.environ.update(before)


def test_a_lost_scheduler_is_one_line_and_its_resume_gives_the_serial_file(tmp_path, restored_environ):
    import dask
    from distributed import LocalCluster
    from distributed.diagnostics.plugin import SchedulerPlugin

    spec_path = write_spec(tmp_path, POINCARE_SPEC % 8)  # 24 cells: 16 computed, 8 invalid
    spec = load_spec(spec_path)
    warm(spec)
    out = tmp_path / "lost.h5"
    computed = threading.Event()

    class Computed(SchedulerPlugin):
        def __init__(self):
            self.n = 0

        def transition(self, key, start, finish, *args, **kwargs):
            if finish == "memory" and str(key).startswith("compute_chunk"):
                self.n += 1
                if self.n == CLOSE_AFTER:
                    computed.set()

    # the worker, left without its scheduler, would try to reach it for 30 s when the cluster closes
    quick = dask.config.set({"distributed.comm.timeouts.connect": "1s"})
    with quick, LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                             dashboard_address=None, scheduler_kwargs={"plugins": [Computed()]}) as cluster:
        address = cluster.scheduler_address
        proc = subprocess.Popen([*CLI, "sweep", str(spec_path), "-o", str(out), "--scheduler", address,
                                 "--chunk", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert computed.wait(60), "the sweep never computed its first cells"
            cluster.sync(cluster.scheduler.close)  # the scheduler goes; the worker is left to the cluster
            stdout, stderr = proc.communicate(timeout=60)
        finally:
            proc.kill()
            proc.wait()
    assert proc.returncode == 1, stderr
    assert stdout == ""
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr  # distributed's tracebacks and log lines included
    line = lines[0]
    done = read_sweep(out).done
    n_done = int(done.sum())
    assert 8 < n_done < spec.n_cells  # really mid-sweep: computed cells saved, some missing
    # the futures cancelled by the client, or a call on the closed connection, whichever comes first
    assert re.match(rf"Error: lost the Dask scheduler {re.escape(address)} mid-sweep "
                    r"\((scheduler-connection-lost|connection closed)\); ", line), line
    assert f"; {n_done} of {spec.n_cells} cells are saved in {out}; " in line
    command = line.split("; continue with: ", 1)[1].split(" (on this machine", 1)[0]
    assert command == f"copwalk sweep {shlex.quote(str(spec_path))} -o {shlex.quote(str(out))} --resume"

    argv = shlex.split(command)
    res = CliRunner().invoke(main, [*argv[1:], "--workers", "1"])
    assert res.exit_code == 0, res.output
    assert f"({n_done} already done)" in res.stdout
    serial = tmp_path / "serial.h5"
    with SweepWriter(serial, spec) as w:
        run_sweep(spec, w)
    assert datasets(out) == datasets(serial)


def test_the_lost_line_gives_the_sweep_own_arguments(tmp_path):
    """CONFIG, --set and the limits are repeated (another base config would be another spec's file);
    without a file there is nothing to --resume."""
    from copwalk.cli.pool import ClusterLost
    from copwalk.cli.sweep import _lost_line, _same_sweep

    out = tmp_path / "my out.h5"
    again = _same_sweep(tmp_path / "s.yaml", tmp_path / "c.yaml", ("cop.end=0.1", "control.law=2"), out,
                        5000, 2 * 10**9)
    lost = ClusterLost("tcp://10.0.0.5:8786", "connection closed")
    line = _lost_line(lost, 0, 24, out, again)
    assert "lost the Dask scheduler tcp://10.0.0.5:8786 mid-sweep (connection closed); nothing is saved yet" in line
    command = line.split("; start again with: ", 1)[1].split(" (on this machine", 1)[0]
    assert shlex.split(command) == ["copwalk", "sweep", str(tmp_path / "s.yaml"), str(tmp_path / "c.yaml"),
                                    "--set", "cop.end=0.1", "--set", "control.law=2", "-o", str(out),
                                    "--max-cells", "5000", "--max-memory", "2000000000"]
    out.write_bytes(b"")
    line = _lost_line(lost, 7, 24, out, again)
    assert f"; 7 of 24 cells are saved in {out}; continue with: " in line
    assert shlex.split(line.split("; continue with: ", 1)[1].split(" (on this machine", 1)[0])[-1] == "--resume"
