"""Small dense solves on flat buffers (no allocation), and their allocating wrappers.

Hand-written because at 5 x 5 LAPACK's call overhead dominates (``benchmarks/bench_model.py``
measures it). The kernels are dtype-generic: the same code runs on float64 and, for complex-step
derivatives (:mod:`copwalk.analysis.sensitivity`), on complex128 buffers.
"""

from __future__ import annotations

import numpy as np

from copwalk.core.jit import kernel


@kernel
def spd_solve_into(n, A, ao, b, bo, x, xo, L, lo):
    """Solve A y = b for a symmetric positive-definite n x n A, by Cholesky.

    A is read row-major at ``A[ao:ao + n*n]``, b at ``b[bo:bo + n]``; y is written to
    ``x[xo:xo + n]``; ``L[lo:lo + n*n]`` is scratch for the factor. A non-positive pivot gives NaN
    (``np.sqrt`` of a negative number), which the integrator rejects like any non-finite step.
    """
    for i in range(n):
        for j in range(i + 1):
            acc = A[ao + n * i + j]
            for k in range(j):
                acc -= L[lo + n * i + k] * L[lo + n * j + k]
            if i == j:
                L[lo + (n + 1) * i] = np.sqrt(acc)
            else:
                L[lo + n * i + j] = acc / L[lo + (n + 1) * j]
    for i in range(n):  # forward substitution, y kept in x
        acc = b[bo + i]
        for k in range(i):
            acc -= L[lo + n * i + k] * x[xo + k]
        x[xo + i] = acc / L[lo + (n + 1) * i]
    for i in range(n - 1, -1, -1):  # back substitution with L^T
        acc = x[xo + i]
        for k in range(i + 1, n):
            acc -= L[lo + n * k + i] * x[xo + k]
        x[xo + i] = acc / L[lo + (n + 1) * i]


@kernel
def cholesky_solve(A, rhs):
    """Solve A x = rhs for a small symmetric positive-definite A (2-D), allocating the result."""
    n = A.shape[0]
    flat = np.empty(n * n, dtype=A.dtype)  # A carries the widest dtype (complex in complex-step runs)
    for i in range(n):
        for j in range(n):
            flat[n * i + j] = A[i, j]
    x = np.empty(n, dtype=A.dtype)
    L = np.zeros(n * n, dtype=A.dtype)
    spd_solve_into(n, flat, 0, rhs, 0, x, 0, L, 0)
    return x
