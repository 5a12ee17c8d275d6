"""Running a sweep: cells labelled and assembled by index, chunk size and sink make no difference, a
cell that raises is recorded, basin labels."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import config_hash
from copwalk.storage import read_result
from copwalk.storage.sweep import SweepWriter, read_sweep
from copwalk.sweep import LABELS, SweepError, SweepResult, auto_chunk, run_sweep, spec_from_dict, warm
from tests.helpers import FAST, same_result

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


def test_a_sweep_over_the_restart_rule_and_the_torque_limit_runs():
    spec = spec_from_dict({"base": FAST, "analysis": "simulate", "steps": 2, "axes": [
        {"key": "sim.restart", "values": ["projection", "paper"]},
        {"key": "actuators.torque_limit", "values": [None, 40.0]}]})
    warm(spec)
    r = run_sweep(spec).result
    assert spec.shape == (2, 2)
    cfgs = [spec.cell_config(i) for i in range(4)]
    assert [(c.sim.restart, c.actuators.torque_limit) for c in cfgs] == [
        ("projection", None), ("projection", 40.0), ("paper", None), ("paper", 40.0)]
    # without a limit the paper's walk completes under either restart rule; 40 N m cannot hold the CoP
    assert r.label_array().reshape(2, 2).tolist() == [["completed", "cop_outside"], ["completed", "cop_outside"]]
