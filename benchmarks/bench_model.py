"""Cost of the biped model kernels (copwalk.core.biped): compilation, one dynamics evaluation, solver.

    python benchmarks/bench_model.py [--n 100000] [--repeat 5]

Prints a table:
  * numba compile time of each kernel on its first call in a fresh process whose NUMBA_CACHE_DIR is
    an empty temporary folder (so nothing is loaded from a cache), and the load time from that cache
    in a second fresh process;
  * one full single-support evaluation, dynamics_terms + cop_coefficients + cholesky_solve for ddq,
    inside a jitted loop (no Python call overhead) and as three calls from Python;
  * the hand-written cholesky_solve against np.linalg.solve (LAPACK) inside jitted loops, same run.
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

from copwalk import load_config
from copwalk.core import biped as core
from copwalk.model import pack_robot

Q_END = np.radians([5.73, 185.08, 40.43, 133.33, 25.81])
DQ_END = np.radians([3.57, 32.60, -61.60, 0.09, 29.50])

# Runs in a fresh interpreter: first call of each kernel, in an order where each kernel's own
# dependencies are already compiled, so each line is that kernel's own compile time.
_FIRST_CALLS = r"""
import json, time
t0 = time.perf_counter()
import numpy as np
from copwalk.core import biped as core
t_import = time.perf_counter() - t0
from copwalk import load_config
from copwalk.model import pack_robot
p = pack_robot(load_config().robot)
q = np.radians([5.73, 185.08, 40.43, 133.33, 25.81])
dq = np.radians([3.57, 32.60, -61.60, 0.09, 29.50])
out = {"import copwalk.core.biped": t_import}
def first(name, fun, *args):
    t = time.perf_counter()
    result = fun(*args)
    out[name] = time.perf_counter() - t
    return result
M, h, f, jac, quad = first("dynamics_terms", core.dynamics_terms, p, q, dq)
first("cop_coefficients", core.cop_coefficients, p, M, h, jac, quad)
first("cholesky_solve", core.cholesky_solve, M, -h)
first("forward_dynamics", core.forward_dynamics, p, q, dq, np.zeros(5))
first("cop_position", core.cop_position, p, q, dq, np.zeros(5))
first("mechanical_energy", core.mechanical_energy, p, q, dq)
first("impact_map", core.impact_map, p, q, dq)
print(json.dumps(out))
"""


def first_call_times(cache_dir: str) -> dict[str, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    done = subprocess.run(
        [sys.executable, "-c", _FIRST_CALLS], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


@njit
def _full_evaluations(p, q0, dq, torque, n):
    """n times: M, h, CoM terms; N0, Nl, h0, hl; ddq = M^-1 (Gamma - h). q varies to defeat hoisting."""
    q = q0.copy()
    acc = 0.0
    for i in range(n):
        q[4] = q0[4] + 1e-9 * (i % 7)
        M, h, f, jac, quad = core.dynamics_terms(p, q, dq)
        N0, Nl, h0, hl = core.cop_coefficients(p, M, h, jac, quad)
        ddq = core.cholesky_solve(M, torque - h)
        acc += ddq[0] + N0[1] + Nl[2] + h0 + hl + f[0]
    return acc


@njit
def _cholesky_loop(A, rhs0, n):
    rhs = rhs0.copy()
    acc = 0.0
    for i in range(n):
        rhs[0] = rhs0[0] + 1e-9 * (i % 7)
        acc += core.cholesky_solve(A, rhs)[0]
    return acc


@njit
def _lapack_loop(A, rhs0, n):
    rhs = rhs0.copy()
    acc = 0.0
    for i in range(n):
        rhs[0] = rhs0[0] + 1e-9 * (i % 7)
        acc += np.linalg.solve(A, rhs)[0]
    return acc


def best_time(fun, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t)
    return min(times)


def python_call_time(p, q, dq, torque, n: int, repeat: int) -> float:
    def run():
        for _ in range(n):
            M, h, f, jac, quad = core.dynamics_terms(p, q, dq)
            core.cop_coefficients(p, M, h, jac, quad)
            core.cholesky_solve(M, torque - h)

    return best_time(run, repeat) / n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="evaluations per jitted loop")
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs")
    args = parser.parse_args()
    n, repeat = args.n, args.repeat

    with tempfile.TemporaryDirectory(prefix="copwalk-numba-") as cache_dir:
        cold = first_call_times(cache_dir)  # compiles, fills the empty cache
        warm = first_call_times(cache_dir)  # loads from it

    p = pack_robot(load_config().robot)
    q, dq, torque = Q_END.copy(), 3.9 * DQ_END, np.linspace(-20.0, 20.0, 5)
    M = core.mass_matrix(p, q)
    rhs = torque - core.bias_forces(p, q, dq)

    # warm up (compiles the loops themselves), then time
    _full_evaluations(p, q, dq, torque, 10)
    _cholesky_loop(M, rhs, 10)
    _lapack_loop(M, rhs, 10)
    t_full = best_time(lambda: _full_evaluations(p, q, dq, torque, n), repeat) / n
    t_chol = best_time(lambda: _cholesky_loop(M, rhs, n), repeat) / n
    t_lapack = best_time(lambda: _lapack_loop(M, rhs, n), repeat) / n
    t_python = python_call_time(p, q, dq, torque, max(n // 10, 1), repeat)
    assert np.allclose(core.cholesky_solve(M, rhs), np.linalg.solve(M, rhs))

    print("numba compile time, first call in a fresh process (empty NUMBA_CACHE_DIR)")
    print(f"  {'kernel':28s} {'compile (s)':>12s} {'cache load (s)':>15s}")
    for name in cold:
        print(f"  {name:28s} {cold[name]:12.3f} {warm[name]:15.3f}")
    kernels = [k for k in cold if not k.startswith("import")]
    print(f"  {'total of the kernels':28s} {sum(cold[k] for k in kernels):12.3f} "
          f"{sum(warm[k] for k in kernels):15.3f}")
    print()
    print(f"one full dynamics evaluation (dynamics_terms + cop_coefficients + cholesky_solve), n = {n}")
    print(f"  {'inside a jitted loop':28s} {t_full * 1e6:9.3f} us")
    print(f"  {'three calls from Python':28s} {t_python * 1e6:9.3f} us  ({t_python / t_full:.0f}x)")
    print()
    print(f"5x5 SPD solve inside jitted loops, n = {n}")
    print(f"  {'cholesky_solve':28s} {t_chol * 1e9:9.1f} ns")
    print(f"  {'np.linalg.solve (LAPACK)':28s} {t_lapack * 1e9:9.1f} ns")
    print(f"  {'ratio cholesky / LAPACK':28s} {t_chol / t_lapack:9.3f}")


if __name__ == "__main__":
    main()
