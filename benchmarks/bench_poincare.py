"""Speed of the zero-dynamics analysis (issue 3).

    python benchmarks/bench_poincare.py [--repeat 7]

Prints, from one run (ratios are only meaningful within a run):
- the law-1 analysis (table + fixed point + slope + basin: ``copwalk.problem.reduced.tabulate`` then
  ``search_cycle``, the table rebuilt each time), and the table alone and the whole ``copwalk.analysis.poincare.analyse``
  with curves, map and region, both on the cached ``Problem.from_config(cfg)`` (whose table is built
  once and kept, what every caller gets) and on a new ``Problem.build(cfg)`` each time (robot, path
  and its checks, table: what 0.1's ``analyse(cfg)`` redid on every call);
- a law-2 return map over 1000 initial velocities (``ZeroDynamics.steps``);
- one step of the tabulated RK4 against ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-10) on the same
  law-1 zero dynamics evaluated from the model at each s (one ``zd_table.build_table`` row), and
  their ratio;
- ``copwalk poincare --no-save`` end to end with a warm numba cache.

Ported from copwalk 0.1 (``copwalk.model.Biped``, ``copwalk.reference.build_reference``,
``copwalk.poincare._fixed_point_and_basin`` / ``zero_dynamics``): the robot, path and packed arrays
now come from ``copwalk.problem.Problem``, the fixed-point and basin search is
``copwalk.problem.reduced.search_cycle``. No asserts; the targets are printed beside the figures.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from copwalk.analysis.poincare import analyse
from copwalk.config import load_config
from copwalk.core import zd_table as zt
from copwalk.problem import Problem
from copwalk.problem.reduced import search_cycle, tabulate


def best(f, repeat=7, number=1):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="best of this many runs (RK4 step: 3x, "
                        "solve_ivp and the CLI: min(3, repeat))")
    args = parser.parse_args()
    repeat, few = args.repeat, min(3, args.repeat)

    cfg1 = load_config()
    cfg2 = load_config(overrides={"control.law": 2, "control.kvs": 20.0})
    t0 = time.perf_counter()
    analyse(cfg1)
    analyse(cfg2)
    warmup = time.perf_counter() - t0

    p1 = Problem.from_config(cfg1)
    grid = cfg1.analysis.grid

    def law1_analysis():
        search_cycle(tabulate(p1.pc, p1.reference, p1.cop, p1.lp, grid, p1.target))

    t_law1 = best(law1_analysis, repeat)
    s_points = p1.reference.grid(grid)
    t_table = best(lambda: zt.build_table(p1.pc, p1.reference.coeffs, p1.cop, p1.lp, s_points), repeat)
    t_full = best(lambda: analyse(cfg1), repeat)
    t_fresh = best(lambda: analyse(Problem.build(cfg1)), repeat)
    z2 = Problem.from_config(cfg2).zero_dynamics()
    sdot0 = np.linspace(0.5, 3.5, 1000)
    t_map2 = best(lambda: z2.steps(sdot0), repeat)

    # one step: tabulated RK4 vs solve_ivp on the model evaluated at each s
    z1 = p1.zero_dynamics()
    pc, coeffs, cop, lp = p1.pc, p1.reference.coeffs, p1.cop, p1.lp
    t_rk4 = best(lambda: z1.steps(np.array([1.88])), 3 * repeat)
    counter = {"n": 0}

    def rhs(s, y):
        counter["n"] += 1
        row = zt.build_table(pc, coeffs, cop, lp, np.array([s]))[0]
        l = row[zt.C_LD]
        return [-((row[zt.C_A0] + l * row[zt.C_AL]) * 2 * y[0] + row[zt.C_G0] + l * row[zt.C_GL])
                / (row[zt.C_D0] + l * row[zt.C_DL])]

    zeta0 = 0.5 * 1.88**2
    sol = solve_ivp(rhs, (0.0, 1.0), [zeta0], rtol=1e-10, atol=1e-12)
    counter["n"] = 0
    t_ivp = best(lambda: solve_ivp(rhs, (0.0, 1.0), [zeta0], rtol=1e-10, atol=1e-12), few)
    n_eval = counter["n"] // few
    zeta_rk4 = 0.5 * z1.step(1.88).sdot1 ** 2

    # end to end with a warm cache
    subprocess.run([sys.executable, "-m", "copwalk.cli", "--help"], capture_output=True, check=False)
    t_cli = best(lambda: subprocess.run(["copwalk", "poincare", "--no-save"], capture_output=True, check=True),
                 few)

    rows = [
        ("first analyses (compile or cache load)", warmup, ""),
        ("law-1 analysis: table + fixed point + slope + basin", t_law1, "target < 20 ms"),
        ("  of which the table (zd_table.build_table)", t_table, ""),
        ("law-1 analyse() with curves, map, region (cached Problem)", t_full, ""),
        ("law-1 analyse(Problem.build(cfg)): all rebuilt (as 0.1)", t_fresh, ""),
        ("law-2 (K_vs=20) return map, 1000 initial velocities", t_map2, "target < 50 ms"),
        ("one law-1 step, tabulated RK4", t_rk4, ""),
        (f"one law-1 step, solve_ivp RK45 ({n_eval} rhs evals)", t_ivp, ""),
        ("copwalk poincare end to end (warm cache)", t_cli, "target < 3 s"),
    ]
    print(f"grid = {grid} intervals, {z1.table.shape[0]} table rows; best of {repeat} "
          f"(RK4 step {3 * repeat}, solve_ivp and CLI {few})")
    for name, t, note in rows:
        print(f"{name:<58s} {t * 1e3:10.3f} ms  {note}")
    print(f"solve_ivp / RK4 time ratio: {t_ivp / t_rk4:.0f}x;  zeta(1) RK4 {zeta_rk4:.12g}, "
          f"solve_ivp {sol.y[0, -1]:.12g} (rel diff {abs(zeta_rk4 / sol.y[0, -1] - 1):.1e})")


if __name__ == "__main__":
    main()
