"""Push recovery: the largest impulse survived at each phase of a step on the cycle.

>>> from copwalk.analysis.push import push_curve
>>> curve = push_curve(load_config())         # law 1, phases s in [margin, 1 - margin]
>>> curve.phases, curve.forward, curve.backward  # N s survived, forward and backward

With ``push.duration`` d > 0 the same impulse I is a constant force I / d acting for d seconds from
the phase s through the plant's dynamics, the controller unaware of it (:mod:`copwalk.core.push_force`):
the bisection stays on I (N s), so that curves at different durations compare; the failures are
then those of the walk under the force (the reaction with the force, the CoP, the fall), no longer
the impulsive reaction's sign.

With ``path.toe_roll`` the walks are the contact-mode simulator's (copwalk.analysis.toe_push: an
impulse on the flat foot may turn it about its toe, one on the toe is the pivoting robot's jump, a
finite push's force acts in every contact mode); outcomes as the flat walks' (``heel_down`` beside
them; ``toe_stays`` is ``impossible_impact``).

The walk starts on the cycle (on the path at s = 0 with the reduced cycle's sdot(0); with a perfect
model this is the full-order cycle to 1e-8) and in its first step receives, at phase s, an impulse of
magnitude I on ``push.point`` (the hip or the torso's centre of mass) in the direction
(+-cos a, sin a), a = ``push.angle`` (:func:`copwalk.core.resets.apply_push`: the velocity jump
M^-1 J^T I with the stance foot held; an impulse the flat foot cannot take ends the run as
``took_off``). The push is *survived* when the walk then completes ``push.recovery_steps`` more steps.
For each s the largest survived I is found by bisection on the outcome between 0 and
``push.max_impulse`` to ``push.tolerance``; this assumes survival is monotone in I at fixed s (the
outcome just above the bound is stored, so a non-monotone case shows as an odd outcome). A bound equal
to ``max_impulse`` means the bracket was survived (``censored``).

Parallelism is injected (``map``, as in :mod:`copwalk.sweep.run`): one task per phase.
"""

from __future__ import annotations

import builtins
import math
from dataclasses import dataclass, field

import numpy as np

from copwalk.analysis.correction import correction_summary
from copwalk.config import Config, to_yaml
from copwalk.core import closed_loop as cl
from copwalk.core import hybrid as hy
from copwalk.core.resets import PUSH_HIP, PUSH_TORSO
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

DIRECTIONS = ("forward", "backward")


@dataclass(frozen=True)
class PushCurve:
    """Survivable impulse against the phase s, forward and backward (N s)."""

    law: int
    kvs: float
    point: str
    angle: float  # deg, upward positive
    phases: np.ndarray  # (n,) s of the push
    forward: np.ndarray  # (n,) N s, largest survived forward impulse
    backward: np.ndarray  # (n,) N s, largest survived backward impulse (a magnitude)
    forward_outcome: np.ndarray  # (n,) outcome code just above the bound (COMPLETED if censored)
    backward_outcome: np.ndarray
    forward_fail_step: np.ndarray  # (n,) 1-based step in which the run just above the bound failed (0: censored)
    backward_fail_step: np.ndarray
    max_impulse: float
    tolerance: float
    recovery_steps: int
    simulations: int
    config_yaml: str = field(default="", repr=False)

    def bound(self, direction: str) -> np.ndarray:
        return self.forward if direction == "forward" else self.backward

    @property
    def duration(self) -> float:
        """push.duration of the curve's config, s (0: an impulse); read from the stored config, so that
        files written before the key keep their layout."""
        import yaml

        push = (yaml.safe_load(self.config_yaml) or {}).get("push") or {} if self.config_yaml else {}
        return float(push.get("duration", 0.0))

    def summary(self) -> dict:
        out = {"law": self.law, "kvs": self.kvs, "point": self.point, "angle": self.angle,
               "phases": self.phases.tolist(), "simulations": self.simulations}
        if self.duration > 0.0:  # absent for an impulse, as before the key
            out["duration"] = self.duration
        for d in DIRECTIONS:
            b = self.bound(d)
            codes = getattr(self, f"{d}_outcome")
            out[d] = b.tolist()
            out[f"{d}_min"] = float(np.min(b))
            out[f"{d}_outcomes"] = [Outcome(int(c)).label for c in codes]
        out.update(correction_summary(self.config_yaml))  # nothing at the default
        return out


def _start_state(problem: Problem) -> np.ndarray:
    """On the path at s = 0 with the reduced cycle's sdot(0) (NoCycleError without a cycle)."""
    sdot0 = problem.cycle.fixed_point / problem.alpha
    q0, d1, _ = problem.reference.point(0.0)
    x0 = np.zeros(cl.N_X)
    x0[cl.X_Q : cl.X_Q + 5] = q0
    x0[cl.X_DQ : cl.X_DQ + 5] = d1 * sdot0
    x0[cl.X_SD] = sdot0
    return x0


