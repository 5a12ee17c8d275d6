"""Sub-phases of single support: the kinds a step is made of, in order along s (``path.toe_roll``).

Single support is a sequence of registered sub-phase kinds, each on an interval of s: today's is one
:class:`FlatFoot` on [0, 1]; with ``path.toe_roll`` a :class:`FlatFoot` on [0, s_r) then a
:class:`ToeRoll` on [s_r, 1] (docs/toe-rotation.md). :func:`single_support` gives the sequence.

How to add a sub-phase kind (the contract; :func:`register` refuses a kind without each hook):

1. subclass :class:`PhaseKind` with its ``name``, ``keys`` (the ``path.toe_roll`` keys it reads, or
   none) and ``code`` (the value of the zero-dynamics table's phase column,
   :data:`copwalk.core.zd_table.C_PHASE`, that the kernels read: what places the CoP there), and
   implement :meth:`PhaseKind.foot_angle` (q_f^d(s), rad, for the model and the stick figures),
   :meth:`PhaseKind.cop_at` ("law": the control law places the CoP; "toe": it is at the toe whatever
   the law), :meth:`PhaseKind.land` (the end pose q^d(1) the path is built through, from the given
   one) and :meth:`PhaseKind.describe`;
2. :func:`register` an instance;
3. its kernels' rows in :mod:`copwalk.core.zd_table` (``table_row``) under its code.

Nothing else branches on a sub-phase: :func:`phase_of` refuses an unknown name.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from copwalk.core import biped as core
from copwalk.core.toe import PHASE_FLAT, PHASE_TOE
from copwalk.problem.paths import PathError
from copwalk.registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from copwalk.config import PathConfig


class PhaseKind:
    """One kind of sub-phase of single support. Subclasses set ``name``, ``keys``, ``code`` and
    implement the hooks."""

    name: str = ""
    keys: tuple[str, ...] = ()
    code: float = -1.0  # the table's phase column (copwalk.core.toe.PHASE_*)

    def foot_angle(self, p: np.ndarray, path: "PathConfig", s: np.ndarray) -> np.ndarray:
        """q_f^d at each s of the sub-phase (rad, (len(s), 4): value and three s-derivatives)."""
        raise NotImplementedError(f"phase {self.name!r} does not implement foot_angle")

    def cop_at(self) -> str:
        """Who places the CoP: "law" (the control law) or "toe" (the toe, whatever the law)."""
        raise NotImplementedError(f"phase {self.name!r} does not implement cop_at")

    def land(self, p: np.ndarray, path: "PathConfig", q_end: np.ndarray) -> tuple[np.ndarray, str]:
        """The end pose q^d(1) (rad, p's dtype) the path is built through when this sub-phase ends the
        step, from the given ``q_end``; and a note of what changed ("" if nothing)."""
        raise NotImplementedError(f"phase {self.name!r} does not implement land")

    def describe(self, path: "PathConfig") -> str:
        raise NotImplementedError(f"phase {self.name!r} does not implement describe")


PHASES: Registry = Registry("phase")  # name -> PhaseKind


def register(kind: PhaseKind) -> PhaseKind:
    for hook in ("foot_angle", "cop_at", "land", "describe"):
        if getattr(type(kind), hook) is getattr(PhaseKind, hook):
            raise TypeError(f"phase {kind.name!r} does not implement {hook}")
    if not kind.name:
        raise TypeError(f"{type(kind).__name__}: a phase needs a name")
    if kind.code < 0:
        raise TypeError(f"phase {kind.name!r}: a phase needs its table code")
    return PHASES.register(kind.name, kind)


def phase_of(name: str) -> PhaseKind:
    """The registered sub-phase ``name``; an unknown one is an error, never another kind."""
    if name not in PHASES:
        raise PathError("path.toe_roll", f"no sub-phase {name!r} (known: {', '.join(PHASES)})")
    return PHASES[name]


class SubPhase(NamedTuple):
    kind: PhaseKind
    start: float  # s where it begins
    end: float  # s where it ends


def single_support(path: "PathConfig") -> tuple[SubPhase, ...]:
    """The sub-phases of a step of ``path``, in order along s."""
    toe = getattr(path, "toe_roll", None)
    if toe is None:
        return (SubPhase(phase_of(FLAT), 0.0, 1.0),)
    s_r = float(np.real(toe.start))  # real: a complex start (the optimiser's complex step) moves the rows, not this
    return (SubPhase(phase_of(FLAT), 0.0, s_r), SubPhase(phase_of(TOE), s_r, 1.0))


def last(path: "PathConfig") -> PhaseKind:
    """The sub-phase the step ends in (the impact happens in it)."""
    return single_support(path)[-1].kind


def pack(p: np.ndarray, path: "PathConfig") -> np.ndarray:
    """``p`` with the toe roll's s_r and q_f^d(1) (copwalk.core.biped.P_TOE_*) of ``path`` (a copy;
    zeros, the foot flat all step, without it)."""
    toe = getattr(path, "toe_roll", None)
    if toe is None:
        return p
    p = p.copy()
    p[core.P_TOE_START] = toe.start
    p[core.P_TOE_ANGLE] = toe.angle * (math.pi / 180.0)
    return p


def boundaries(path: "PathConfig") -> np.ndarray:
    """Interior s where one sub-phase gives way to the next (interval ends of the zero dynamics' grid)."""
    return np.array([sp.start for sp in single_support(path)[1:]], dtype=float)


def ankle_shift(p: np.ndarray, qf) -> tuple[object, object]:
    """The stance ankle's displacement from its flat-foot place with the foot at angle ``qf`` about the
    toe: (a_x + l_max, a_z - h_p) (copwalk.core.toe.foot_vector)."""
    lmax, hp = p[core.P_LMAX], p[core.P_HP]
    return -lmax * np.cos(qf) + hp * np.sin(qf) + lmax, lmax * np.sin(qf) + hp * np.cos(qf) - hp


# ---- the registered kinds -------------------------------------------------------------------------
FLAT = "flat_foot"
TOE = "toe_roll"


class FlatFoot(PhaseKind):
    """The paper's single support: the stance foot flat, the CoP where the law puts it."""

    name = FLAT
    code = PHASE_FLAT

    def foot_angle(self, p, path, s):
        return np.zeros((np.size(s), 4), dtype=p.dtype)

    def cop_at(self):
        return "law"

    def land(self, p, path, q_end):
        return q_end, ""

    def describe(self, path):
        return "foot flat"


class ToeRoll(PhaseKind):
    """The stance foot rotating about its toe, q_f^d = angle x^2 (3 - 2x), x = (s - s_r) / (1 - s_r)
    (copwalk.core.toe), the CoP at the toe. The step ends in it: the end pose is rebuilt so that the
    swing sole lands at ground height with the stance foot at q_f^d(1) (:meth:`land`)."""

    name = TOE
    keys = ("start", "angle")
    code = PHASE_TOE

    def foot_angle(self, p, path, s):
        from copwalk.core.toe import foot_angle

        pp = pack(p, path)
        return np.array([foot_angle(pp, x, 0) for x in np.atleast_1d(np.asarray(s, dtype=p.dtype))]).reshape(-1, 4)

    def cop_at(self):
        return "toe"

    def land(self, p, path, q_end):
        """The stance shank turned about the ankle by delta, the stance knee flexing by the same delta
        (q1 and q5 both + delta: every link above the knee keeps its direction, as in human pre-swing),
        delta the root of the landing condition: the swing sole at the ground with the stance ankle
        raised by the foot's rotation, L0 cos(b0 + delta) = h_p - a_z(q_f^d(1)) - (the other links'
        heights). In closed form (b0 = q5 is the only direction that moves), in p's dtype."""
        L = p[core.P_LEN : core.P_LEN + 5]
        b = core.link_angles(np.asarray(q_end, dtype=p.dtype))
        angle = path.toe_roll.angle * (math.pi / 180.0)
        rise = ankle_shift(p, angle)[1]
        rest = L[1] * np.cos(b[1]) + L[3] * np.cos(b[3]) + L[4] * np.cos(b[4])
        c = (-rise - rest) / L[0]  # h_p - a_z = -rise
        if not -1.0 < float(np.real(c)) < 1.0:
            raise PathError("path.toe_roll", f"no end pose lands the swing foot flat with the stance foot at "
                            f"{path.toe_roll.angle:g} deg: the stance shank cannot reach "
                            f"(cos = {float(np.real(c)):.3g})")
        delta = np.arccos(c) - b[0]
        q = np.array(q_end, dtype=p.dtype)
        q[0] += delta
        q[4] += delta
        deg = [math.degrees(float(np.real(v))) for v in (delta, q[0], q[4])]
        return q, (f"toe roll: end pose rebuilt for the landing, stance shank and knee +{deg[0]:.4g} deg "
                   f"(q1 = {deg[1]:.4g}, q5 = {deg[2]:.4g} deg)")

    def describe(self, path):
        t = path.toe_roll
        return f"toe roll from s = {t.start:g} to {t.angle:g} deg"


register(FlatFoot())
register(ToeRoll())


def describe(path: "PathConfig") -> str:
    """One line naming the sub-phases of a step."""
    parts = single_support(path)
    if len(parts) == 1:
        return parts[0].kind.describe(path)
    return ", then ".join(f"{sp.kind.describe(path)}" for sp in parts)


def landed(p: np.ndarray, path: "PathConfig") -> tuple["PathConfig", str]:
    """``path`` with the end pose its last sub-phase lands in (the same object, and "", when that is
    the given one: the foot flat)."""
    kind = last(path)
    if kind.name == FLAT:
        return path, ""
    if getattr(path, "kind", "four_point") != "four_point":
        raise PathError("path.toe_roll", "a toe roll is built on the four-point path (path.q_end ...) only, for now")
    q, note = kind.land(p, path, np.asarray(path.q_end_rad).astype(p.dtype))
    deg = q * (180.0 / math.pi)
    return dataclasses.replace(path, q_end=tuple(complex(v) if np.iscomplexobj(deg) else float(v) for v in deg)), note


def ankle_travel(p: np.ndarray, path: "PathConfig", s: np.ndarray):
    """(x shift at s = 1, rise at every s) of the stance ankle from its flat-foot place, or (0, None)
    with the foot flat all step."""
    if getattr(path, "toe_roll", None) is None:
        return 0.0, None
    qf = np.real(phase_of(TOE).foot_angle(np.real(p), path, s)[:, 0])
    x, z = ankle_shift(np.real(p), qf)
    return float(x[-1]), np.asarray(z)


def check_landing(ref, p: np.ndarray, path: "PathConfig", v_old: np.ndarray) -> None:
    """The old stance foot must leave the ground at the impact: with the foot on its toe, the toe's
    velocity just after it upwards. The massless foot's rate is zero before the impact (q_f^d'(1) = 0)
    and, no impulse acting on it, zero after: the toe moves with the old stance ankle."""
    if getattr(path, "toe_roll", None) is None:
        return
    if not float(v_old[1]) > 0.0:
        raise PathError("path.toe_roll", f"the old stance toe does not lift off at impact (its vertical velocity "
                        f"{float(v_old[1]):.3g} m/s at sdot = 1)")
