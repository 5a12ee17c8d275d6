"""`copwalk simulate` with path.toe_roll writes its result file (a rerun replaces it, --no-save writes
nothing and prints what it printed before) and `copwalk plot` reopens it."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main
from tests.toe_fixture import CLI_SETS, toe_runs


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


def test_simulate_writes_and_plot_reopens(runner, tmp_path):
    out = tmp_path / "toe.h5"
    args = ["simulate", "configs/toe-roll.yaml", *CLI_SETS, "-o", str(out)]
    r = runner.invoke(main, [*args, "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["output"] == str(out) and out.exists()
    _, sim, _ = toe_runs()
    assert data["rotation_s"] == list(sim.rotation_s) and data["rotation_start"] == ["at_s_r", "at_s_r"]
    from copwalk.storage import read_result

    back = read_result(out)
    np.testing.assert_array_equal(back.series["t"], sim.series["t"])
    np.testing.assert_array_equal(back.series["cop"], sim.series["cop"])
    r = runner.invoke(main, args)  # a rerun of the same config replaces its own file
    assert r.exit_code == 0, r.output
    assert f"written          {out}" in r.stdout and "time series recorded" in r.stdout
    r = runner.invoke(main, ["plot", str(out), "-d", str(tmp_path / "fig")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "fig" / "toe-toe-stick.png").exists()


def test_no_save_writes_nothing_and_prints_as_before(runner, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    import shutil
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    shutil.copy(root / "configs" / "toe-roll.yaml", tmp_path / "toe-roll.yaml")
    r = runner.invoke(main, ["simulate", "toe-roll.yaml", *CLI_SETS, "--no-save"])
    assert r.exit_code == 0, r.output
    assert "no time series" in r.stdout and "written" not in r.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["toe-roll.yaml"]
    r = runner.invoke(main, ["simulate", "toe-roll.yaml", *CLI_SETS, "--no-save", "--json"])
    assert json.loads(r.stdout)["output"] is None
    assert json.loads(r.stdout) == {**toe_runs()[2].summary(), "output": None}


def test_another_kinds_file_is_not_replaced(runner, tmp_path):
    out = tmp_path / "p.h5"
    r = runner.invoke(main, ["poincare", "--set", "analysis.grid=100", "--set", "analysis.phase_curves=2",
                             "--set", "analysis.map_samples=5", "-o", str(out)])
    assert r.exit_code == 0, r.output
    before = out.read_bytes()
    r = runner.invoke(main, ["simulate", "configs/toe-roll.yaml", *CLI_SETS, "-o", str(out)])
    assert r.exit_code == 2 and "refusing to overwrite" in r.output
    assert out.read_bytes() == before
