"""Cost of the biped model kernels (copwalk.core.biped, core.linalg): compilation, one evaluation, solver.

    python benchmarks/bench_model.py [--n 100000] [--repeat 5]

Prints a table:
  * numba compile time of each kernel on its first call in a fresh process whose NUMBA_CACHE_DIR is
    an empty temporary folder (so nothing is loaded from a cache), and the load time from that cache
    in a second fresh process. The buffer kernels come first (``model_terms``, the one kernel of every
    single-support term; ``cop_coefficients_into``; ``spd_solve_into``), then the allocating wrappers
    over them, so each line is that kernel's own compile time. The robot vector is packed by
    ``copwalk.problem.model.pack_robot`` (what ``Problem.from_config(cfg).pc`` holds), not by a
    ``Problem``, whose path checks would compile ``model_terms`` before it is timed;
  * one full single-support evaluation (M, h and the CoM terms; N0, Nl, h0, hl of eq. 11; ddq =
    M^-1 (Gamma - h)) inside a jitted loop, with the buffer kernels the closed loop uses
    (``model_terms`` + ``cop_coefficients_into`` + ``spd_solve_into``, no allocation) and with their
    allocating wrappers (``dynamics_terms`` + ``cop_coefficients`` + ``cholesky_solve``, the 0.1
    benchmark's loop); and the wrappers as three calls from Python;
  * the hand-written Cholesky solve (``spd_solve_into`` on flat buffers, and its allocating wrapper
    ``cholesky_solve``) against np.linalg.solve (LAPACK) inside jitted loops, same run.

Ported from copwalk 0.1: there ``dynamics_terms`` was itself a kernel (with ``mass_matrix``,
``bias_forces``, ``com_terms`` ... as separate twin kernels of the same formulas) and
``cholesky_solve`` lived in ``copwalk.core.biped``. Those twins no longer exist: every term comes
from ``model_terms`` and the 0.1 names are thin allocating wrappers around it, so the table times
the buffer kernels and the wrappers instead. ``impact_map`` is now in ``copwalk.core.impact``.
No asserts of timing (one check that the solvers agree).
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
from copwalk.core.linalg import cholesky_solve, spd_solve_into
from copwalk.problem import Problem

Q_END = np.radians([5.73, 185.08, 40.43, 133.33, 25.81])
DQ_END = np.radians([3.57, 32.60, -61.60, 0.09, 29.50])

# Runs in a fresh interpreter: first call of each kernel, in an order where each kernel's own
# dependencies are already compiled, so each line is that kernel's own compile time.
_FIRST_CALLS = r"""
import json, time
t0 = time.perf_counter()
import numpy as np
from copwalk.core import biped as core
from copwalk.core import linalg, impact
t_import = time.perf_counter() - t0
from copwalk import load_config
from copwalk.problem.model import pack_robot
p = pack_robot(load_config().robot)
q = np.radians([5.73, 185.08, 40.43, 133.33, 25.81])
dq = np.radians([3.57, 32.60, -61.60, 0.09, 29.50])
x = np.concatenate([q, dq])
w = np.empty(core.TB_SIZE)
c = np.empty(12)
out = {"import copwalk.core.biped, linalg, impact": t_import}
def first(name, fun, *args):
    t = time.perf_counter()
    result = fun(*args)
    out[name] = time.perf_counter() - t
    return result
first("model_terms", core.model_terms, p, x, 0, w, 0)
first("cop_coefficients_into", core.cop_coefficients_into, p, w, 0, c, 0)
first("spd_solve_into", linalg.spd_solve_into, 5, w[core.TB_M:core.TB_M + 25].copy(), 0,
      -w[core.TB_H:core.TB_H + 5], 0, np.empty(5), 0, np.empty(25), 0)
