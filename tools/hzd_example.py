"""The worked example of docs/bezier.md: a gait designed in an HZD tool's form (outputs y = H q_t - h_d(theta),
a phase theta = c q_t linear in the tool's coordinates, h_d Bezier of degree 6), converted to copwalk's
path.bezier by copwalk.problem.paths.hzd_to_bezier, and checked against the HZD book's closed-form
restricted Poincare map (copwalk.analysis.hzd) on the point-foot Rabbit.

    python tools/hzd_example.py            # the tool's gait, the conversion and the check
    python tools/hzd_example.py --write    # also writes configs/hzd-example.yaml

The tool's coordinates are those of the HZD book's RABBIT model: q_t = (q_1h, q_2h, q_1k, q_2k, q_T),
the hips from the torso's downward line, the knees from the thighs, the torso from the upward vertical,
counter-clockwise positive (leg 1 the stance leg). Against copwalk's q (docs/model.md):
q1 = -q_1k, q2 = pi - q_1h, q3 = -q_2k, q4 = pi - q_2h, q5 = -q_T - q_1h - q_1k.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np

from copwalk.analysis.hzd import restricted_map
from copwalk.analysis.poincare import analyse
from copwalk.config import PathConfig, load_config, to_yaml
from copwalk.problem import Problem
from copwalk.problem import paths

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "configs" / "rabbit-point-foot.yaml"
DEGREE = 6
# copwalk's q = T q_t + t0
T = np.array([[0.0, 0.0, -1.0, 0.0, 0.0],
              [-1.0, 0.0, 0.0, 0.0, 0.0],
              [0.0, 0.0, 0.0, -1.0, 0.0],
              [0.0, -1.0, 0.0, 0.0, 0.0],
              [-1.0, 0.0, -1.0, 0.0, -1.0]])
T0 = np.array([0.0, np.pi, 0.0, np.pi, 0.0])
H = np.eye(5)[:4]  # the four actuated joints are the outputs
C = np.array([-1.0, 0.0, -0.5, 0.0, -1.0])  # theta: the stance leg's "virtual leg" angle, as in the book
SWING_KNEE_BEND = np.radians([0.0, 0.0, 6.0, 8.0, 6.0, 0.0, 0.0])  # our design: more swing-knee flexion


class ToolGait(NamedTuple):
    alpha: np.ndarray  # (4, M + 1) Bezier coefficients of h_d, rad
    theta_plus: float
    theta_minus: float
    theta_gap: float  # |c q_t+ - theta_plus| after the impact rule, rad


def tool_gait() -> ToolGait:
    """The gait as the tool would hold it. Designed from the point-foot Rabbit's four-point path raised
    to degree 6, then changed in the tool's terms: the swing knee bends 6-8 deg more mid-step, the
    phase is the book's linear theta (so the torso follows from it), and alpha_0, alpha_1 come from the
    book's impact-invariance rule."""
    base = Problem.from_config(load_config(BASE))
    ctrl = paths.monomial_to_bezier(base.reference.coeffs)
    while ctrl.shape[1] - 1 < DEGREE:
        ctrl = paths.elevate(ctrl)
    q_t = np.linalg.solve(T, ctrl - T0[:, None])
    alpha = H @ q_t
    alpha[3] -= SWING_KNEE_BEND  # q_2k = -q3: more negative is more flexion
    theta_plus, theta_minus = float(C @ q_t[:, 0]), float(C @ q_t[:, -1])
    alpha, gap = paths.hzd_complete(base.pc, H, C, theta_plus, theta_minus, alpha, T, T0)
    return ToolGait(alpha, theta_plus, theta_minus, gap)


def example_config():
    """The point-foot Rabbit with the tool's gait as its path.bezier (deg)."""
    tool = tool_gait()
    ctrl = paths.hzd_to_bezier(H, C, tool.theta_plus, tool.theta_minus, tool.alpha, T, T0)
    rows = tuple(tuple(float(f"{x:.15g}") for x in row) for row in np.degrees(ctrl))
    cfg = load_config(BASE)
    return dataclasses.replace(cfg, path=PathConfig(bezier=rows), source="configs/hzd-example.yaml")


def check(cfg) -> dict:
    problem = Problem.from_config(cfg)
    closed = restricted_map(problem.pc, problem.reference.coeffs)
    result = analyse(problem)
    return {"closed_slope": closed.slope, "slope": result.slope, "closed_fixed_point": closed.fixed_point,
            "fixed_point": result.fixed_point, "mean_speed": result.mean_speed,
            "step_length": float(problem.reference.step_length), "clearance": problem.reference.min_clearance,
            "note": problem.reference.note}


def example_yaml(cfg) -> str:
    return ("# The worked example of docs/bezier.md, written by `python tools/hzd_example.py --write`: the point-foot\n"
            "# Rabbit walking a gait designed in an HZD tool's output form (degree 6), converted to copwalk's q.\n"
            + to_yaml(cfg))


def main(argv: list[str]) -> int:
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    tool = tool_gait()
    print("tool coordinates q_t = (q_1h, q_2h, q_1k, q_2k, q_T), counter-clockwise positive")
    print(f"phase theta = c q_t, c = {C}; theta+ = {np.degrees(tool.theta_plus):.6g} deg, "
          f"theta- = {np.degrees(tool.theta_minus):.6g} deg; |c q_t+ - theta+| = {tool.theta_gap:.2g} rad")
    print("h_d's Bezier coefficients (deg; rows q_1h, q_2h, q_1k, q_2k):")
    print(np.degrees(tool.alpha))
    cfg = example_config()
    print("copwalk's path.bezier (deg; rows q1..q5):")
    print(np.array(cfg.path.bezier))
    out = check(cfg)
    print(out["note"])
    print(f"closed form delta_zero^2  {out['closed_slope']:.12f}")
    print(f"copwalk law-1 slope       {out['slope']:.12f}   difference {out['slope'] - out['closed_slope']:.2e}")
    print(f"closed form sdot*(1)      {out['closed_fixed_point']:.12f} 1/s")
    print(f"copwalk fixed point       {out['fixed_point']:.12f} 1/s   "
          f"difference {out['fixed_point'] - out['closed_fixed_point']:.2e}")
    print(f"mean speed {out['mean_speed']:.4g} m/s, step {out['step_length']:.4g} m, "
          f"min swing clearance {out['clearance'] * 1e3:.3g} mm")
    if "--write" in argv:
        path = ROOT / "configs" / "hzd-example.yaml"
        path.write_text(example_yaml(cfg))
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
