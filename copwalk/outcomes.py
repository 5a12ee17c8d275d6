"""Outcomes of a step, a simulation or a sweep cell: failure is data, not an exception."""

from __future__ import annotations

from enum import IntEnum

from copwalk.core import status as _s


class Outcome(IntEnum):
    """Mirror of the integer codes returned by the jitted kernels (``copwalk.core.status``)."""

    COMPLETED = _s.COMPLETED
    FELL_BACK = _s.FELL_BACK
    TOOK_OFF = _s.TOOK_OFF
    COP_OUTSIDE = _s.COP_OUTSIDE
    SINGULAR = _s.SINGULAR
    SCUFF = _s.SCUFF
    MAX_TIME = _s.MAX_TIME
    GUARD_MISSED = _s.GUARD_MISSED
    NOT_FINITE = _s.NOT_FINITE
    NO_CYCLE = _s.NO_CYCLE

    @property
    def label(self) -> str:
        return self.name.lower()

    @property
    def message(self) -> str:
        return _MESSAGES[self]


_MESSAGES = {
    Outcome.COMPLETED: "completed",
    Outcome.FELL_BACK: "fell back (sdot reached 0)",
    Outcome.TOOK_OFF: "took off (normal ground reaction R_z <= 0)",
    Outcome.COP_OUTSIDE: "CoP left the foot (the stance foot would rotate)",
    Outcome.SINGULAR: "singular time-scaling denominator",
    Outcome.SCUFF: "swing foot touched the ground before the end of the step",
    Outcome.MAX_TIME: "simulated time limit reached",
    Outcome.GUARD_MISSED: "the step ended without the impact being detected",
    Outcome.NOT_FINITE: "numerical failure (non-finite state or step size underflow)",
    Outcome.NO_CYCLE: "no cyclic gait of the reduced model to start from (sim.speed_factor scales it)",
}
