"""Result files written by copwalk 0.1 still read (tests/data/v0.1: one file of every kind)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from copwalk.analysis.poincare import PoincareResult
from copwalk.analysis.simulate import Simulation
from copwalk.outcomes import Outcome
from copwalk.storage import read_result, result_kind
from copwalk.storage.stability import read_floquet
from copwalk.storage.sweep import SweepWriter
from copwalk.sweep import LABELS, SweepResult

DATA = Path(__file__).resolve().parent.parent / "data" / "v0.1"
KINDS = {"poincare-v0.1.h5": PoincareResult, "poincare-full-v0.1.h5": PoincareResult,
         "simulate-v0.1.h5": Simulation, "sweep-v0.1.h5": SweepResult, "sweep-basin-v0.1.h5": SweepResult}


def test_every_fixture_is_listed():
    assert sorted(p.name for p in DATA.glob("*.h5")) == sorted(KINDS)


@pytest.mark.parametrize("name", sorted(KINDS))
def test_each_file_reads_as_its_result(name):
    result = read_result(DATA / name)
    assert type(result) is KINDS[name]
    assert result_kind(DATA / name) == name.split("-")[0]
    assert "robot:" in result.config_yaml or "robot:" in getattr(result, "spec_yaml", "")


@pytest.mark.parametrize("name", ["poincare-v0.1.h5", "poincare-full-v0.1.h5"])
def test_poincare_values(name):
    r = read_result(DATA / name)
    assert (r.law, r.outcome, r.status, r.target) == (1, Outcome.CYCLE, "cycle", "none")
    assert r.fixed_point == 3.720669936625475 and r.slope == 0.6852394588300775
    assert r.basin_max == 6.744428367438329
    assert r.phase_curves.shape == (2, 150, 7) and r.cycle.shape == (150, 7) and r.map_x.shape == (5,)
    assert r.region.shape == (101, 121) and r.region.dtype == bool and r.region.any()


def test_poincare_without_floquet_group():
    assert read_floquet(DATA / "poincare-v0.1.h5") is None
    assert read_result(DATA / "poincare-v0.1.h5").floquet.size == 0


def test_the_floquet_group():
    fl = read_floquet(DATA / "poincare-full-v0.1.h5")
    assert fl.converged is True and fl.outcome == Outcome.COMPLETED and fl.newton_iterations == 1
    assert fl.law == 1 and fl.multipliers.shape == (10,) and fl.jacobian.shape == (10, 10)
    assert fl.multipliers[0] == pytest.approx(0.6852370433812892, abs=1e-15)
    assert fl.dominant.real == pytest.approx(fl.reduced_slope, rel=1e-5)
    np.testing.assert_array_equal(read_result(DATA / "poincare-full-v0.1.h5").floquet, fl.multipliers)
    # 0.1 computed DP by central differences and estimated no per-multiplier error
    assert fl.method == "fd" and fl.multiplier_error.shape == (10,) and np.all(np.isnan(fl.multiplier_error))
    assert read_result(DATA / "poincare-full-v0.1.h5").sensitivity is None


def test_simulate_values():
    s = read_result(DATA / "simulate-v0.1.h5")
    assert s.outcome == Outcome.COMPLETED and (s.steps_completed, s.steps_requested, s.law) == (2, 2, 1)
    np.testing.assert_allclose(s.sdot_end, [5.35178458, 4.89731617], rtol=1e-8)
    assert s.sdot0 == 3.006601968990283 and s.cycle_sdot_end == 3.720669936625475
    assert s.t.shape == (1137,) and s.q.shape == (1137, 5)
    np.testing.assert_array_equal(s.steps.number, [1, 2])


def test_sweep_values():
    r = read_result(DATA / "sweep-v0.1.h5")
    assert r.analysis == "poincare" and r.labels == LABELS["poincare"] and r.complete
    assert r.counts() == {"cycle": 4, "invalid": 2}
    assert r.axes[1].values == (0.18, 0.19, 0.21)
    assert r.grid("fixed_point")[0, 0] == pytest.approx(3.72066994, abs=1e-8)
    assert "beyond the toe" in r.message[2]


def test_basin_sweep_values():
    r = read_result(DATA / "sweep-basin-v0.1.h5")
    # 0.1's labels, which today's begin with (the contact-limit outcomes come after invalid and error)
    assert r.analysis == "basin" and LABELS["basin"][: len(r.labels)] == r.labels
    assert list(r.label_array()) == ["converged", "walking"]
    np.testing.assert_array_equal(r["steps_to_converge"], [1, -1])
    assert r.spec.options == (("steps", 3), ("converged_tol", 0.01))


@pytest.mark.parametrize("name", ["sweep-v0.1.h5", "sweep-basin-v0.1.h5"])
def test_a_0_1_sweep_file_is_recognised_for_resuming(name, tmp_path):
    """Its stored spec hashes as it did in 0.1, so rerunning the spec finds every cell done."""
    r = read_result(DATA / name)
    assert r.spec.spec_hash == r.spec_hash
    shutil.copy(DATA / name, tmp_path / name)
    writer = SweepWriter(tmp_path / name, r.spec)
    assert not writer.fresh and writer.pending().size == 0


def test_resuming_a_0_1_basin_sweep_adds_the_later_fields_unfilled(tmp_path):
    """The joint fields added after 0.1 (Field.since) are created on resume at their fill value: the
    cells 0.1 computed keep their values, and none is given a joint range it never recorded."""
    r = read_result(DATA / "sweep-basin-v0.1.h5")
    shutil.copy(DATA / "sweep-basin-v0.1.h5", tmp_path / "b.h5")
    with SweepWriter(tmp_path / "b.h5", r.spec) as writer:
        writer.begin()
    back = read_result(tmp_path / "b.h5")
    later = [f.name for f in r.spec.fields if f.since]
    assert later and set(later) <= {f.name for f in back.fields}
    for name in later:
        assert np.isnan(back[name]).all()
    np.testing.assert_array_equal(back["steps_to_converge"], r["steps_to_converge"])
