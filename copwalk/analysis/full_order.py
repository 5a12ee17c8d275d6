"""The full-order cycle's multipliers of a config, whichever plant it needs: copwalk.analysis.floquet's
(the numba loop) for a flat foot, copwalk.analysis.toe_monodromy's (the contact-mode simulator) with
path.toe_roll. What `copwalk poincare --full-order` calls."""

from __future__ import annotations

from copwalk.analysis.floquet import FD_STEP, RTOL, ATOL, FloquetResult, floquet
from copwalk.analysis.toe_monodromy import toe_floquet
from copwalk.problem import Problem


def full_order_floquet(cfg, method: str = "monodromy", fd_step: float = FD_STEP, rtol: float = RTOL,
                       atol: float = ATOL) -> FloquetResult:
    """floquet(cfg, ...) or, with path.toe_roll, toe_floquet (a ToeFloquetResult)."""
    problem = cfg if isinstance(cfg, Problem) else Problem.from_config(cfg)
    if getattr(problem.config.path, "toe_roll", None) is not None:
        return toe_floquet(problem, method, fd_step, rtol, atol)
    return floquet(problem, method, fd_step, rtol, atol)
