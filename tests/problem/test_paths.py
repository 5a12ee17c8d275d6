"""The path-type contract (copwalk.problem.paths) and the Bezier form: conversions checked against de
Casteljau's algorithm, the completion against eq. (15), the HZD conversion against a gait built in the
tool's coordinates, and the contract on every registered type and on a test-only one."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from copwalk import load_config
from copwalk.config import config_from_dict
from copwalk.core.impact import impact_matrix, relabel
from copwalk.core.path import path_point
from copwalk.problem import Problem
from copwalk.problem import paths
from copwalk.problem.model import pack_robot
from copwalk.problem.reference import PathError, build_reference

RNG = np.random.default_rng(20261224)


def de_casteljau(ctrl: np.ndarray, s: float) -> np.ndarray:
    """The Bezier curve at s by repeated linear interpolation (independent of the Bernstein matrices)."""
    pts = np.array(ctrl, dtype=float)
    while pts.shape[1] > 1:
        pts = (1.0 - s) * pts[:, :-1] + s * pts[:, 1:]
    return pts[:, 0]


@pytest.mark.parametrize("degree", [3, 4, 5, 6, 8])
def test_bezier_and_monomial_forms_are_the_same_curve(degree):
    ctrl = RNG.normal(size=(5, degree + 1))
    coeffs = paths.bezier_to_monomial(ctrl)
    # Horner's rounding bound on the monomial form (its coefficients grow like C(M, M/2) 2^M): the
    # price of the kernels' form, ~1e-13 rad at degree 8 for control points of order 1
    bound = 4 * (degree + 1) * np.finfo(float).eps * np.abs(coeffs).sum(axis=1)
    for s in (0.0, 0.137, 0.5, 0.91, 1.0):
        q, _, _ = path_point(coeffs, s)
        assert np.all(np.abs(q - de_casteljau(ctrl, s)) <= bound)
    assert np.all(np.abs(paths.monomial_to_bezier(coeffs) - ctrl) <= bound[:, None])
    # end slopes of a Bezier curve: M (c_1 - c_0) and M (c_M - c_{M-1})
    _, d0, _ = path_point(coeffs, 0.0)
    _, d1, _ = path_point(coeffs, 1.0)
    assert np.allclose(d0, degree * (ctrl[:, 1] - ctrl[:, 0]), atol=1e-12)
    assert np.allclose(d1, degree * (ctrl[:, -1] - ctrl[:, -2]), atol=1e-12)


def test_degree_elevation_keeps_the_curve():
    ctrl = RNG.normal(size=(5, 6))
    up = paths.elevate(paths.elevate(ctrl))
    assert up.shape == (5, 8)
    for s in np.linspace(0, 1, 7):
        assert np.allclose(de_casteljau(up, s), de_casteljau(ctrl, s), atol=1e-14)


@pytest.fixture(scope="module")
def paper():
    cfg = load_config()
    return cfg, Problem.from_config(cfg)


def test_the_paper_path_as_bezier_is_already_complete(paper):
    cfg, problem = paper
    ctrl = paths.monomial_to_bezier(problem.reference.coeffs)
    done = paths.complete_bezier(problem.pc, ctrl)
    assert done.moved_c0 < 1e-13 and done.moved_c1 < 1e-13
    assert abs(done.alpha - cfg.path.alpha) < 1e-12
    assert done.residual_position < 1e-13 and done.residual_angle < 1e-13


def test_completion_restores_eq_15(paper):
    _, problem = paper
    ctrl = paths.elevate(paths.monomial_to_bezier(problem.reference.coeffs))  # degree 5
    bent = ctrl.copy()
    bent[:, 0] += np.radians([1.0, -2.0, 0.5, 1.5, -1.0])
    bent[:, 1] += np.radians([0.3, 0.1, -0.2, 0.4, 0.0])
    loose = paths.complete_bezier(problem.pc, bent, complete=False)
    assert loose.residual_position == pytest.approx(np.radians(2.0), rel=1e-12)
    assert loose.residual_angle > 1e-3
    done = paths.complete_bezier(problem.pc, bent)
    assert done.moved_c0 == pytest.approx(np.radians(2.0), rel=1e-12)
    M = done.ctrl.shape[1] - 1
    # contiguous, as the package passes it (paths.BezierPath.construct): a column view is another
    # specialisation of the impact kernels, compiled for this test alone (docs/compile.md)
    q1, dq1 = np.ascontiguousarray(done.ctrl[:, M]), M * (done.ctrl[:, M] - done.ctrl[:, M - 1])
    assert np.allclose(done.ctrl[:, 0], relabel(q1), atol=1e-15)
    # dq(0)/ds = alpha E Delta(q(1)) dq(1)/ds (eq. 15), alpha the fit of the given c_1
    expected = done.alpha * relabel(impact_matrix(problem.pc, q1) @ dq1)
    assert np.allclose(M * (done.ctrl[:, 1] - done.ctrl[:, 0]), expected, atol=1e-13)
    assert done.residual_angle < 1e-13 and done.residual_position == 0.0
    assert 1.5 < done.alpha < 2.5


def test_hzd_gait_in_the_tools_coordinates_converts_back():
    """A gait written in an HZD tool's form (relative joint angles, outputs y = H q_t - h_d(theta),
    theta = c q_t) from a known Bezier path in copwalk's coordinates comes back to it."""
    ctrl = RNG.normal(size=(5, 7))  # degree 6, copwalk's q
    T_inv = RNG.normal(size=(5, 5)) + 3 * np.eye(5)  # q_t = T_inv (q - t0): the tool's coordinates
    t0 = RNG.normal(size=5)
    q_t = T_inv @ (ctrl - t0[:, None])
    c = np.array([-1.0, 0.0, -0.5, 0.0, -1.0])  # the phase: the stance leg's absolute angle, say
    theta = c @ q_t
    # the phase must be affine in tau along the path: choose the curve so that it is (fix q_t's row 4)
    theta_plus, theta_minus = 0.2, -0.3
    wanted = theta_plus + np.arange(7) / 6 * (theta_minus - theta_plus)
    q_t[4] += (wanted - theta) / c[4]
    H = np.delete(np.eye(5), 4, axis=0)  # outputs: the first four coordinates
    alpha = H @ q_t
    T = np.linalg.inv(T_inv)
    back = paths.hzd_to_bezier(H, c, theta_plus, theta_minus, alpha, T, t0)
    assert np.allclose(back, T @ q_t + t0[:, None], atol=1e-12)
    with pytest.raises(ValueError, match="invertible"):
        paths.hzd_to_bezier(H, np.zeros(5), theta_plus, theta_minus, alpha, T, t0)


