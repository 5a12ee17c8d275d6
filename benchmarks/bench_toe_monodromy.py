"""Cost of the toe roll's exact monodromy (copwalk.analysis.toe_monodromy) against one plain step.

    python benchmarks/bench_toe_monodromy.py [--repeat 1]

For configs/toe-roll.yaml (sim.speed_factor = 1) on the reduced cycle's section state, law 1 and law 2
(the rotation at s_r), and with a plant ankle-torque offset that starts the rotation early (-40 N m,
s_r = 0.7) or, for Sect. 6's heavier plant (configs/paper-model-error.yaml), late (s_r = 0.65), best
of ``repeat`` wall-clock times of:

  * one plain step of the contact-mode simulator (copwalk.analysis.toe_contact.simulate_toe, RK45,
    rtol = atol = 1e-12: what the central differences run 20 times);
  * one exact monodromy (toe_monodromy at rtol = atol = 1e-12: DOP853 on the state and 10 tangent
    columns, exact Jacobians, the saltations);

and their ratio, measured in the same run (the machine's load moves both). No asserts: the issue's
target is one exact monodromy within 5 plain steps.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from copwalk.analysis.toe_contact import simulate_toe
from copwalk.analysis.toe_monodromy import toe_monodromy
from copwalk.config import load_config, with_overrides
from copwalk.core import closed_loop as cl
from copwalk.problem import Problem

TOE = Path(__file__).resolve().parent.parent / "configs" / "toe-roll.yaml"
HEAVIER = ["plant_error.torso.mass=0.5", "plant_error.torso.inertia=0.3", "plant_error.thigh.mass=0.1",
           "plant_error.thigh.inertia=0.1", "plant_error.shank.mass=0.3", "plant_error.shank.inertia=0.3"]


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=1)
    repeat = ap.parse_args().repeat
    cases = [("law 1, at s_r", ["control.law=1"], None), ("law 2, at s_r", ["control.law=2"], None),
             ("law 1, early (-40 N m)", ["path.toe_roll={start: 0.7, angle: 2.0}"], -40.0),
             ("law 1, late (heavier)", HEAVIER, None)]
    print(f"{'case':24s} {'plain step':>11s} {'monodromy':>11s} {'ratio':>6s}  rotation")
    for name, sets, bias in cases:
        p = Problem.from_config(with_overrides(load_config(TOE), ["sim.speed_factor=1", *sets]))
        q0, d1, _ = p.reference.point(0.0)
        z = np.concatenate([q0, d1 * p.cycle.fixed_point / p.alpha])
        c = p.ctrl.copy()
        if bias is not None:
            c[cl.K_ANKLE_BIAS], c[cl.K_NOMINAL] = bias, 0.0
        x0 = p.state(z[:5], z[5:10], 0.0)
        info = toe_monodromy(p, z, ctrl=c)[2]  # warm: compiles
        t_plain = best(lambda: simulate_toe(p, steps=1, x0=x0, ctrl=c.copy(), rtol=1e-12, atol=1e-12), repeat)
        t_mono = best(lambda: toe_monodromy(p, z, ctrl=c), repeat)
        print(f"{name:24s} {t_plain:9.3f} s {t_mono:9.3f} s {t_mono / t_plain:5.2f}x  {info['start_mode']} "
              f"s = {info['rotation_s']:.6g}")


if __name__ == "__main__":
    main()
