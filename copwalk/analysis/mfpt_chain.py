"""The MFPT chain's linear algebra on its transient block Q (copwalk.analysis.mfpt): the quasi-stationary
distribution and lambda_2, the expected steps to failure, reachability."""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

PI_FLOOR = 1e-13  # entries of the eigenvector below this (relative to its largest) are ARPACK's noise


def _reach(Q: scipy.sparse.csr_matrix, start: np.ndarray) -> np.ndarray:
    """The states from which ``start`` (boolean) can be reached through Q's positive entries."""
    A = (Q > 0).astype(np.int8)
    reach = start.copy()
    while True:
        new = reach | (A @ reach.astype(np.int8) > 0)
        if np.array_equal(new, reach):
            return reach
        reach = new


def _quasi_stationary(Q, p_fall) -> tuple[np.ndarray, float, float]:
    """(pi, lambda_2, MFPT): the left eigenvector of Q's largest eigenvalue, normalised to sum 1."""
    n = Q.shape[0]
    try:
        # the Perron root is the eigenvalue of largest real part ("LM" could pick -1 of a periodic class)
        # a fixed start vector: ARPACK's default is random, which leaves the last bits of pi (and of
        # the MFPT) to chance from run to run
        vals, vecs = scipy.sparse.linalg.eigs(Q.T.tocsc(), k=1, which="LR", tol=1e-14, maxiter=20 * n,
                                              v0=np.full(n, 1.0 / n))
        pi = np.abs(np.real(vecs[:, 0]))
        pi[pi < PI_FLOOR * pi.max()] = 0.0
    except scipy.sparse.linalg.ArpackNoConvergence:  # pragma: no cover: power iteration instead
        pi = np.full(n, 1.0 / n)
        for _ in range(100000):
            new = Q.T @ pi
            s = new.sum()
            if s == 0:
                break
            new /= s
            if np.max(np.abs(new - pi)) < 1e-15:
                pi = new
                break
            pi = new
    pi = pi / pi.sum()
    esc = float(pi @ p_fall)  # 1 - lambda_2, without the cancellation
    return pi, 1.0 - esc, (1.0 / esc if esc > 0 else math.inf)


def _expected_steps(Q, p_fall) -> np.ndarray:
    """(I - Q) m = 1 where failure is certain; inf where a non-failing class can be reached."""
    n = Q.shape[0]
    fails = _reach(Q, p_fall > 0)  # can reach a failure
    never = ~fails
    m = np.full(n, math.inf)
    doomed = ~_reach(Q, never) if never.any() else np.ones(n, bool)
    idx = np.flatnonzero(doomed)
    if idx.size:
        sub = Q[idx][:, idx]
        A = scipy.sparse.identity(idx.size, format="csc") - sub.tocsc()
        m[idx] = scipy.sparse.linalg.spsolve(A, np.ones(idx.size))
    return m


def _contiguous(ok: np.ndarray) -> bool:
    """Whether the surviving strata (``ok``) are one run of neighbours."""
    idx = np.flatnonzero(ok)
    return idx.size > 0 and idx[-1] - idx[0] + 1 == idx.size
