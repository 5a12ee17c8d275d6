"""Sweep specs: axes expanded in C order or zipped, the spec hash, base paths, one-line errors."""

from __future__ import annotations

import pytest

from copwalk.config import ConfigError, load_config, with_overrides
from copwalk.sweep import load_spec, spec_from_dict
from tests.helpers import FAST, write_spec

def test_axes_expand_in_c_order_and_zip(tmp_path):
    spec = spec_from_dict({"base": FAST, "analysis": "poincare", "axes": [
        {"key": "cop.start", "linspace": [-0.06, 0.0, 3]},
        {"key": "control.kvs", "logspace": [0.5, 50, 3]},
        {"key": ["plant_error.shank.mass", "plant_error.shank.inertia"], "values": [0.1, [0.2, 0.3]]},
    ]})
    assert spec.shape == (3, 3, 2) and spec.n_cells == 18
    assert spec.axes[0].values == (-0.06, -0.03, 0.0)
    assert spec.axes[1].values == pytest.approx((0.5, 5.0, 50.0), rel=1e-12)
    assert spec.coords(1) == (0, 0, 1) and spec.coords(17) == (2, 2, 1)  # last axis fastest
    assert spec.overrides(1) == {"cop.start": -0.06, "control.kvs": 0.5, "plant_error.shank.mass": 0.2,
                                 "plant_error.shank.inertia": 0.3}
    assert spec.overrides(0)["plant_error.shank.inertia"] == 0.1  # one value for all the keys
    cfg = spec.cell_config(1)
    assert cfg == with_overrides(load_config(overrides={f"analysis.{k}": v for k, v in FAST["analysis"].items()}),
                                 spec.overrides(1))
    zipped = spec_from_dict({"analysis": "poincare", "combine": "zip", "axes": [
        {"key": "cop.start", "values": [-0.06, 0.0]}, {"key": "cop.end", "values": [0.18, 0.1]}]})
    assert zipped.shape == (2,) and zipped.overrides(1) == {"cop.start": 0.0, "cop.end": 0.1}
    ints = spec_from_dict({"analysis": "simulate", "axes": [{"key": "sim.steps", "linspace": [2, 6, 3]}]})
    assert ints.axes[0].values == (2, 4, 6) and ints.step_width == 6
    assert spec_from_dict({"analysis": "poincare"}).n_cells == 1  # no axes: the base alone


def test_spec_hash_is_the_content_not_the_name(tmp_path):
    a = spec_from_dict({"name": "a", "analysis": "poincare", "axes": [{"key": "cop.end", "values": [0.1, 0.2]}]})
    b = spec_from_dict({"name": "b", "description": "x", "analysis": "poincare",
                        "axes": [{"key": "cop.end", "values": [0.1, 0.2]}]})
    c = spec_from_dict({"analysis": "poincare", "axes": [{"key": "cop.end", "values": [0.1, 0.19]}]})
    d = spec_from_dict({"analysis": "poincare", "base": {"control": {"nu": 0.6}},
                        "axes": [{"key": "cop.end", "values": [0.1, 0.2]}]})
    assert a.spec_hash == b.spec_hash != c.spec_hash != d.spec_hash != a.spec_hash
    again = load_spec(write_spec(tmp_path, a.to_yaml()))
    assert again.spec_hash == a.spec_hash and again.axes == a.axes


def test_base_path_is_relative_to_the_spec(tmp_path):
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "law2.yaml").write_text("control: {law: 2, kvs: 3}\n")
    spec = load_spec(write_spec(tmp_path, "base: cfg/law2.yaml\nanalysis: poincare\n"))
    assert spec.base.control.law == 2 and spec.base.control.kvs == 3


def test_spec_errors_are_config_errors(tmp_path):
    with pytest.raises(ConfigError) as info:
        spec_from_dict({"analysis": "poincare", "combine": "grid"}, "s.yaml")
    assert str(info.value) == "s.yaml: combine: expected product or zip, got 'grid'"


@pytest.mark.parametrize("key, values", [
    ("sim.restart", ["projection", "paper"]),
    ("mfpt.bins", [500, 1000]),
    ("push.phases", [3, 5]),
    ("actuators.torque_limit", [None, 150.0]),
    ("terrain.distribution", ["flat", "normal"]),
])
def test_an_axis_over_a_key_at_its_omitted_default_is_accepted(key, values):
    # the base holds these keys at their default, which the canonical dict leaves out: the value the
    # key check tries must be read from the Config, not from to_dict()
    spec = spec_from_dict({"base": FAST, "analysis": "poincare", "axes": [{"key": key, "values": values}]})
    assert spec.n_cells == 2 and spec.axes[0].values == tuple(values)
    assert spec.cell_config(1) == with_overrides(spec.base, {key: values[1]})
