"""The cell-type registry: the labels are 0.1's, derived from Outcome; a new cell type is one
registration (its fields, outcomes, options and run function) and every layer follows."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import ConfigError
from copwalk.outcomes import NOT_RUN, NoCycleError, Outcome
from copwalk.storage.sweep import SweepWriter, read_sweep
from copwalk.sweep import CELLS, LABELS, CellType, Field, Option, run_sweep, spec_from_dict
from tests.helpers import FAST, same_result

FAILURES = ("fell_back", "took_off", "cop_outside", "singular", "scuff", "max_time", "guard_missed", "not_finite")
V01_LABELS = {  # status code i of a cell of 0.1's files means this label
    "poincare": ("cycle", "no_cycle", "no_step", "invalid", "error"),
    "simulate": ("completed", *FAILURES, "no_cycle", "invalid", "error"),
    "basin": ("converged", "walking", *FAILURES, "no_cycle", "invalid", "error"),
}


def test_labels_are_those_of_0_1_in_order():
    assert tuple(CELLS)[:3] == ("poincare", "simulate", "basin")  # then mfpt and push (issue 12)
    for name, labels in V01_LABELS.items():
        assert LABELS[name][: len(labels)] == labels  # later outcomes only after them
        assert CELLS[name].labels[: len(labels)] == labels


def test_labels_are_the_outcomes_of_each_cell_type_then_not_run():
    for cell in CELLS.values():
        assert cell.labels == tuple(o.label for o in (*cell.outcomes, *NOT_RUN, *cell.later))
        for code, label in enumerate(cell.labels):
            assert cell.code(Outcome.from_label(label)) == code
    with pytest.raises(ValueError, match="returned the label 'cycle', which is not one of completed"):
        CELLS["simulate"].code(Outcome.CYCLE)


def _toy_run(cfg, task):
    """A cell type of the test: no_cycle when the CoP starts ahead of the ankle; fell_back when it
    ends before 0.15 m; else completed, with x = gain * cop.end and a per-step ramp."""
    if cfg.cop.start > 0.0:
        raise NoCycleError("toy")
    if cfg.cop.end > 0.195:
        return Outcome.CYCLE, {}  # not one of the toy's outcomes: an error cell
    outcome = Outcome.COMPLETED if cfg.cop.end > 0.15 else Outcome.FELL_BACK
    return outcome, {"x": task.option("gain") * cfg.cop.end, "ramp": np.arange(task.width, dtype=float)}


def _parse_gain(v) -> float:
    if not isinstance(v, (int, float)) or v <= 0:
        raise ValueError(f"expected a number > 0, got {v!r}")
    return float(v)


TOY = CellType(
    "toy",
    (Field("x", "f8", "m", "gain x cop.end"), Field("ramp", "f8", "", "0, 1, ...", per_step=True),
     Field("n", "i8", "", "never set: stays at its fill")),
    (Outcome.COMPLETED, Outcome.FELL_BACK, Outcome.NO_CYCLE), _toy_run,
    options=(Option("gain", 1.0, _parse_gain),),
    width=lambda spec: 3,
)


@pytest.fixture
def toy(monkeypatch):
    monkeypatch.setitem(CELLS, "toy", TOY)
    return TOY


def test_a_new_cell_type_is_one_registration(toy, tmp_path):
    spec = spec_from_dict({"base": FAST, "analysis": "toy", "gain": 2, "axes": [
        {"key": "cop.start", "values": [-0.06, 0.05]}, {"key": "cop.end", "values": [0.1, 0.18, 0.199]}]})
    assert spec.labels == ("completed", "fell_back", "no_cycle", "invalid", "error")
    assert spec.option("gain") == 2.0 and "gain: 2.0" in spec.to_yaml()
    r = run_sweep(spec, chunk_size=2).result
    assert list(r.label_array()) == ["fell_back", "completed", "error", "no_cycle", "no_cycle", "no_cycle"]
    assert "returned the label 'cycle', which is not one of completed, fell_back" in r.message[2]
    np.testing.assert_array_equal(r["x"][:2], [0.2, 0.36])
    assert np.isnan(r["x"][2:]).all() and (r["n"] == -1).all()
    np.testing.assert_array_equal(r["ramp"][:2], [[0, 1, 2], [0, 1, 2]])
    with SweepWriter(tmp_path / "toy.h5", spec) as w:  # the file layer follows the registry too
        run_sweep(spec, w)
    back = read_sweep(tmp_path / "toy.h5")
    same_result(r, back)
    assert back.labels == spec.labels and back.spec.spec_hash == spec.spec_hash


def test_options_are_the_cell_types_own(toy):
    with pytest.raises(ConfigError, match=r"^s.yaml: gain: only for the toy analysis$"):
        spec_from_dict({"analysis": "poincare", "gain": 2}, "s.yaml")
    with pytest.raises(ConfigError, match=r"^s.yaml: steps: only for the simulate and basin analyses$"):
        spec_from_dict({"analysis": "toy", "steps": 2}, "s.yaml")
    with pytest.raises(ConfigError, match=r"^s.yaml: gain: expected a number > 0, got -1$"):
        spec_from_dict({"analysis": "toy", "gain": -1}, "s.yaml")
    with pytest.raises(ConfigError, match=r"unknown analysis 'toys' \(did you mean 'toy'\? expected one of "
                                          r"poincare, simulate, basin, mfpt, push, optimize, toy\)"):
        spec_from_dict({"analysis": "toys"}, "s.yaml")
    assert spec_from_dict({"analysis": "toy"}).option("gain") == 1.0  # the default


def test_options_keep_the_0_1_spec_hash():
    """The options enter the canonical YAML as in 0.1 (steps: null for simulate and basin)."""
    sim = spec_from_dict({"analysis": "simulate"})
    assert sim.options == (("steps", None),) and "steps: null" in sim.to_yaml()
    basin = spec_from_dict({"analysis": "basin", "steps": 3})
    assert basin.options == (("steps", 3), ("converged_tol", 0.01))
    assert "steps" not in spec_from_dict({"analysis": "poincare"}).to_dict()
