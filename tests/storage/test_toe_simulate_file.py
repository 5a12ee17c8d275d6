"""A toe-roll run's simulate file: its content is the contact-mode simulator's own result (the series are
its accepted points, q_f = 0 where the foot is flat, the CoP at the toe where it pivots, from the foot's
balance), the per-step rotation as the simulator reported it, the netCDF labels, and a failed write
leaves nothing (no half-written file, an existing file unchanged)."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.storage import read_result
from tests.toe_fixture import toe_problem, toe_runs, write_toe_file


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    path = write_toe_file(tmp_path_factory.mktemp("toe") / "toe.h5")
    return path, read_result(path)


def test_the_run_rotates_and_completes():
    raw, sim, _ = toe_runs()
    assert raw["outcome"] == "completed" and sim.steps_completed == 2
    assert sim.start_mode == ("at_s_r", "at_s_r")


def test_recording_does_not_change_the_run():
    _, recorded, plain = toe_runs()
    assert not plain.series
    for name in ("sdot_end", "rotation_s", "rotation_t", "qf_impact", "v_toe_z", "v_toe_x", "t_impact"):
        np.testing.assert_array_equal(getattr(recorded, name), getattr(plain, name))
    assert recorded.rhs_evaluations == plain.rhs_evaluations


def test_per_step_fields_are_the_simulators(stored):
    raw, _, _ = toe_runs()
    _, back = stored
    assert type(back).__name__ == "ToeSimulation" and back.outcome == raw["outcome"]
    np.testing.assert_array_equal(back.rotation_s, raw["rotation_s"])
    np.testing.assert_array_equal(back.rotation_t, raw["rotation_t"])
    assert back.start_mode == tuple(raw["start_mode"])
    np.testing.assert_array_equal(back.sdot_end, raw["sdot_end"])
    np.testing.assert_array_equal(back.qf_impact, raw["qf_impact"])
    np.testing.assert_array_equal(back.v_toe_x, [v[0] for v in raw["v_toe"]])
    np.testing.assert_array_equal(back.v_toe_z, [v[1] for v in raw["v_toe"]])
    np.testing.assert_array_equal(back.t_impact, raw["t_impact"])
    assert back.s_r == 0.65 and back.config_yaml == toe_runs()[1].config_yaml


def test_series_are_the_integrators_points(stored):
    raw, _, _ = toe_runs()
    series = stored[1].series
    states = np.concatenate([y.T[:, :10] for _, _, _, y in raw["segments"]])
    times = np.concatenate([t for _, _, t, _ in raw["segments"]])
    np.testing.assert_array_equal(series["t"], times)
    np.testing.assert_array_equal(np.hstack([series["q"], series["dq"]]), states)
    steps = np.concatenate([np.full(len(t), k) for _, k, t, _ in raw["segments"]])
    np.testing.assert_array_equal(series["step"], steps)
    # the row before each landing is the state the impact took
    for k, x in enumerate(raw["x_impact"], start=1):
        last = np.flatnonzero(series["step"] == k)[-1]
        assert series["qf"][last] == x[tl.X_QF] and series["s"][last] == x[cl.X_S]


def test_foot_angle_and_cop_by_contact(stored):
    series = stored[1].series
    l_max = float(toe_problem().config.robot.foot.toe)
    flat, pivot = series["contact"] == 0, series["contact"] == 1
    assert flat.any() and pivot.any()
    assert np.all(series["qf"][flat] == 0.0) and np.all(series["dqf"][flat] == 0.0)
    np.testing.assert_allclose(series["cop"][pivot], l_max, rtol=0, atol=1e-12)  # the foot's balance, not a default
    assert np.all(series["cop"][flat] <= l_max + 1e-6)
    assert series["qf"][pivot].max() == pytest.approx(np.radians(2.0), abs=1e-6)  # q_f^d(1) at the landing
    # pivoting starts at the reported rotation_s, in each step
    for k, s_rot in enumerate(stored[1].rotation_s, start=1):
        rows = np.flatnonzero((series["step"] == k) & pivot)
        assert series["s"][rows[0]] == s_rot and np.all(series["s"][rows] >= s_rot)
        assert np.all(series["mode"][rows] == 2)


def test_the_file_is_labelled_for_xarray(stored):
    from copwalk.storage.labels import open_result

    tree = open_result(stored[0])
    series = tree["series"].to_dataset()
    assert series["contact"].attrs["flag_meanings"] == "flat pivot"
    assert series["mode"].attrs["flag_meanings"] == "flat late pivot"
    assert series["qf"].dims == ("sample",) and series["qf"].attrs["units"] == "rad"
    assert tree["steps"].to_dataset()["rotation_start"].attrs["flag_meanings"] == "none early at_s_r late given"
    np.testing.assert_array_equal(tree["steps"]["rotation_s"].values, stored[1].rotation_s)


def test_a_failed_write_leaves_no_file(tmp_path, monkeypatch):
    from copwalk.storage import toe_simulate

    def fail(f):
        raise RuntimeError("interrupted while labelling")

    path = tmp_path / "toe.h5"
    monkeypatch.setattr(toe_simulate, "_label", fail)
    with pytest.raises(RuntimeError):
        write_toe_file(path)
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary
    monkeypatch.undo()
    write_toe_file(path)
    before = path.read_bytes()
    monkeypatch.setattr(toe_simulate, "_label", fail)
    with pytest.raises(RuntimeError):
        write_toe_file(path)
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["toe.h5"]


def test_an_unrecorded_run_is_refused(tmp_path):
    from copwalk.storage.toe_simulate import write_toe_simulation

    with pytest.raises(ValueError, match="no time series"):
        write_toe_simulation(tmp_path / "x.h5", toe_runs()[2], "0" * 64)
    assert not (tmp_path / "x.h5").exists()