# ---- the contract ---------------------------------------------------------------------------------
def config_of_type(name: str):
    """A configuration of each registered path type: the paper's path in that form. A new path type
    adds its entry here, or this conformance test fails for it."""
    cfg = load_config()
    if name == paths.FOUR_POINT:
        return cfg
    if name == paths.BEZIER:
        ctrl = paths.as_bezier(Problem.from_config(cfg).reference.coeffs)
        return config_from_dict({"path": {"bezier": ctrl}})
    raise AssertionError(f"no conformance configuration for path type {name!r}: add one to config_of_type")


@pytest.mark.parametrize("name", list(paths.PATH_TYPES))
def test_every_registered_type_keeps_its_contract(name, paper):
    _, base = paper
    cfg = config_of_type(name)
    kind = paths.PATH_TYPES[name]
    assert paths.path_type_of(cfg.path) is kind
    assert kind.name == name and kind.keys and kind.end_key.startswith("path")
    built = kind.construct(base.pc, cfg.path)
    q1, d1, _ = path_point(built.coeffs, 1.0)
    q0, d0, _ = path_point(built.coeffs, 0.0)
    assert np.allclose(q1, built.q_end, atol=1e-13) and np.allclose(d1, built.dq_end, atol=1e-12)
    assert np.allclose(q0, relabel(built.q_end), atol=1e-13)  # eq. (15)
    assert np.allclose(d0, built.alpha * relabel(impact_matrix(base.pc, built.q_end) @ built.dq_end), atol=1e-12)
    assert isinstance(kind.describe(cfg.path), str)
    # the paper's path in any form is the paper's path
    problem = Problem.from_config(cfg)
    for s in np.linspace(0, 1, 11):
        assert np.allclose(problem.reference.q(s), base.reference.q(s), atol=1e-12)
    assert problem.reference.kind == name


class _ElevatedPaper(paths.PathType):
    """Test-only: the paper's path raised to degree 6 as Bezier control points."""

    name = "test_elevated"
    keys = ("q_end", "dq_end", "q_mid", "alpha")
    end_key = "path.q_end"
    velocity_key = "path.dq_end"

    def construct(self, p, path):
        base = paths.PATH_TYPES[paths.FOUR_POINT].construct(p, path)
        ctrl = paths.elevate(paths.elevate(paths.monomial_to_bezier(base.coeffs)))
        return paths.Constructed(paths.bezier_to_monomial(ctrl), base.alpha, base.q_end, base.dq_end)

    def describe(self, path):
        return "the paper's path at degree 6"


def test_a_test_only_type_runs_through_build_reference(paper, monkeypatch):
    cfg, problem = paper
    kind = paths.register(_ElevatedPaper())
    try:
        @dataclasses.dataclass(frozen=True)
        class Tagged:
            base: object
            kind: str = "test_elevated"

            def __getattr__(self, name):
                return getattr(self.base, name)

        ref = build_reference(problem.pc, Tagged(cfg.path), problem.cop)
        base = problem.reference
        assert ref.coeffs.shape == (5, 7)
        for s in np.linspace(0, 1, 11):
            assert np.allclose(ref.q(s), base.q(s), atol=1e-12)
        assert ref.impact_height == base.impact_height and ref.step_length == base.step_length
        assert math.isclose(ref.min_clearance, base.min_clearance, abs_tol=1e-12)
    finally:
        del paths.PATH_TYPES[kind.name]


def test_a_type_without_its_hooks_is_refused():
    class Half(paths.PathType):
        name = "half"

        def construct(self, p, path):
            return None

    with pytest.raises(TypeError, match="describe"):
        paths.register(Half())
    assert "half" not in paths.PATH_TYPES


def test_an_unknown_type_is_an_error_not_the_paper_path(paper):
    cfg, problem = paper

    class Other:
        kind = "spline"

    with pytest.raises(PathError, match="no path type 'spline'"):
        paths.path_type_of(Other())


def test_a_bad_end_blames_the_types_key(paper):
    cfg, problem = paper
    bad = dataclasses.replace(cfg.path, q_end=tuple(np.add(cfg.path.q_end, [0, 0, 0, 8.0, 0])))
    with pytest.raises(PathError) as err:
        build_reference(pack_robot(cfg.robot), bad, problem.cop)
    assert err.value.key in ("path.q_end", "path")
