"""A careful user's accidents, over every command (issue 14): each bad input ends with exit 2 (bad input)
or 1 (the environment), exactly one line on stderr, no traceback, and no file created or changed.

The table's rows refuse before any computation (limits, paths and files are checked first), so the
whole table runs in a few seconds.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main

DATA = Path(__file__).resolve().parents[1] / "data" / "v0.1"
SMALL = ["--set", "analysis.grid=200", "--set", "analysis.phase_curves=3", "--set", "analysis.map_samples=10"]
SPEC = """\
base:
  analysis: {grid: 200, phase_curves: 3, map_samples: 10}
analysis: poincare
axes:
  - {key: cop.start, linspace: [-0.06, 0.08, 3]}
  - {key: cop.end, values: [0.1, 0.18]}
"""


def _damage(path: Path, how: str) -> None:
    if how == "truncated":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
        return
    with h5py.File(path, "r+") as f:
        if how == "status":
            f["cells/status"][0] = 17
        elif how == "labels":
            f.attrs["labels"] = "[cycle, no_cycle"
        elif how == "version":
            f.attrs["format_version"] = 99
        elif how == "shape":
            del f["results/fixed_point"]
            f["results/fixed_point"] = np.zeros(2)


def _world(tmp: Path) -> dict[str, Path]:
    """The files the rows use: specs, configs, damaged results, a finished sweep, a regular file."""
    w = {}
    (tmp / "spec.yaml").write_text(SPEC)
    (tmp / "big.yaml").write_text("analysis: poincare\naxes:\n" + "".join(
        f"  - {{key: {k}, linspace: [{a}, {b}, 1000]}}\n"
        for k, a, b in (("cop.start", -0.06, 0.0), ("cop.end", 0.1, 0.18), ("control.kvs", 1, 2))))
    (tmp / "long.yaml").write_text("analysis: poincare\naxes:\n  - {key: cop.start, linspace: [-0.06, 0.0, 1000000000]}\n")
    (tmp / "steps.yaml").write_text("analysis: simulate\nsteps: 1000000000\naxes:\n  - {key: cop.start, values: [-0.06]}\n")
    (tmp / "bad.yaml").write_text("control: {law: 3}\n")
    (tmp / "broken.yaml").write_text("control: [law: 1\n")
    (tmp / "file").write_text("a regular file\n")
    (tmp / "notes.txt").write_text("my notes\n")
    for how in ("status", "labels", "version", "truncated", "shape"):
        p = tmp / f"sweep-{how}.h5"
        shutil.copy(DATA / "sweep-v0.1.h5", p)
        _damage(p, how)
    for kind in ("poincare", "simulate"):
        p = tmp / f"{kind}-version.h5"
        shutil.copy(DATA / f"{kind}-v0.1.h5", p)
        _damage(p, "version")
    shutil.copy(DATA / "sweep-v0.1.h5", tmp / "finished-sweep.h5")
    (tmp / "not-hdf5.h5").write_bytes(b"plain bytes, not HDF5" * 10)
    (tmp / "folder.h5").mkdir()
    return w


# (id, arguments, exit code, a fragment of the one line); {t} is the test's folder
ROWS = [
    # configs
    ("config-missing", ["poincare", "{t}/nowhere.yaml"], 2, "nowhere.yaml"),
    ("config-invalid", ["simulate", "{t}/bad.yaml"], 2, "control.law"),
    ("config-yaml", ["poincare", "{t}/broken.yaml"], 2, "broken.yaml"),
    ("config-sweep", ["sweep", "{t}/spec.yaml", "{t}/bad.yaml"], 2, "control.law"),
    # overrides: above the limits, estimated before anything is allocated
    ("set-map-samples", ["poincare", "--set", "analysis.map_samples=1000000000"], 2, "analysis.map_samples 1000000000"),
    ("set-grid", ["poincare", "--set", "analysis.grid=1000000000"], 2, "of memory"),
    ("set-phase-curves", ["poincare", "--set", "analysis.phase_curves=1000000000"], 2, "of memory"),
    ("set-sim-steps", ["simulate", "--set", "sim.steps=1000000000"], 2, "sim.steps 1000000000"),
    ("set-float-count", ["poincare", "--set", "analysis.map_samples=1e9"], 2, "expected an integer"),
    ("steps-option", ["simulate", "--steps", "1000000000"], 2, "--max-memory"),
    ("set-unknown", ["poincare", "--set", "analysis.gird=3"], 2, "did you mean"),
    ("set-sweep", ["sweep", "{t}/spec.yaml", "--set", "cop.end=0.5"], 2, "cop.end"),
    # specs
    ("spec-missing", ["sweep", "{t}/nowhere.yaml"], 2, "nowhere.yaml"),
    ("spec-cells", ["sweep", "{t}/big.yaml"], 2, "1,000,000,000 cells (1000 x 1000 x 1000)"),
    ("spec-linspace", ["sweep", "{t}/long.yaml"], 2, "count 1,000,000,000 is above the limit"),
    ("spec-steps", ["sweep", "{t}/steps.yaml"], 2, "of memory"),
    ("spec-max-cells", ["sweep", "{t}/spec.yaml", "--max-cells", "4"], 2, "6 cells (3 x 2)"),
    ("spec-max-memory", ["sweep", "{t}/spec.yaml", "--max-memory", "1M"], 2, "above the limit of 1 MB"),
    # result files given to plot
    ("plot-status", ["plot", "{t}/sweep-status.h5", "-d", "{t}"], 2, "cells/status[0] = 17"),
    ("plot-labels", ["plot", "{t}/sweep-labels.h5", "-d", "{t}"], 2, "'labels' is not valid JSON"),
    ("plot-version", ["plot", "{t}/sweep-version.h5", "-d", "{t}"], 2, "format version 99, newer than the version 1"),
    ("plot-version-poincare", ["plot", "{t}/poincare-version.h5", "-d", "{t}"], 2, "format version 99"),
    ("plot-version-simulate", ["plot", "{t}/simulate-version.h5", "-d", "{t}"], 2, "format version 99"),
    ("plot-truncated", ["plot", "{t}/sweep-truncated.h5", "-d", "{t}"], 2, "truncated or damaged HDF5 file"),
    ("plot-shape", ["plot", "{t}/sweep-shape.h5", "-d", "{t}"], 2, "has shape (2,), expected 6 cells"),
    ("plot-not-hdf5", ["plot", "{t}/not-hdf5.h5", "-d", "{t}"], 2, "not an HDF5 file"),
    ("plot-missing", ["plot", "{t}/nowhere.h5", "-d", "{t}"], 2, "no such file"),
    # result files given to --resume
    ("resume-truncated", ["sweep", "{t}/spec.yaml", "-o", "{t}/sweep-truncated.h5", "--resume"], 2, "truncated"),
    ("resume-version", ["sweep", "{t}/spec.yaml", "-o", "{t}/sweep-version.h5", "--resume"], 2, "format version 99"),
    ("resume-missing", ["sweep", "{t}/spec.yaml", "-o", "{t}/none.h5", "--resume"], 2, "nothing to resume"),
    ("resume-other", ["sweep", "{t}/spec.yaml", "-o", "{t}/finished-sweep.h5"], 2, "holds a different sweep"),
    # output paths
    ("out-under-file-poincare", ["poincare", *SMALL, "-o", "{t}/file/p.h5"], 2, "file is a file, not a folder"),
    ("out-under-file-simulate", ["simulate", "-o", "{t}/file/s.h5"], 2, "is a file, not a folder"),
    ("out-under-file-sweep", ["sweep", "{t}/spec.yaml", "-o", "{t}/file/w.h5"], 2, "is a file, not a folder"),
    ("out-folder", ["poincare", *SMALL, "-o", "{t}/folder.h5"], 2, "is a folder"),
    ("overwrite-sweep-poincare", ["poincare", *SMALL, "-o", "{t}/finished-sweep.h5"], 2,
     "is a copwalk-sweep file; refusing to overwrite"),
    ("overwrite-sweep-simulate", ["simulate", "-o", "{t}/finished-sweep.h5"], 2, "refusing to overwrite"),
    ("overwrite-notes", ["simulate", "-o", "{t}/notes.txt"], 2, "not a copwalk result"),
    ("overwrite-config", ["config", "-o", "{t}/notes.txt"], 2, "exists with other contents; refusing"),
    ("overwrite-robot", ["robot", "from-urdf", str(Path(__file__).parents[1] / "data" / "paper-biped.urdf"),
                         "-o", "{t}/notes.txt"], 2, "exists with other contents; refusing"),
    ("out-under-file-config", ["config", "-o", "{t}/file/c.yaml"], 2, "is a file, not a folder"),
    ("overwrite-notes-sweep", ["sweep", "{t}/spec.yaml", "-o", "{t}/notes.txt"], 2, "(not HDF5); refusing to overwrite it"),
    # scheduler addresses
    ("scheduler-notaurl", ["sweep", "{t}/spec.yaml", "--scheduler", "notaurl"], 2, "not a scheduler address"),
    ("scheduler-port", ["sweep", "{t}/spec.yaml", "--scheduler", "tcp://localhost:99999"], 2, "SCHEME://HOST:PORT"),
    ("scheduler-scheme", ["sweep", "{t}/spec.yaml", "--scheduler", "http://localhost:8786"], 2, "not a scheduler"),
]


def _snapshot(folder: Path) -> dict[str, str]:
    out = {}
    for p in sorted(folder.rglob("*")):
        out[str(p.relative_to(folder))] = "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    folder = tmp_path_factory.mktemp("adversarial")
    _world(folder)
    return folder


@pytest.mark.parametrize("name, args, code, fragment", ROWS, ids=[r[0] for r in ROWS])
def test_bad_input_is_one_line_and_touches_nothing(world, monkeypatch, name, args, code, fragment):
    monkeypatch.chdir(world)  # default outputs (results/...) would land here, and be seen
    before = _snapshot(world)
    res = CliRunner().invoke(main, [a.format(t=world) for a in args])
    lines = res.stderr.splitlines()
    assert res.exit_code == code, (res.exit_code, res.stderr, res.exception)
    assert "Traceback" not in res.output and "Traceback" not in res.stderr
    assert len(lines) == 1, res.stderr
    assert fragment in lines[0], lines[0]
    assert res.stdout == ""
    assert _snapshot(world) == before  # no file created, changed or removed (no partial figure, no .part)


def test_the_table_covers_every_command_and_category():
    commands = {r[1][0] for r in ROWS}
    assert {"poincare", "simulate", "sweep", "plot", "config", "robot"} <= commands
    prefixes = {r[0].split("-")[0] for r in ROWS}
    assert {"config", "set", "spec", "plot", "resume", "out", "overwrite", "scheduler"} <= prefixes


def test_labels_and_codes_of_a_good_file_still_read(world):
    """The validation refuses damage, not the old files: the v0.1 sweep reads as before."""
    from copwalk.storage import read_result

    result = read_result(world / "finished-sweep.h5")
    assert result.n_cells == 6 and json.loads(json.dumps(list(result.labels)))[0] == "cycle"
