"""The closed loop's law, chosen at compile time: every kernel of the full-order closed loop (the
right-hand side, its Jacobian, the integrator and the hybrid loop) takes the law's *tag*, a value
whose numba type is :class:`LawTagType` (the law's compile key,
:func:`copwalk.core.laws.compile_key`), and :func:`law_sddot` / :func:`law_gradient` resolve it to the
law's ``cl_sddot`` / ``cl_gradient`` hooks (:class:`copwalk.core.laws.LawKernels`) when the kernel is
compiled, as the zero dynamics does with a literal code (:mod:`copwalk.core.zd_table`).

Why a type of its own and not a literal integer: the closed loop carries its inputs in named tuples
(copwalk.core.hybrid.Loop), and numba drops a literal's value in a tuple; a type keeps it, and numba
caches a kernel per type, so each law's loop is compiled (and cached) once, under its key: a law
outside copwalk.core under a hash of its definition, never a stale loop. The tag is passed from
Python (:func:`tag_of` of the packed ``lp``): an unregistered code, or flags that are not its
kernels', is an error before anything runs, never another law.
"""

from __future__ import annotations

from numba import types
from numba.core.errors import TypingError
from numba.extending import NativeValue, models, overload, register_model, typeof_impl, unbox

from copwalk.core.laws import COMPILED, KERNELS, LP_CODE, LP_FLAGS, STEP_KEYS, LawKernels


class LawTag:
    """A registered law's compile key, as a Python value for the closed loop's kernels."""

    __slots__ = ("key",)

    def __init__(self, key: int):
        self.key = int(key)

    def __repr__(self) -> str:
        return f"LawTag({self.key})"


class LawTagType(types.Type):
    """numba's type of a :class:`LawTag`: one per compile key (no runtime content)."""

    def __init__(self, key: int):
        self.law_key = int(key)
        super().__init__(name=f"LawTag({self.law_key})")


register_model(LawTagType)(models.OpaqueModel)


@typeof_impl.register(LawTag)
def _typeof_tag(val, c):
    return LawTagType(val.key)


@unbox(LawTagType)
def _unbox_tag(typ, obj, c):
    return NativeValue(c.context.get_dummy_value())


class UnknownClosedLoopLaw(ValueError):
    """A packed law whose code has no registered kernels, or whose flags are not its kernels'."""


_TAGS: dict = {}  # compile key -> LawTag


def tag_of(lp) -> LawTag:
    """The tag of the law packed in ``lp``, for the closed loop's kernels."""
    code = int(lp[LP_CODE].real)
    kernels = KERNELS.get(code)
    if kernels is None:
        raise UnknownClosedLoopLaw(f"no closed-loop kernels registered for law code {code}")
    if int(lp[LP_FLAGS].real) != kernels.flags:
        raise UnknownClosedLoopLaw(f"law {code}: packed flags {int(lp[LP_FLAGS].real)} are not its kernels' "
                                   f"{kernels.flags}")
    key = STEP_KEYS[code]
    tag = _TAGS.get(key)
    if tag is None:
        tag = _TAGS[key] = LawTag(key)
    return tag


def closed_loop_kernels(law) -> LawKernels:
    """The registered kernels of a law given as a numba type (a :class:`LawTagType`); anything else, or
    an unregistered key, is a typing error, never another law's kernels."""
    if not isinstance(law, LawTagType):
        raise TypingError(f"the closed loop compiles one loop per law: pass its tag (copwalk.core.cl_laws.tag_of), "
                          f"got {law}")
    found = COMPILED.get(law.law_key)
    if found is None:
        raise TypingError(f"no closed-loop kernels registered for law key {law.law_key}")
    return found


def _python(f):
    return getattr(f, "py_func", f)


def _registered(law: LawTag) -> LawKernels:
    """The kernels of a tag as a Python value (the stubs' bodies, for NUMBA_DISABLE_JIT)."""
    found = COMPILED.get(law.key)
    if found is None:
        raise UnknownClosedLoopLaw(f"no closed-loop kernels registered for law key {law.key}")
    return found


def law_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
    """The law's cl_sddot hook for its tag ``law``: (sddot, ok, natural mode, switch value)."""
    return _python(_registered(law).cl_sddot)(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode)


def law_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
    """The law's cl_gradient hook for its tag ``law``: ok."""
    return _python(_registered(law).cl_gradient)(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max,
                                                 m, w, g, gs, gr)


_FLAGS = {"error_model": "numpy"}  # the kernels' flags (copwalk.core.jit)


# the hook's own Python body is the implementation, inlined (as copwalk.core.zd_table's row hooks)
@overload(law_sddot, inline="always", jit_options=_FLAGS)
def _ol_law_sddot(lp, law, sc, dsc, sd, d0, dl, e0, el, l_d, l_min, l_max, mode):
    return _python(closed_loop_kernels(law).cl_sddot)


@overload(law_gradient, inline="always", jit_options=_FLAGS)
def _ol_law_gradient(lp, law, sd, d0, dl, e0, el, l_d, dl_d, dsc, d2sc, l_min, l_max, m, w, g, gs, gr):
    return _python(closed_loop_kernels(law).cl_gradient)
