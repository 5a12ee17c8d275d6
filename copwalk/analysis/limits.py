"""Estimates of what a run will need (memory, disk), from its config alone, before anything is allocated.

The figures are upper estimates of the arrays the analyses allocate (docs/reliability.md: "Limits"),
compared by the commands with ``--max-memory`` (default :data:`DEFAULT_MAX_MEMORY`) and the free disk
space; a sweep's cell count with ``--max-cells`` (default :data:`DEFAULT_MAX_CELLS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from copwalk.core.step_table import N_T, N_TS
from copwalk.core.zd_table import N_COLS
from copwalk.core.zero_dynamics import N_RC

DEFAULT_MAX_MEMORY = 4 * 10**9  # bytes (4 GB)
DEFAULT_MAX_CELLS = 10**6
F8 = 8
BASE_BYTES = 2 * 10**6  # the problem, the reference path, small tables
REC_PER_STEP = 1024  # recorded points per step the simulation kernel reserves (core.hybrid)
REC_PER_SECOND = 4000  # recorded points per simulated second, well above the paper's runs (~1900)
REGION = 101 * 121  # admissible-region mask (analysis.poincare.admissible_region)


from copwalk.errors import LimitError as LimitExceeded  # noqa: E402  (exit code 2, one line)


@dataclass(frozen=True)
class Estimate:
    memory: int  # bytes of the arrays the run allocates at once
    disk: int  # bytes of its result file (an upper bound: before compression)
    what: str  # where the figure comes from, for the message

    def __add__(self, other: "Estimate") -> "Estimate":
        return Estimate(self.memory + other.memory, self.disk + other.disk, f"{self.what}, {other.what}")


def poincare(cfg) -> Estimate:
    """The reduced analysis: the zero-dynamics table, the phase curves, the return map, the region."""
    a = cfg.analysis
    rows = a.grid + 1
    table = rows * N_COLS * F8
    curves = a.phase_curves * rows * N_RC * F8
    step = 4 * rows * N_RC * F8  # one recorded step and its copies
    rmap = a.map_samples * 8 * F8
    memory = BASE_BYTES + 2 * table + 2 * curves + step + rmap + 9 * REGION * F8
    disk = 64 * 1024 + curves + a.map_samples * 3 * F8 + REGION + 2 * rows * 7 * F8
    return Estimate(memory, disk, f"analysis.grid {a.grid}, analysis.phase_curves {a.phase_curves}, "
                                  f"analysis.map_samples {a.map_samples}")


def simulate(cfg, steps: int | None = None, record: bool = True) -> Estimate:
    """The full-order run: the per-step table and (``record``) the time series, which end at sim.steps
    or sim.max_time, whichever comes first."""
    n = int(cfg.sim.steps if steps is None else steps)
    table = n * N_T * F8
    rows = 0
    if record:
        rows = min(REC_PER_STEP * n, max(REC_PER_STEP, math.ceil(REC_PER_SECOND * cfg.sim.max_time)))
    series = rows * N_TS * F8
    memory = BASE_BYTES + 3 * table + 3 * series  # the kernel's buffer (grown by doubling) and the copies
    disk = 64 * 1024 + table + series
    return Estimate(memory, disk, f"sim.steps {n}, sim.max_time {cfg.sim.max_time:g} s")


def check(estimate: Estimate, max_memory: int | None, option: str = "--max-memory") -> None:
    """Refuse an estimate above ``max_memory`` bytes (None: the default) with a one-line message."""
    limit = DEFAULT_MAX_MEMORY if max_memory is None else int(max_memory)
    if estimate.memory > limit:
        raise LimitExceeded(f"this run would need about {_human(estimate.memory)} of memory ({estimate.what}), "
                            f"above the limit of {_human(limit)}; raise it with {option} SIZE if you mean it")


def check_cells(n_cells: int, max_cells: int | None, shape) -> None:
    limit = DEFAULT_MAX_CELLS if max_cells is None else int(max_cells)
    if n_cells > limit:
        dims = " x ".join(str(k) for k in shape)
        raise LimitExceeded(f"the sweep has {n_cells:,} cells ({dims}), above the limit of {limit:,}; "
                            "raise it with --max-cells N if you mean it")


def _human(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB", "EB"):
        if abs(n) < 1000 or unit == "EB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} EB"  # pragma: no cover
