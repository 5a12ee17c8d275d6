"""Cost of the full-order simulation (copwalk.core.hybrid) against scipy.integrate.solve_ivp.

    python benchmarks/bench_simulate.py [--steps 20] [--repeat 5] [--config configs/paper.yaml]
                                        [--skip-compile]

Prints:
  * numba compile time of the simulation kernel (copwalk.core.hybrid.simulate_steps and what it
    calls, plus the scipy-facing copwalk.core.closed_loop.closed_loop / guards and
    copwalk.core.resets.impact_restart) on the first call in a fresh process with an empty
    NUMBA_CACHE_DIR, and the load time from that cache in a second process. The process first builds
    ``Problem.from_config(cfg)`` and its initial state (which compiles or loads the path and
    zero-dynamics kernels, not the hybrid ones);
  * a ``steps``-step run (the paper's Fig. 7 by default: law 1, sdot(0) 60 % above the cycle, rtol =
    atol = 1e-9) after compilation, best of ``repeat``: the kernel ``simulate_steps`` alone, called
    directly on the Problem's packed arrays; ``copwalk.analysis.simulate.run`` (the kernel and the
    Simulation result) with and without the time series; and the Python API ``simulate(cfg)``
    (which also gets the cached Problem and its reduced cycle);
  * the same hybrid system with scipy.integrate.solve_ivp(method="RK45") as the integrator
    (copwalk.analysis.scipy_check.simulate_scipy), timed in the same process: same right-hand side
    (closed_loop, a jitted function called from Python), one event function per guard (each calls
    the jitted closed_loop + guards), same impact restart, same tolerances; and the speed-up;
  * right-hand-side evaluations per simulated second and wall time per walking step for both.

Ported from copwalk 0.1, where ``copwalk.simulate.prepare`` built a setup object of packed arrays
and ``hy.closed_loop`` / ``hy.guards`` / ``hy.impact_restart`` lived in copwalk.core.hybrid; the
packed arrays now come from copwalk.problem.Problem and those kernels from core.closed_loop and
core.resets. The kernel now also takes tangent columns (0 here), per-step ground heights (flat),
the restart rule and a push (none). No asserts of timing.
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
from copwalk.problem import Problem
from copwalk.analysis.simulate import no_push
cfg = load_config(sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] != "-" else None)
pr = Problem.from_config(cfg)
x0 = pr.initial_state()   # compiles/loads the path and zero-dynamics kernels, not the hybrid ones
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core.laws import MODE_NATURAL
from copwalk.core.resets import impact_restart
a = (pr.pc, pr.pp, pr.reference.coeffs, pr.cop, pr.lp, pr.ctrl)
out = {}
t = time.perf_counter()
hy.simulate_steps(x0, 0.0, np.zeros(2), *a, 1, 1e-6, 1e-6, 30.0, True, 0, np.zeros(1), pr.restart, no_push(),
                  *hy.tangent_work(0))
out["simulate_steps"] = time.perf_counter() - t
t = time.perf_counter()
dx, aux, code = cl.closed_loop(x0, *a, MODE_NATURAL)
cl.guards(x0, aux, pr.ctrl)
impact_restart(pr.pp, pr.reference.coeffs, x0, pr.restart)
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

    from copwalk.analysis.scipy_check import simulate_scipy
    from copwalk.analysis.simulate import no_push, run, simulate
    from copwalk.config import load_config
    from copwalk.core import hybrid as hy
    from copwalk.problem import Problem

    cfg = load_config(args.config)
    problem = Problem.from_config(cfg)
    sim_cfg = cfg.sim
    x0 = problem.initial_state()
    ground, push = np.zeros(args.steps), no_push()
    a = (problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.lp, problem.ctrl)

    def kernel():
        return hy.simulate_steps(x0, 0.0, np.zeros(2), *a, args.steps, sim_cfg.rtol, sim_cfg.atol,
                                 sim_cfg.max_time, False, 0, ground, problem.restart, push, *hy.tangent_work(0))

    kernel()  # compile or load
    run(problem, args.steps, record=False)
    simulate(cfg, steps=args.steps, record=False)
    t_kernel, _ = best_time(kernel, args.repeat)
    t_run, sim = best_time(lambda: run(problem, args.steps, record=False), args.repeat)
    t_record, _ = best_time(lambda: run(problem, args.steps, record=True), args.repeat)
    t_api, _ = best_time(lambda: simulate(cfg, steps=args.steps, record=False), args.repeat)
    t_scipy, ref = best_time(lambda: simulate_scipy(problem, steps=args.steps, method="RK45"), min(3, args.repeat))
    n_scipy_steps = sum(len(sol.t) - 1 for sol in ref["solutions"])
    sim_time = sim.outcome_time
    n = min(len(ref["sdot_end"]), len(sim.sdot_end))
    agree = float(np.max(np.abs(np.asarray(ref["sdot_end"][:n]) / sim.sdot_end[:n] - 1))) if n else float("nan")
    rk = sim.accepted_steps + sim.rejected_steps

    print(f"{args.steps}-step run, law {sim.law}, rtol = {sim_cfg.rtol:g}, atol = {sim_cfg.atol:g}: "
          f"{sim.outcome.label}, {sim.steps_completed} steps, {sim_time:.3f} s simulated "
          f"(solve_ivp: {ref['outcome'].label}, {len(ref['sdot_end'])} steps)")
    print(f"  {'':38s} {'wall (s)':>10s} {'per step (ms)':>14s} {'RHS evals':>10s} {'RHS / sim s':>12s} "
          f"{'RK steps':>9s}")
    rows = [
        ("copwalk kernel simulate_steps", t_kernel, sim.rhs_evaluations, rk),
        ("copwalk run() (record=False)", t_run, sim.rhs_evaluations, rk),
        ("copwalk run() (record=True)", t_record, sim.rhs_evaluations, rk),
        ("copwalk simulate() (API, no record)", t_api, sim.rhs_evaluations, rk),
        ("scipy solve_ivp RK45, same RHS", t_scipy, ref["nfev"], n_scipy_steps),
    ]
    for name, wall, nfev, nsteps in rows:
        print(f"  {name:38s} {wall:10.4f} {wall / args.steps * 1e3:14.3f} {nfev:10d} {nfev / sim_time:12.0f} "
              f"{nsteps:9d}")
    print(f"  speed-up of the kernel over solve_ivp: {t_scipy / t_kernel:.0f}x "
          f"(run(): {t_scipy / t_run:.0f}x; recording the time series: {t_scipy / t_record:.0f}x; "
          f"the API call: {t_scipy / t_api:.0f}x)")
    print(f"  wall time per RK step: copwalk {t_kernel / rk * 1e6:.2f} us, "
          f"solve_ivp {t_scipy / n_scipy_steps * 1e6:.1f} us; per RHS evaluation (copwalk, all included) "
          f"{t_kernel / sim.rhs_evaluations * 1e9:.0f} ns")
    print(f"  max |sdot_k(1) scipy / copwalk - 1| = {agree:.2e} (over {n} steps)")


if __name__ == "__main__":
    main()
