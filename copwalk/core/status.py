"""Integer outcome codes shared by every kernel; :class:`copwalk.outcomes.Outcome` mirrors them."""

COMPLETED = 0  # step (or run) ended normally
FELL_BACK = 1  # sdot reached 0: the robot falls backwards
TOOK_OFF = 2  # normal ground reaction R_z <= 0
COP_OUTSIDE = 3  # CoP left [-l_min, l_max]: the stance foot rotates
SINGULAR = 4  # time-scaling denominator of eq. (22)/(29) vanished
SCUFF = 5  # swing foot touched the ground before the end of the step
MAX_TIME = 6  # simulated time limit reached
GUARD_MISSED = 7  # the step ended (s >= 1 overshoot) without the impact guard being found
NOT_FINITE = 8  # the integrator produced NaN/inf or the step size underflowed
NO_CYCLE = 9  # the reduced model has no cyclic gait to start a simulation from (sim.speed_factor)
SLIPPED = 10  # the stance foot left the friction cone |R_x| <= mu R_z (terrain.friction)
IMPOSSIBLE_IMPACT = 11  # the landing impulse has I_z <= 0 or leaves the friction cone
STUBBED = 12  # the swing foot's sole struck a step's face (copwalk.core.footing)
HEEL_DOWN = 13  # toe rotation: the stance heel came back down (q_f back to 0)

# internal codes of the hybrid loop (copwalk.core.hybrid), never returned to Python
CONTINUE = -1  # no outcome yet: the step goes on
IMPACT = -2  # the step ended at its impact (the run continues with the next step, or completes)
SECTION = -3  # the run ended at the push's phase with PU_STOP (a Poincare section): completed
# why copwalk.core.hybrid.advance_to_event returned to the driver
AT_EVENT = 0  # a guard crossed on the accepted step (located)
NO_STEP = 1  # no step accepted: the step size underflowed or the step budget is spent
AT_MAX_TIME = 2  # the accepted step reached the time limit
RECORD_FULL = 3  # the accepted point is to be recorded and the buffer is full: the driver grows it
