"""Cost of the full-order simulation (copwalk.core.hybrid) against scipy.integrate.solve_ivp.

    python benchmarks/bench_simulate.py [--steps 20] [--repeat 5] [--config configs/paper.yaml]
                                        [--skip-compile]

Prints:
  * numba compile time of the simulation kernel (copwalk.core.hybrid.simulate_steps and what it
    calls, plus the scipy-facing closed_loop / guards / impact_restart) on the first call in a fresh
    process with an empty NUMBA_CACHE_DIR, and the load time from that cache in a second process;
  * a ``steps``-step run (the paper's Fig. 7 by default: law 1, sdot(0) 60 % above the cycle, rtol =
    atol = 1e-9) after compilation: the kernel alone, and the Python API simulate() (which also
    tabulates the zero dynamics and finds the reduced cycle), best of ``repeat``;
  * the same hybrid system with scipy.integrate.solve_ivp(method="RK45") as the integrator, timed in
    the same process: same right-hand side (hy.closed_loop, a jitted function called from Python),
    one event function per guard (each calls the jitted closed_loop + guards), same impact restart,
    same tolerances; and the speed-up;
  * right-hand-side evaluations per simulated second and wall time per walking step for both.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

_FIRST_CALL = r"""
import json, sys, time
import numpy as np
from copwalk.config import load_config
from copwalk.simulate import prepare
cfg = load_config(sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] != "-" else None)
setup = prepare(cfg, steps=1)   # compiles/loads the zero-dynamics kernels, not the hybrid ones
from copwalk.core import hybrid as hy
a = (setup.pc, setup.pp, setup.coeffs, setup.ctrl, setup.cop_s, setup.cop_l, setup.tgt_s, setup.tgt_v, setup.tgt_d)
out = {}
t = time.perf_counter()
hy.simulate_steps(setup.x0, 0.0, np.zeros(2), *a, 1, 1e-6, 1e-6, 30.0, True)
out["simulate_steps"] = time.perf_counter() - t
t = time.perf_counter()
dx, aux, code = hy.closed_loop(setup.x0, *a)
hy.guards(setup.x0, aux, setup.ctrl)
hy.impact_restart(setup.pp, setup.coeffs, setup.x0)
out["closed_loop + guards + impact_restart"] = time.perf_counter() - t
print(json.dumps(out))
"""


def first_call_times(cache_dir: str, config: str | None) -> dict[str, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    done = subprocess.run([sys.executable, "-c", _FIRST_CALL, config or "-"], env=env, capture_output=True,
                          text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def best_time(fun, repeat: int):
    best, result = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fun()
        best = min(best, time.perf_counter() - t)
    return best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20, help="walking steps per run")
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs (scipy: min(3, repeat))")
    parser.add_argument("--config", default=None, help="YAML merged over the packaged paper.yaml")
    parser.add_argument("--skip-compile", action="store_true", help="do not measure the cold compile time")
    args = parser.parse_args()

    if not args.skip_compile:
        with tempfile.TemporaryDirectory(prefix="copwalk-numba-") as cache_dir:
            cold = first_call_times(cache_dir, args.config)
            warm = first_call_times(cache_dir, args.config)
        print("numba compile time, first call in a fresh process (empty NUMBA_CACHE_DIR)")
        print(f"  {'kernel':40s} {'compile (s)':>12s} {'cache load (s)':>15s}")
        for name in cold:
            print(f"  {name:40s} {cold[name]:12.2f} {warm[name]:15.3f}")
        print()

    from copwalk.config import load_config
    from copwalk.simulate import prepare, run, simulate, simulate_scipy

    cfg = load_config(args.config)
    setup = prepare(cfg, steps=args.steps)
    run(setup, record=False)  # compile or load
    simulate(cfg, steps=args.steps, record=False)
    t_kernel, sim = best_time(lambda: run(setup, record=False), args.repeat)
    t_record, _ = best_time(lambda: run(setup, record=True), args.repeat)
    t_api, _ = best_time(lambda: simulate(cfg, steps=args.steps, record=False), args.repeat)
    t_scipy, ref = best_time(lambda: simulate_scipy(setup, method="RK45"), min(3, args.repeat))
    n_scipy_steps = sum(len(sol.t) - 1 for sol in ref["solutions"])
    sim_time = sim.outcome_time
    agree = float(np.max(np.abs(np.asarray(ref["sdot_end"]) / sim.sdot_end - 1)))

    print(f"{args.steps}-step run, law {sim.law}, rtol = {setup.rtol:g}, atol = {setup.atol:g}: "
          f"{sim.outcome.label}, {sim.steps_completed} steps, {sim_time:.3f} s simulated")
    print(f"  {'':34s} {'wall (s)':>10s} {'per step (ms)':>14s} {'RHS evals':>10s} {'RHS / sim s':>12s} "
          f"{'RK steps':>9s}")
    rows = [
        ("copwalk kernel (record=False)", t_kernel, sim.rhs_evaluations, sim.accepted_steps + sim.rejected_steps),
        ("copwalk kernel (record=True)", t_record, sim.rhs_evaluations, sim.accepted_steps + sim.rejected_steps),
        ("copwalk simulate() (API, no record)", t_api, sim.rhs_evaluations, sim.accepted_steps + sim.rejected_steps),
        ("scipy solve_ivp RK45, same RHS", t_scipy, ref["nfev"], n_scipy_steps),
    ]
    for name, wall, nfev, nsteps in rows:
        print(f"  {name:34s} {wall:10.4f} {wall / args.steps * 1e3:14.3f} {nfev:10d} {nfev / sim_time:12.0f} "
              f"{nsteps:9d}")
    print(f"  speed-up of the kernel over solve_ivp: {t_scipy / t_kernel:.0f}x "
          f"(recording the time series: {t_scipy / t_record:.0f}x; the API call: {t_scipy / t_api:.0f}x)")
    print(f"  wall time per RK step: copwalk {t_kernel / (sim.accepted_steps + sim.rejected_steps) * 1e6:.2f} us, "
          f"solve_ivp {t_scipy / n_scipy_steps * 1e6:.1f} us; per RHS evaluation (copwalk, all included) "
          f"{t_kernel / sim.rhs_evaluations * 1e9:.0f} ns")
    print(f"  max |sdot_k(1) scipy / copwalk - 1| = {agree:.2e}")


if __name__ == "__main__":
    main()