M, h, f, jac, quad = first("dynamics_terms (wrapper)", core.dynamics_terms, p, q, dq)
first("cop_coefficients (wrapper)", core.cop_coefficients, p, M, h, jac, quad)
first("cholesky_solve (wrapper)", linalg.cholesky_solve, M, -h)
first("forward_dynamics", core.forward_dynamics, p, q, dq, np.zeros(5))
first("cop_position", core.cop_position, p, q, dq, np.zeros(5))
first("mechanical_energy", core.mechanical_energy, p, q, dq)
first("impact.impact_map", impact.impact_map, p, q, dq)
print(json.dumps(out))
"""


def first_call_times(cache_dir: str) -> dict[str, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    done = subprocess.run(
        [sys.executable, "-c", _FIRST_CALLS], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


@njit
def _buffer_evaluations(p, q0, dq, torque, n):
    """n times, into buffers: M, h, CoM terms; N0, Nl, h0, hl; ddq = M^-1 (Gamma - h). q varies to
    defeat hoisting."""
    x = np.empty(10)
    for i in range(5):
        x[i] = q0[i]
        x[5 + i] = dq[i]
    w = np.empty(core.TB_SIZE)
    c = np.empty(12)
    b = np.empty(5)
    ddq = np.empty(5)
    L = np.empty(25)
    acc = 0.0
    for i in range(n):
        x[4] = q0[4] + 1e-9 * (i % 7)
        core.model_terms(p, x, 0, w, 0)
        core.cop_coefficients_into(p, w, 0, c, 0)
        for k in range(5):
            b[k] = torque[k] - w[core.TB_H + k]
        spd_solve_into(5, w, core.TB_M, b, 0, ddq, 0, L, 0)
        acc += ddq[0] + c[1] + c[7] + c[10] + c[11] + w[core.TB_F]
    return acc


@njit
def _wrapper_evaluations(p, q0, dq, torque, n):
    """The same with the allocating wrappers (the 0.1 benchmark's loop)."""
    q = q0.copy()
    acc = 0.0
    for i in range(n):
        q[4] = q0[4] + 1e-9 * (i % 7)
        M, h, f, jac, quad = core.dynamics_terms(p, q, dq)
        N0, Nl, h0, hl = core.cop_coefficients(p, M, h, jac, quad)
        ddq = cholesky_solve(M, torque - h)
        acc += ddq[0] + N0[1] + Nl[2] + h0 + hl + f[0]
    return acc


@njit
def _spd_into_loop(A, rhs0, n):
    flat = np.empty(25)
    for i in range(5):
        for j in range(5):
            flat[5 * i + j] = A[i, j]
    rhs = rhs0.copy()
    x = np.empty(5)
    L = np.empty(25)
    acc = 0.0
    for i in range(n):
        rhs[0] = rhs0[0] + 1e-9 * (i % 7)
        spd_solve_into(5, flat, 0, rhs, 0, x, 0, L, 0)
        acc += x[0]
    return acc


@njit
def _cholesky_loop(A, rhs0, n):
    rhs = rhs0.copy()
    acc = 0.0
    for i in range(n):
        rhs[0] = rhs0[0] + 1e-9 * (i % 7)
        acc += cholesky_solve(A, rhs)[0]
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
            cholesky_solve(M, torque - h)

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

    p = Problem.from_config(load_config()).pc
    q, dq, torque = Q_END.copy(), 3.9 * DQ_END, np.linspace(-20.0, 20.0, 5)
    M = core.mass_matrix(p, q)
    rhs = torque - core.bias_forces(p, q, dq)

    # warm up (compiles the loops themselves), then time
    _buffer_evaluations(p, q, dq, torque, 10)
    _wrapper_evaluations(p, q, dq, torque, 10)
    _spd_into_loop(M, rhs, 10)
    _cholesky_loop(M, rhs, 10)
    _lapack_loop(M, rhs, 10)
    t_buf = best_time(lambda: _buffer_evaluations(p, q, dq, torque, n), repeat) / n
    t_wrap = best_time(lambda: _wrapper_evaluations(p, q, dq, torque, n), repeat) / n
    t_into = best_time(lambda: _spd_into_loop(M, rhs, n), repeat) / n
    t_chol = best_time(lambda: _cholesky_loop(M, rhs, n), repeat) / n
    t_lapack = best_time(lambda: _lapack_loop(M, rhs, n), repeat) / n
    t_python = python_call_time(p, q, dq, torque, max(n // 10, 1), repeat)
    assert np.allclose(cholesky_solve(M, rhs), np.linalg.solve(M, rhs))
    assert np.isclose(_buffer_evaluations(p, q, dq, torque, 7), _wrapper_evaluations(p, q, dq, torque, 7))

    print("numba compile time, first call in a fresh process (empty NUMBA_CACHE_DIR)")
    print(f"  {'kernel':42s} {'compile (s)':>12s} {'cache load (s)':>15s}")
    for name in cold:
        print(f"  {name:42s} {cold[name]:12.3f} {warm[name]:15.3f}")
    kernels = [k for k in cold if not k.startswith("import")]
    print(f"  {'total of the kernels':42s} {sum(cold[k] for k in kernels):12.3f} "
          f"{sum(warm[k] for k in kernels):15.3f}")
    print()
    print(f"one full dynamics evaluation (M, h, CoM terms; N0, Nl, h0, hl; ddq), n = {n}")
    print(f"  {'jitted loop, buffer kernels':42s} {t_buf * 1e6:9.3f} us  (model_terms + cop_coefficients_into"
          " + spd_solve_into)")
    print(f"  {'jitted loop, allocating wrappers':42s} {t_wrap * 1e6:9.3f} us  ({t_wrap / t_buf:.2f}x; "
          "dynamics_terms + cop_coefficients + cholesky_solve)")
    print(f"  {'the wrappers as three calls from Python':42s} {t_python * 1e6:9.3f} us  ({t_python / t_buf:.0f}x)")
    print()
    print(f"5x5 SPD solve inside jitted loops, n = {n}")
    print(f"  {'spd_solve_into (flat buffers)':42s} {t_into * 1e9:9.1f} ns")
    print(f"  {'cholesky_solve (allocating wrapper)':42s} {t_chol * 1e9:9.1f} ns")
    print(f"  {'np.linalg.solve (LAPACK)':42s} {t_lapack * 1e9:9.1f} ns")
    print(f"  {'ratio spd_solve_into / LAPACK':42s} {t_into / t_lapack:9.3f}")
    print(f"  {'ratio cholesky_solve / LAPACK':42s} {t_chol / t_lapack:9.3f}")


if __name__ == "__main__":
    main()
