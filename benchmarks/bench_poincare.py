"""Speed of the zero-dynamics analysis (issue 3). Plain script: `python benchmarks/bench_poincare.py`.

Prints, from one run (ratios are only meaningful within a run):
- the law-1 analysis (table, fixed point, slope, basin) and the whole `analyse` with curves;
- a law-2 return map over 1000 initial velocities;
- one step of the tabulated RK4 against `scipy.integrate.solve_ivp` (RK45, rtol 1e-10) on the same
  zero dynamics evaluated from the model at each s, and their ratio;
- `copwalk poincare` end to end with a warm numba cache.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from copwalk.config import load_config
from copwalk.core import zd_table as zt
from copwalk.model import Biped
from copwalk.poincare import _fixed_point_and_basin, analyse, zero_dynamics
from copwalk.reference import build_reference


def best(f, repeat=7, number=1):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def main() -> None:
    cfg1 = load_config()
    cfg2 = load_config(overrides={"control.law": 2, "control.kvs": 20.0})
    t0 = time.perf_counter()
    analyse(cfg1)
    analyse(cfg2)
    warmup = time.perf_counter() - t0

    def law1_analysis():
        _fixed_point_and_basin(zero_dynamics(cfg1))

    t_law1 = best(law1_analysis)
    t_full = best(lambda: analyse(cfg1))
    z2 = zero_dynamics(cfg2)
    sdot0 = np.linspace(0.5, 3.5, 1000)
    t_map2 = best(lambda: z2.steps(sdot0))

    # one step: tabulated RK4 vs solve_ivp on the model evaluated at each s
    z1 = zero_dynamics(cfg1)
    biped = Biped.from_config(cfg1)
    ref = build_reference(cfg1, biped)
    t_rk4 = best(lambda: z1.steps(np.array([1.88])), repeat=20)
    counter = {"n": 0}

    def rhs(s, y):
        counter["n"] += 1
        row = zt.build_table(biped.params, ref.coeffs, np.array([s]), np.array([float(ref.cop(s))]))[0]
        l = row[zt.C_LD]
        return [-((row[zt.C_A0] + l * row[zt.C_AL]) * 2 * y[0] + row[zt.C_G0] + l * row[zt.C_GL])
                / (row[zt.C_D0] + l * row[zt.C_DL])]

    zeta0 = 0.5 * 1.88**2
    sol = solve_ivp(rhs, (0.0, 1.0), [zeta0], rtol=1e-10, atol=1e-12)
    counter["n"] = 0
    t_ivp = best(lambda: solve_ivp(rhs, (0.0, 1.0), [zeta0], rtol=1e-10, atol=1e-12), repeat=3)
    n_eval = counter["n"] // 3
    zeta_rk4 = 0.5 * z1.step(1.88).sdot1 ** 2

    # end to end with a warm cache
    subprocess.run([sys.executable, "-m", "copwalk.cli", "--help"], capture_output=True, check=False)
    t_cli = best(lambda: subprocess.run(["copwalk", "poincare", "--no-save"], capture_output=True, check=True),
                 repeat=3)

    rows = [
        ("first analyses (compile or cache load)", warmup, ""),
        ("law-1 analysis: table + fixed point + slope + basin", t_law1, "target < 20 ms"),
        ("law-1 analyse() with phase curves, map, region", t_full, ""),
        ("law-2 (K_vs=20) return map, 1000 initial velocities", t_map2, "target < 50 ms"),
        ("one law-1 step, tabulated RK4", t_rk4, ""),
        (f"one law-1 step, solve_ivp RK45 ({n_eval} rhs evals)", t_ivp, ""),
        ("copwalk poincare end to end (warm cache)", t_cli, "target < 3 s"),
    ]
    print(f"grid = {cfg1.analysis.grid} intervals, {z1.table.shape[0]} table rows")
    for name, t, note in rows:
        print(f"{name:<58s} {t * 1e3:10.3f} ms  {note}")
    print(f"solve_ivp / RK4 time ratio: {t_ivp / t_rk4:.0f}x;  zeta(1) RK4 {zeta_rk4:.12g}, "
          f"solve_ivp {sol.y[0, -1]:.12g} (rel diff {abs(zeta_rk4 / sol.y[0, -1] - 1):.1e})")


if __name__ == "__main__":
    main()
