"""The one results vocabulary: how a step, a simulation, an analysis or a sweep cell ended.

Failure is data, not an exception: every result carries an :class:`Outcome`. The first codes mirror
the integers returned by the jitted kernels (:mod:`copwalk.core.status`); the others are outcomes of
the analyses built on them. A sweep cell type declares which outcomes it can end with, and its
labels in the result file are those outcomes' :attr:`Outcome.label`.
"""

from __future__ import annotations

from enum import IntEnum

from copwalk.core import status as _s


class Outcome(IntEnum):
    # kernel outcomes (copwalk.core.status)
    COMPLETED = _s.COMPLETED
    FELL_BACK = _s.FELL_BACK
    TOOK_OFF = _s.TOOK_OFF
    COP_OUTSIDE = _s.COP_OUTSIDE
    SINGULAR = _s.SINGULAR
    SCUFF = _s.SCUFF
    MAX_TIME = _s.MAX_TIME
    GUARD_MISSED = _s.GUARD_MISSED
    NOT_FINITE = _s.NOT_FINITE
    # outcomes of the analyses
    NO_CYCLE = _s.NO_CYCLE
    SLIPPED = _s.SLIPPED
    IMPOSSIBLE_IMPACT = _s.IMPOSSIBLE_IMPACT
    STUBBED = _s.STUBBED
    HEEL_DOWN = _s.HEEL_DOWN  # the toe roll's contact-mode simulator (copwalk.analysis.toe_contact)
    # outcomes of the analyses (from 20: 10-19 are the kernels'; files store the label beside the code)
    CYCLE = 20
    NO_STEP = 21
    CONVERGED = 22
    WALKING = 23
    INVALID = 24
    ERROR = 25
    UNSTABLE = 26
    OPTIMAL = 27  # copwalk optimize: a feasible optimum, passed the full-order check
    UNVERIFIED = 28  # a feasible optimum that failed the full-order check
    INFEASIBLE = 29  # no start ended feasible

    @property
    def label(self) -> str:
        return self.name.lower()

    @property
    def message(self) -> str:
        return _MESSAGES[self]

    @classmethod
    def from_label(cls, label: str) -> "Outcome":
        return cls[label.upper()]


# the ways a walking step or run can fail (the kernels' failure codes)
FAILURES = (Outcome.FELL_BACK, Outcome.TOOK_OFF, Outcome.COP_OUTSIDE, Outcome.SINGULAR, Outcome.SCUFF,
            Outcome.MAX_TIME, Outcome.GUARD_MISSED, Outcome.NOT_FINITE)
# the failures of the plant's contact limits (terrain.friction, the ground's geometry); apart from FAILURES,
# and after NO_CYCLE in every list, so that the sweep cells' stored codes of the older outcomes do not move
CONTACT_FAILURES = (Outcome.SLIPPED, Outcome.IMPOSSIBLE_IMPACT, Outcome.STUBBED)
# how a full-order simulation can end
SIMULATION = (Outcome.COMPLETED, *FAILURES, Outcome.NO_CYCLE, *CONTACT_FAILURES)
# outcomes that are not a result of the analysis (a cell that could not be run)
NOT_RUN = (Outcome.INVALID, Outcome.ERROR)

_MESSAGES = {
    Outcome.COMPLETED: "completed",
    Outcome.FELL_BACK: "fell back (sdot reached 0)",
    Outcome.TOOK_OFF: "took off (normal ground reaction R_z <= 0)",
    Outcome.COP_OUTSIDE: "CoP left the foot (the stance foot would rotate)",
    Outcome.SINGULAR: "singular time-scaling denominator",
    Outcome.SCUFF: "swing foot touched the stance foothold's level short of the next foothold",
    Outcome.SLIPPED: "the stance foot slipped (|R_x| > mu R_z, terrain.friction)",
    Outcome.IMPOSSIBLE_IMPACT: "impossible landing (normal impulse <= 0 or tangential impulse > mu x normal)",
    Outcome.STUBBED: "the swing foot struck the face of a step",
    Outcome.HEEL_DOWN: "toe roll: the stance heel came back down (q_f back to 0)",
    Outcome.MAX_TIME: "simulated time limit reached",
    Outcome.GUARD_MISSED: "the step ended without the impact being detected",
    Outcome.NOT_FINITE: "numerical failure (non-finite state or step size underflow)",
    Outcome.NO_CYCLE: "no cyclic gait of the reduced model to start from (sim.speed_factor scales it)",
    Outcome.CYCLE: "a cyclic gait exists",
    Outcome.NO_STEP: "no step completes for any sdot(0) scanned",
    Outcome.CONVERGED: "walked and converged to the reduced cycle",
    Outcome.WALKING: "walked every step without converging to the reduced cycle",
    Outcome.INVALID: "invalid configuration",
    Outcome.ERROR: "the analysis raised an exception",
    Outcome.UNSTABLE: "the cycle is unstable (a multiplier of modulus >= 1): no stationary response",
    Outcome.OPTIMAL: "a feasible optimum that passed the full-order check",
    Outcome.UNVERIFIED: "a feasible optimum of the reduced model that failed the full-order check",
    Outcome.INFEASIBLE: "no start of the optimisation ended feasible",
}


class NoCycleError(Exception):
    """An analysis needs the reduced model's cyclic gait (law 2's cyclic target, the start of a
    simulation) and there is none: the outcome is :attr:`Outcome.NO_CYCLE`."""

    outcome = Outcome.NO_CYCLE
