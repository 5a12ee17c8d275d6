"""The closed loop's law, chosen by its tag: every kernel of the full-order closed loop (the right-hand
side, its Jacobian, the integrator and the hybrid loop) takes the law's *tag*, a value whose numba
type is :class:`LawTagType`, and :func:`law_sddot` / :func:`law_gradient` resolve the tag's type to the
law's ``cl_sddot`` / ``cl_gradient`` hooks (:class:`copwalk.core.laws.LawKernels`) when the kernel is
compiled.

The contract, by where a law is defined:

* the laws shipped in copwalk.core (:data:`copwalk.core.laws.CORE_LAWS`, laws 1 and 2) share one tag,
  :data:`CORE_KEY`, and so one compiled closed loop: its hooks dispatch at run time on
  ``lp[LP_CODE]`` between these laws' registered ``cl_sddot`` / ``cl_gradient`` (:func:`core_hooks`).
  A code that is not one of them gives ``ok`` false (the rhs's SINGULAR, sddot NaN), never another
  law's numbers; :func:`tag_of` has refused such a code before anything runs. One loop for both
  because the tangent loop is most of a cold compile (docs/compile.md: a loop per law doubled it);
* a law registered anywhere else (tests/law3.py) gets a tag of its own, keyed by its compile key
  (:func:`copwalk.core.laws.compile_key`, a hash of its definition), so its hooks are compiled in
  (inlined) and numba caches its loop under that key: a changed law never runs a stale loop, and
  adding a law needs no edit here.

Why a type and not a literal integer: the closed loop carries its inputs in named tuples
(copwalk.core.hybrid.Loop), and numba drops a literal's value in a tuple; a type keeps it, and numba
caches a kernel per type. The tag is passed from Python (:func:`tag_of` of the packed ``lp``): an
unregistered code, or flags that are not its kernels', is an error before anything runs, never
another law; an untagged or unregistered law type is a typing error.
"""

from __future__ import annotations

import functools
from typing import Callable, NamedTuple

from numba import types
from numba.core.errors import TypingError
from numba.extending import NativeValue, models, overload, register_model, typeof_impl, unbox

from copwalk.core.laws import (COMPILED, CORE_LAWS, KERNELS, LAW_MONITOR, LAW_TRACK, LP_CODE, LP_FLAGS, MODE_FREE,
                               STEP_KEYS)

CORE_KEY = 0  # the tag key of the laws in CORE_LAWS: one closed loop for them (never a compile key)


class LawTag:
    """A closed loop's law as a Python value for its kernels: :data:`CORE_KEY` or a law's compile key."""

    __slots__ = ("key",)

    def __init__(self, key: int):
        self.key = int(key)

    def __repr__(self) -> str:
        return f"LawTag({self.key})"


class LawTagType(types.Type):
    """numba's type of a :class:`LawTag`: one per key (no runtime content)."""

    def __init__(self, key: int):
        self.law_key = int(key)
        super().__init__(name="LawTag(core)" if self.law_key == CORE_KEY else f"LawTag({self.law_key})")


register_model(LawTagType)(models.OpaqueModel)


_TAG_TYPES: dict = {}  # key -> LawTagType: numba types a tag at every call of a kernel taking one (the reduced
# rough map's landing, ~1000 calls a chain); a new type each time cost ~20 us a call


@typeof_impl.register(LawTag)
def _typeof_tag(val, c):
    typ = _TAG_TYPES.get(val.key)
    if typ is None:
        typ = _TAG_TYPES[val.key] = LawTagType(val.key)
    return typ


@unbox(LawTagType)
def _unbox_tag(typ, obj, c):
    return NativeValue(c.context.get_dummy_value())


class UnknownClosedLoopLaw(ValueError):
    """A packed law whose code has no registered kernels, or whose flags are not its kernels'."""


class ClosedLoopHooks(NamedTuple):
    """What a tag's loop compiles in: its ``cl_sddot`` and ``cl_gradient`` (LawKernels' signatures)."""

    cl_sddot: Callable
    cl_gradient: Callable


_TAGS: dict = {}  # key -> LawTag


