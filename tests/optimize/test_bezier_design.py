"""copwalk optimize over Bezier paths: control points as decision variables, the degree raised one at a
time from the start's path (optimize.degree), each optimum the next start, never worse."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from copwalk import load_config
from copwalk.optimize import at_degree, design_gait
from copwalk.optimize.design import Design, variables
from copwalk.optimize.gait import Evaluator

RABBIT = Path(__file__).resolve().parents[2] / "configs" / "rabbit-point-foot.yaml"


def test_the_control_points_are_the_variables():
    cfg = at_degree(load_config(), 6)
    assert cfg.path.kind == "bezier" and len(cfg.path.bezier[0]) == 7
    assert cfg.optimize.free[0] == "path.bezier"
    keys = [v.key for v in variables(cfg)]
    assert len(keys) == 5 * 6 and "path.bezier[0][0]" not in keys and "path.bezier[4][6]" in keys
    one = cfg.__class__(**{**{f: getattr(cfg, f) for f in cfg.__dataclass_fields__},
                           "optimize": cfg.optimize.__class__(**{**{f: getattr(cfg.optimize, f)
                                                                   for f in cfg.optimize.__dataclass_fields__},
                                                                "free": ("path.bezier[2]", "path.bezier[3][4]")})})
    assert [v.key for v in variables(one)] == [f"path.bezier[2][{k}]" for k in range(1, 7)] + ["path.bezier[3][4]"]


def test_a_four_point_key_under_a_bezier_path_is_one_error():
    cfg = at_degree(load_config(), 5)
    import dataclasses

    bad = dataclasses.replace(cfg, optimize=dataclasses.replace(cfg.optimize, free=("path.q_end",)))
    with pytest.raises(ValueError, match="path.q_end is a four-point key and this path is path.bezier"):
        variables(bad)
    with pytest.raises(ValueError, match="below the path's own degree 5"):
        at_degree(cfg, 4)


@pytest.mark.parametrize("degree", [4, 6, 8])
def test_degree_elevation_keeps_the_gait(degree):
    four = load_config(RABBIT)
    bez = at_degree(four, degree)
    a = Evaluator(four, four.optimize.grid).gait(four)
    b = Evaluator(bez, bez.optimize.grid).gait(bez)
    assert float(b.J) == pytest.approx(float(a.J), rel=1e-10)
    assert float(b.alpha) == pytest.approx(float(a.alpha), rel=1e-12)
    design = Design(bez)
    assert "alpha" in design.evaluate(np.zeros(len(design.vars)))["groups"]


def test_raising_the_degree_is_never_worse():
    cfg = load_config(RABBIT, ["optimize.degree=5", "optimize.max_iter=25"])
    result = design_gait(cfg)
    (d4, j4), (d5, j5) = result.stages
    assert (d4, d5) == (4, 5) and math.isfinite(j4) and j5 <= j4 * (1 + 1e-12)
    assert result.best_config.path.kind == "bezier" and len(result.best_config.path.bezier[0]) == 6
    assert result.after.summary["J"] == pytest.approx(j5, rel=1e-6)


def test_a_higher_degree_that_finds_nothing_keeps_the_raised_optimum(monkeypatch):
    """The degree-5 run made to fail (no feasible end): the result is the degree-4 optimum raised to degree
    5, checked as it is, with the same J."""
    import dataclasses

    import copwalk.optimize as opt_mod

    real = opt_mod._design

    def failing(cfg, map, speed, starts):  # noqa: A002
        res = real(cfg, map, speed, starts)
        if len(cfg.path.bezier[0]) == 6 and cfg.optimize.max_iter > 0:
            return dataclasses.replace(res, best_config=None, after=None, verification=None, error="made to fail")
        return res

    monkeypatch.setattr(opt_mod, "_design", failing)
    result = design_gait(load_config(RABBIT, ["optimize.degree=5", "optimize.max_iter=25"]))
    (_, j4), (_, j5) = result.stages
    assert result.best_config is not None and len(result.best_config.path.bezier[0]) == 6
    assert j5 == pytest.approx(j4, rel=1e-9)


def test_a_trial_point_with_alpha_turned_negative_is_infeasible_not_an_error():
    """SLSQP may try c_1 on the wrong side of c_0 (alpha <= 0): the path cannot be built, and the point
    must read as infeasible by every group (found by tools/pareto_bezier.py, whose degree-6 runs ended in
    the PathError)."""
    design = Design(at_degree(load_config(RABBIT), 6))
    start = design.evaluate(np.zeros(len(design.vars)))
    x = np.zeros(len(design.vars))
    for j, v in enumerate(design.vars):
        if v.point == 1:  # c_1 reflected through c_0: q'(0) against E Delta q'(1)
            row = design.cfg.path.bezier[v.index]
            x[j] = (2.0 * row[0] - 2.0 * row[1]) / v.scale
    bad = design.evaluate(x)
    assert np.all(bad["c"] < 0) and bad["f"] > start["f"]
    grad = design.gradient(x)
    assert np.all(np.isfinite(grad["df"])) and np.all(np.isfinite(grad["dc"]))
