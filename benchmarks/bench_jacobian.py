"""Cost of the closed loop's exact Jacobian (copwalk.core.closed_loop_jacobian.rhs_jacobian) against its right-hand side.

    python benchmarks/bench_jacobian.py [--n 500] [--repeat 40] [--skip-compile]

Prints, per problem (law 1 and law 2, nominal and with the plant error of
configs/paper-model-error.yaml) and per kind of state (on the path, where every regularised power is
evaluated by its series; and 1e-3 off it, where they take pow()), the time of one call inside a
jitted loop over 64 states along s (no Python overhead; best of ``repeat``):

  * rhs(..., full=False), the inner Runge-Kutta stage, and rhs(..., full=True);
  * rhs(..., full=True) followed by rhs_jacobian, and the Jacobian alone (the difference);
  * the ratios of the Jacobian alone, and of rhs(full=True) + Jacobian, to one rhs(full=False).

and (unless --skip-compile) the compile time of rhs and of rhs_jacobian on a first call in a fresh
process with an empty NUMBA_CACHE_DIR. No timed asserts.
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
from numba import njit

_FIRST_CALLS = r"""
import json, time
import numpy as np
from copwalk.config import load_config
from copwalk.problem import Problem
from copwalk.core import closed_loop as cl
from copwalk.core import closed_loop_jacobian as clj
p = Problem.from_config(load_config("configs/paper-model-error.yaml"))
q, d1, _ = p.reference.point(0.3)
x = np.zeros(cl.N_X); x[:5] = q; x[5:10] = d1; x[10] = 0.3; x[11] = 1.0
a = (p.pc, p.pp, p.reference.coeffs, p.cop, p.lp, p.ctrl, -1)
out = {}
t = time.perf_counter(); cl.closed_loop(x, *a); out["closed_loop (rhs)"] = time.perf_counter() - t
t = time.perf_counter(); clj.closed_loop_jacobian(x, *a)
out["closed_loop_jacobian (rhs_jacobian + model_jacobian)"] = time.perf_counter() - t
print(json.dumps(out))
"""


def first_call_times(cache_dir: str) -> dict[str, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    done = subprocess.run([sys.executable, "-c", _FIRST_CALLS], env=env, capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _kernels():
    from copwalk.core.closed_loop import N_AUX, N_X, W_SIZE, rhs
    from copwalk.core.closed_loop_jacobian import rhs_jacobian

    @njit
    def loop_rhs(X, n, full, pc, pp, coeffs, cop, lp, ctrl, mode, law):
        dx = np.empty(N_X)
        aux = np.empty(N_AUX)
        w = np.zeros(W_SIZE)
        acc = 0.0
        for _ in range(n):
            for k in range(X.shape[0]):
                rhs(X[k], dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, full, mode, law)
                acc += dx[6] + dx[11]
        return acc

    @njit
    def loop_jac(X, n, pc, pp, coeffs, cop, lp, ctrl, mode, law):
        dx = np.empty(N_X)
        aux = np.empty(N_AUX)
        w = np.zeros(W_SIZE)
        jac = np.empty((6, 12))
        grads = np.empty((3, 12))
        acc = 0.0
        for _ in range(n):
            for k in range(X.shape[0]):
                rhs(X[k], dx, aux, pc, pp, coeffs, cop, lp, ctrl, w, True, mode, law)
                rhs_jacobian(X[k], aux, pc, pp, coeffs, cop, lp, ctrl, w, mode, jac, grads, law)
                acc += dx[6] + jac[0, 0] + jac[5, 11]
        return acc

    return loop_rhs, loop_jac


def states(problem, off: float, n: int = 64) -> np.ndarray:
    from copwalk.core import closed_loop as cl

    rng = np.random.default_rng(0)
    X = np.zeros((n, cl.N_X))
    for k, s in enumerate(np.linspace(0.02, 0.98, n)):
        sd = 2.4
        q, d1, _ = problem.reference.point(s)
        X[k, :5], X[k, 5:10], X[k, cl.X_S], X[k, cl.X_SD] = q, d1 * sd, s, sd
        X[k, :10] += off * rng.choice([-1.0, 1.0], 10)
    return X


def best_ns(funs, calls: int, repeat: int) -> list[float]:
    """Best time per call of each function, the functions interleaved (so that a noisy moment of the
    machine does not favour one of them)."""
    best = [np.inf] * len(funs)
    for _ in range(repeat):
        for i, fun in enumerate(funs):
            t = time.perf_counter()
            fun()
            best[i] = min(best[i], time.perf_counter() - t)
    return [b / calls * 1e9 for b in best]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=500, help="passes over the 64 states per timing")
    parser.add_argument("--repeat", type=int, default=40, help="best of this many timings")
    parser.add_argument("--skip-compile", action="store_true", help="do not measure the cold compile time")
    args = parser.parse_args()

    if not args.skip_compile:
        with tempfile.TemporaryDirectory(prefix="copwalk-numba-") as cache_dir:
            cold = first_call_times(cache_dir)
        print("compile time, first call in a fresh process (empty NUMBA_CACHE_DIR; the second includes only")
        print("what the first did not compile)")
        for name, sec in cold.items():
            print(f"  {name:56s} {sec:7.2f} s")
        print()

    from copwalk.config import load_config
    from copwalk.core.cl_laws import tag_of
    from copwalk.core.laws import MODE_NATURAL
    from copwalk.problem import Problem

    loop_rhs, loop_jac = _kernels()
    problems = {
        "law 1, nominal": Problem.from_config(load_config()),
        "law 1, plant error": Problem.from_config(load_config("configs/paper-model-error.yaml")),
        "law 2, nominal": Problem.from_config(load_config(None, ["control.law=2"])),
        "law 2, plant error": Problem.from_config(load_config("configs/paper-model-error.yaml", ["control.law=2"])),
    }
    print(f"ns per call, jitted loop over 64 states x {args.n}, best of {args.repeat}")
    print(f"  {'problem':20s} {'states':11s} {'rhs(F)':>8s} {'rhs(T)':>8s} {'rhs(T)+J':>9s} {'J':>7s} "
          f"{'J/rhs(F)':>9s} {'(rhs(T)+J)/rhs(F)':>18s}")
    for name, pr in problems.items():
        a = (pr.pc, pr.pp, pr.reference.coeffs, pr.cop, pr.lp, pr.ctrl, MODE_NATURAL, tag_of(pr.lp))
        for label, off in (("on path", 0.0), ("1e-3 off", 1e-3)):
            X = states(pr, off)
            calls = X.shape[0] * args.n
            loop_rhs(X, 1, False, *a)
            loop_rhs(X, 1, True, *a)
            loop_jac(X, 1, *a)
            funs = (lambda: loop_rhs(X, args.n, False, *a), lambda: loop_rhs(X, args.n, True, *a),
                    lambda: loop_jac(X, args.n, *a))
            t_f, t_t, t_j = best_ns(funs, calls, args.repeat)
            print(f"  {name:20s} {label:11s} {t_f:8.0f} {t_t:8.0f} {t_j:9.0f} {t_j - t_t:7.0f} "
                  f"{(t_j - t_t) / t_f:9.2f} {t_j / t_f:18.2f}")


if __name__ == "__main__":
    main()
