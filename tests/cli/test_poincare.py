"""`copwalk poincare`: text and JSON output, the HDF5 round trip and bad input."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from copwalk.cli import main
from copwalk.analysis.poincare import analyse
from copwalk.config import load_config
from copwalk.storage import ResultFileError, read_result

SMALL = ["--set", "analysis.grid=200", "--set", "analysis.phase_curves=3", "--set", "analysis.map_samples=10"]


@pytest.fixture
def runner():
    return CliRunner()


def test_json_summary_has_the_documented_fields(runner, tmp_path):
    out = tmp_path / "p.h5"
    res = runner.invoke(main, ["poincare", *SMALL, "-o", str(out), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    for key in ("law", "fixed_point", "slope", "basin_min", "basin_max", "step_duration", "step_length",
                "mean_speed", "status"):
        assert key in data
    assert data["law"] == 1 and data["status"] == "cycle"
    assert data["output"] == str(out)
    ref = analyse(load_config(overrides={"analysis.grid": 200, "analysis.phase_curves": 3,
                                         "analysis.map_samples": 10}))
    assert data["fixed_point"] == pytest.approx(ref.fixed_point, rel=1e-12)


def test_law2_json_has_kvs(runner, tmp_path):
    res = runner.invoke(main, ["poincare", *SMALL, "--set", "control.law=2", "--set", "control.kvs=2",
                               "--no-save", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["law"] == 2 and data["kvs"] == 2.0 and data["output"] is None


def test_hdf5_round_trip(runner, tmp_path):
    out = tmp_path / "p.h5"
    res = runner.invoke(main, ["poincare", *SMALL, "--set", "control.law=2", "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "sdot_c(1)" in res.output and str(out) in res.output
    back = read_result(out)
    fresh = analyse(load_config(overrides={"control.law": 2, "analysis.grid": 200, "analysis.phase_curves": 3,
                                           "analysis.map_samples": 10}))
    assert back.fixed_point == fresh.fixed_point and back.law == 2 and back.target == "cyclic"
    np.testing.assert_array_equal(back.phase_curves, fresh.phase_curves)
    np.testing.assert_array_equal(back.map_y, fresh.map_y)
    np.testing.assert_array_equal(back.region, fresh.region)
    with h5py.File(out) as f:
        assert f.attrs["format"] == "copwalk-poincare"
        assert "law: 2" in f.attrs["config"]
        assert f["return_map/sdot_k"].attrs["units"] == "1/s"
    assert load_config(overrides={"control.law": 2}).control.law == 2
    assert not list(tmp_path.glob(".*part"))  # no temporary left behind


def test_missing_dataset_is_named(runner, tmp_path):
    out = tmp_path / "p.h5"
    runner.invoke(main, ["poincare", *SMALL, "-o", str(out)])
    with h5py.File(out, "a") as f:
        del f["return_map/sdot_k1"]
    with pytest.raises(ResultFileError, match="return_map/sdot_k1"):
        read_result(out)


@pytest.mark.parametrize("args, needle", [
    (["--set", "control.kvz=2"], "control.kvz: unknown key (did you mean 'kvs'?)"),
    (["--set", "cop.end=0.3"], "cop.end"),
    (["--set", "robot.thigh.mass=-1"], "robot.thigh.mass"),
    (["--set", "path.alpha=142"], "path: the swing foot touches the ground"),
])
def test_bad_input_exits_2_with_one_line(runner, tmp_path, args, needle):
    res = runner.invoke(main, ["poincare", *args, "-o", str(tmp_path / "x.h5")])
    assert res.exit_code == 2
    assert needle in res.stderr
    assert "Traceback" not in res.output
    assert len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.h5").exists()


def test_yaml_typo_names_the_file_and_key(runner, tmp_path):
    cfg = tmp_path / "mine.yaml"
    cfg.write_text("control:\n  lwa: 2\n")
    res = runner.invoke(main, ["poincare", str(cfg), "--no-save"])
    assert res.exit_code == 2
    assert "mine.yaml" in res.stderr and "control.lwa" in res.stderr


def test_no_cycle_is_reported_not_raised(runner):
    res = runner.invoke(main, ["poincare", *SMALL, "--set", "cop.start=0.19", "--set", "cop.end=0.2",
                               "--no-save", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["status"] in ("no_cycle", "no_step") and data["fixed_point"] is None


def test_law2_cyclic_target_without_cycle_is_a_clean_error(runner):
    res = runner.invoke(main, ["poincare", "--set", "control.law=2", "--set", "cop.start=0.19",
                               "--set", "cop.end=0.2", "--no-save"])
    assert res.exit_code == 2
    assert "law 1 has no cycle" in res.stderr
    assert "Traceback" not in res.output


def test_unwritable_output_is_a_one_line_error(runner, tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    res = runner.invoke(main, ["poincare", *SMALL, "-o", str(blocker / "p.h5")])
    assert res.exit_code == 2  # a bad -o (bad input), refused before the analysis
    assert "is a file, not a folder" in res.stderr and "Traceback" not in res.output
    assert len(res.stderr.strip().splitlines()) == 1


def test_full_order_stores_method_error_and_gsn(runner, tmp_path):
    """--full-order: the exact monodromy by default, `--method fd` on request; both stored with the
    per-multiplier accuracy estimate, and the gait sensitivity norm in JSON and in /gsn."""
    from copwalk.storage.stability import read_floquet, read_gsn

    out = {}
    for method in ("monodromy", "fd"):
        path = tmp_path / f"{method}.h5"
        res = runner.invoke(main, ["poincare", *SMALL, "--full-order", "--method", method, "--json", "-o", str(path)])
        assert res.exit_code == 0, res.output
        data = json.loads(res.stdout)
        assert data["floquet_method"] == method
        fl = read_floquet(path)
        assert fl.method == method and len(fl.multiplier_error) == 10 and np.all(np.isfinite(fl.multiplier_error))
        out[method] = (data, fl)
    data, fl = out["monodromy"]
    assert data["floquet_dominant"] == pytest.approx(data["slope"], rel=1e-8)
    assert fl.multiplier_error[0] < 1e-6
    # fd is a different computation: close, not equal
    assert out["fd"][1].dominant.real != fl.dominant.real
    assert out["fd"][1].dominant.real == pytest.approx(fl.dominant.real, rel=1e-3)
    assert set(data["gsn"]) == {"ground", "push_x", "push_z", "ankle_torque"}
    gsn = read_gsn(tmp_path / "monodromy.h5")
    assert gsn.norm[0] == pytest.approx(data["gsn"]["ground"], rel=1e-12) and gsn.norm[0] > 0
    np.testing.assert_allclose(np.sqrt(np.sum(gsn.pair ** 2, axis=0)), gsn.norm, rtol=1e-12)


def test_sensitivity_in_summary_json_file_and_figure(runner, tmp_path):
    from copwalk.analysis.sensitivity import sensitivities
    from copwalk.storage.poincare import read_poincare

    path = tmp_path / "s.h5"
    args = ["poincare", *SMALL, "--sensitivity", "path.alpha", "--sensitivity", "cop.end", "-o", str(path)]
    res = runner.invoke(main, [*args, "--json"])
    assert res.exit_code == 0, res.output
    sens = json.loads(res.stdout)["sensitivities"]
    assert list(sens) == ["path.alpha", "cop.end"]
    ref = sensitivities(load_config(overrides={"analysis.grid": 200, "analysis.phase_curves": 3,
                                               "analysis.map_samples": 10}), ["cop.end"])
    assert sens["cop.end"]["fixed_point"] == pytest.approx(ref.derivatives["cop.end"]["fixed_point"], rel=1e-12)
    back = read_poincare(path).sensitivity
    assert back.derivatives["path.alpha"]["slope"] == pytest.approx(sens["path.alpha"]["slope"], rel=1e-12)
    assert back.key_values["path.alpha"] == pytest.approx(1.98)
    text = runner.invoke(main, [*args, "--no-save"])
    assert text.exit_code == 0 and "sensitivity" in text.output and "cop.end" in text.output
    figs = tmp_path / "figs"
    res = runner.invoke(main, ["plot", str(path), "--kind", "sensitivity", "-d", str(figs)])
    assert res.exit_code == 0, res.output
    assert (figs / "s-sensitivity.png").stat().st_size > 0


@pytest.mark.parametrize("key, needle", [("path.alpah", "path.alpha"), ("control.law", "control.law")])
def test_bad_sensitivity_key_is_one_line(runner, key, needle):
    res = runner.invoke(main, ["poincare", *SMALL, "--no-save", "--sensitivity", key])
    assert res.exit_code == 2
    assert "Traceback" not in res.output and needle in res.output
    assert len(res.output.strip().splitlines()) == 1