def tag_of(lp) -> LawTag:
    """The tag of the law packed in ``lp``, for the closed loop's kernels: :data:`CORE_KEY` for a law of
    copwalk.core, its compile key for any other."""
    code = int(lp[LP_CODE].real)
    kernels = KERNELS.get(code)
    if kernels is None:
        raise UnknownClosedLoopLaw(f"no closed-loop kernels registered for law code {code}")
    if int(lp[LP_FLAGS].real) != kernels.flags:
        raise UnknownClosedLoopLaw(f"law {code}: packed flags {int(lp[LP_FLAGS].real)} are not its kernels' "
                                   f"{kernels.flags}")
    key = CORE_KEY if code in CORE_LAWS else STEP_KEYS[code]
    tag = _TAGS.get(key)
    if tag is None:
        tag = _TAGS[key] = LawTag(key)
    return tag


def _python(f):
    return getattr(f, "py_func", f)


_NAN = float("nan")


@functools.cache
def core_hooks() -> ClosedLoopHooks:
    """The core laws' shared hooks: laws 1 and 2's registered ``cl_sddot`` / ``cl_gradient``, chosen at
    run time by ``lp[LP_CODE]``; any other code is ``ok`` false (sddot NaN), never one of theirs."""
    if CORE_LAWS != (LAW_TRACK, LAW_MONITOR):  # the dispatch below names each core law
        raise TypeError(f"the core laws' closed loop dispatches on laws 1 and 2, not {CORE_LAWS}")
    # the registered hooks as the jitted kernels they are (inline_kernel: inlined into the loop as ever)
    track, monitor = COMPILED[LAW_TRACK], COMPILED[LAW_MONITOR]
    track_sddot, monitor_sddot = track.cl_sddot, monitor.cl_sddot
    track_gradient, monitor_gradient = track.cl_gradient, monitor.cl_gradient

    def core_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
        code = int(lp[LP_CODE].real)
        if code == LAW_TRACK:
            return track_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode)
        if code == LAW_MONITOR:
            return monitor_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode)
        return 0.0 * d0 + _NAN, False, MODE_FREE, 0.0

    def core_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
        code = int(lp[LP_CODE].real)
        if code == LAW_TRACK:
            return track_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr)
        if code == LAW_MONITOR:
            return monitor_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs,
                                    gr)
        return False

    return ClosedLoopHooks(core_sddot, core_gradient)


def _hooks(key: int, error) -> ClosedLoopHooks:
    if key == CORE_KEY:
        return core_hooks()
    if key in CORE_LAWS:  # a core law's compile key is its code: its loop is the core tag's
        raise error(f"law key {key} is a core law's: its closed loop is the core laws' (CORE_KEY)")
    found = COMPILED.get(key)
    if found is None:
        raise error(f"no closed-loop kernels registered for law key {key}")
    return ClosedLoopHooks(_python(found.cl_sddot), _python(found.cl_gradient))


def closed_loop_kernels(law) -> ClosedLoopHooks:
    """The hooks compiled into the loop of a law given as a numba type (a :class:`LawTagType`): the core
    laws' dispatch for :data:`CORE_KEY`, a registered law's own for its compile key; anything else, or
    an unregistered key, is a typing error, never another law's hooks."""
    if not isinstance(law, LawTagType):
        raise TypingError(f"the closed loop compiles one loop per tag: pass its tag (copwalk.core.cl_laws.tag_of), "
                          f"got {law}")
    return _hooks(law.law_key, TypingError)


def law_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
    """The tag ``law``'s cl_sddot: (sddot, ok, natural mode, switch value). (This Python body runs only
    under NUMBA_DISABLE_JIT; compiled, the overload below inlines the hook.)"""
    return _hooks(law.key, UnknownClosedLoopLaw).cl_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max,
                                                          mode)


def law_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
    """The tag ``law``'s cl_gradient: ok."""
    return _hooks(law.key, UnknownClosedLoopLaw).cl_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc,
                                                             l_min, l_max, m, w, g, gs, gr)


_FLAGS = {"error_model": "numpy"}  # the kernels' flags (copwalk.core.jit)


# the implementation, inlined: a law's own hook's Python body (as copwalk.core.zd_table's row hooks), or the
# core laws' run-time dispatch (core_hooks)
@overload(law_sddot, inline="always", jit_options=_FLAGS)
def _ol_law_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
    return closed_loop_kernels(law).cl_sddot


@overload(law_gradient, inline="always", jit_options=_FLAGS)
def _ol_law_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
    return closed_loop_kernels(law).cl_gradient
