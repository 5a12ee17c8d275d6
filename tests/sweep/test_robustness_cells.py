"""The robustness sweep cells, ``mfpt`` and ``push``: each cell's numbers are those of the analysis
run on the cell's config directly, and a cell that cannot fail labels as completed."""

from __future__ import annotations

import math

import numpy as np

from copwalk.analysis.mfpt import build_chain
from copwalk.analysis.push import push_curve
from copwalk.config import config_from_dict
from copwalk.sweep import run_sweep, spec_from_dict

MFPT_BASE = {"terrain": {"distribution": "normal"}, "mfpt": {"bins": 20, "samples": 4}}


def test_mfpt_cells_are_the_chain_of_each_cell():
    spec = spec_from_dict({"base": MFPT_BASE, "analysis": "mfpt",
                           "axes": [{"key": "terrain.sigma", "values": [0.0, 0.006]}]})
    r = run_sweep(spec).result
    assert list(r.label_array()) == ["completed", "completed"]
    assert math.isinf(r["mfpt"][0]) and 5 < r["mfpt"][1] < 50
    for i, sigma in enumerate((0.0, 0.006)):
        direct = build_chain(config_from_dict({**MFPT_BASE, "terrain": {"distribution": "normal", "sigma": sigma}}))
        for name in ("mfpt", "start_expected_steps", "lambda2", "stationary_mean"):
            assert r[name][i] == getattr(direct, name) or (math.isinf(r[name][i]) and math.isinf(getattr(direct, name)))


def test_push_cells_are_the_curve_of_each_cell():
    base = {"push": {"phases": 3, "tolerance": 1.0, "recovery_steps": 3}}
    spec = spec_from_dict({"base": base, "analysis": "push",
                           "axes": [{"key": "control.law", "values": [1, 2]}]})
    r = run_sweep(spec).result
    assert list(r.label_array()) == ["completed", "completed"]
    for i, law in enumerate((1, 2)):
        c = push_curve(config_from_dict({**base, "control": {"law": law}}))
        assert r["forward_mean"][i] == float(np.mean(c.forward))
        assert r["backward_min"][i] == float(np.min(c.backward))
