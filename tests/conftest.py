"""Shared fixtures: the paper's robot and its worked configurations (Djoudi & Chevallereau, Sect. 5)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from copwalk import load_config
from copwalk.problem.model import Biped

# no cold-cache compile notice in the command outputs that tests read (tests/test_compile.py turns it on)
os.environ.setdefault("COPWALK_COMPILE_NOTICE", "0")

# The paper's numeric vectors, in the order q = [q1, q2, q3, q4, q5] (docs/model.md for the reading).
# Session-scoped arrays are shared: tests must not modify them in place.
Q_END_DEG = (5.73, 185.08, 40.43, 133.33, 25.81)  # q^d(1), double support
DQ_END_DEG = (3.57, 32.60, -61.60, 0.09, 29.50)  # dq^d(1)/ds, deg per unit s
Q_MID_DEG = (19.97, 161.22, 42.51, 154.93, 17.72)  # q^d(0.5)


@pytest.fixture(scope="session")
def robot() -> Biped:
    """The controller's nominal model of the paper's biped (the packaged default config)."""
    return Biped.from_config(load_config())


@pytest.fixture(scope="session")
def q_end() -> np.ndarray:
    """q^d(1) in rad."""
    return np.radians(Q_END_DEG)


@pytest.fixture(scope="session")
def dq_end() -> np.ndarray:
    """dq^d(1)/ds in rad per unit s."""
    return np.radians(DQ_END_DEG)


@pytest.fixture(scope="session")
def q_mid() -> np.ndarray:
    """q^d(0.5) in rad."""
    return np.radians(Q_MID_DEG)


# ---- sweeps (tests/sweep, tests/storage, tests/cli) -----------------------------------------------


@pytest.fixture(scope="module")
def spec7(tmp_path_factory):
    """A 7 x 3 law-1 CoP grid (21 cells, 7 of them invalid)."""
    from copwalk.sweep import load_spec, warm
    from tests.helpers import POINCARE_SPEC, write_spec

    path = write_spec(tmp_path_factory.mktemp("spec"), POINCARE_SPEC % 7)
    spec = load_spec(path)
    warm(spec)
    return spec


@pytest.fixture(scope="module")
def serial7(spec7):
    from copwalk.sweep import run_sweep

    return run_sweep(spec7, chunk_size=1).result