def push_vector(s: float, ix: float, iz: float, point: str, duration: float = 0.0) -> np.ndarray:
    """The kernel's push array (copwalk.core.hybrid.PU_*) for a push in step 1 at phase s: the impulse
    (ix, iz) N s, at once (duration 0) or as the force (ix, iz) / duration for ``duration`` s."""
    push = np.zeros(hy.N_PU)
    push[hy.PU_STEP] = 1
    push[hy.PU_S] = s
    push[hy.PU_IX] = ix
    push[hy.PU_IZ] = iz
    push[hy.PU_POINT] = PUSH_TORSO if point == "torso" else PUSH_HIP
    push[hy.PU_COL] = 1e9
    push[hy.PU_FORCED] = 1e9
    push[hy.PU_DURATION] = duration
    return push


def pushed_walk(problem: Problem, x0: np.ndarray, s: float, impulse: float, sign: float) -> tuple[int, int]:
    """(outcome code, 1-based step where it ended) of 1 + recovery_steps steps with the push."""
    cfg = problem.config
    a = math.radians(cfg.push.angle)
    push = push_vector(s, sign * impulse * math.cos(a), impulse * math.sin(a), cfg.push.point, cfg.push.duration)
    n = 1 + cfg.push.recovery_steps
    sim = cfg.sim
    if getattr(cfg.path, "toe_roll", None) is not None:  # contact modes: copwalk.analysis.toe_push
        from copwalk.analysis.toe_contact import simulate_toe
        from copwalk.analysis.toe_push import outcome_code

        r = simulate_toe(problem, steps=n, x0=x0, push=push, t_max=sim.max_time)
        return outcome_code(r["outcome"]), int(r["step"])
    code, _, step, *_ = hy.simulate_steps(
        x0, 0.0, np.zeros(2), problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.closed_loop_lp,
        problem.ctrl, n, sim.rtol, sim.atol, sim.max_time, False, 0, np.zeros(n), problem.restart, push,
        *hy.tangent_work(0))
    return int(code), int(step)


def survivable(problem: Problem, x0: np.ndarray, s: float, sign: float) -> tuple[float, int, int, int]:
    """(largest survived impulse, outcome and step just above it, simulations) at phase s, by bisection."""
    p = problem.config.push
    runs = 0
    code, step = pushed_walk(problem, x0, s, p.max_impulse, sign)
    runs += 1
    if code == Outcome.COMPLETED:
        return p.max_impulse, int(code), 0, runs
    lo, hi = 0.0, p.max_impulse
    fail = (code, step)
    while hi - lo > p.tolerance:
        mid = 0.5 * (lo + hi)
        code, step = pushed_walk(problem, x0, s, mid, sign)
        runs += 1
        if code == Outcome.COMPLETED:
            lo = mid
        else:
            hi = mid
            fail = (code, step)
    return lo, int(fail[0]), int(fail[1]), runs


def _phase_task(task):
    """One phase (picklable, for a process pool): (index, [(bound, code, step)] per direction, runs)."""
    cfg, i, s = task
    problem = Problem.from_config(cfg)
    x0 = _start_state(problem)
    out, runs = [], 0
    for sign in (1.0, -1.0):
        b, code, step, n = survivable(problem, x0, s, sign)
        out.append((b, code, step))
        runs += n
    return i, out, runs


def phases_of(cfg: Config) -> np.ndarray:
    p = cfg.push
    return np.array([0.5]) if p.phases == 1 else np.linspace(p.margin, 1.0 - p.margin, p.phases)


def push_curve(cfg: Config, map=builtins.map) -> PushCurve:
    """The push-recovery curve of ``cfg`` (law, K_vs, push section); ``map`` runs the phases."""
    phases = phases_of(cfg)
    Problem.from_config(cfg)  # config errors and the cycle before any task runs
    n = len(phases)
    bound = np.zeros((2, n))
    codes = np.zeros((2, n), dtype=np.int64)
    steps = np.zeros((2, n), dtype=np.int64)
    total = 0
    for i, out, runs in map(_phase_task, [(cfg, i, float(s)) for i, s in enumerate(phases)]):
        total += runs
        for d in range(2):
            bound[d, i], codes[d, i], steps[d, i] = out[d]
    p = cfg.push
    return PushCurve(law=int(cfg.control.law), kvs=float(cfg.control.kvs), point=p.point, angle=float(p.angle),
                     phases=phases, forward=bound[0], backward=bound[1], forward_outcome=codes[0],
                     backward_outcome=codes[1], forward_fail_step=steps[0], backward_fail_step=steps[1],
                     max_impulse=float(p.max_impulse), tolerance=float(p.tolerance),
                     recovery_steps=int(p.recovery_steps), simulations=total, config_yaml=to_yaml(cfg))
