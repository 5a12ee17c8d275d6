"""Law 1's reduced step compiles none of law 2's sub-step machinery (docs/compile.md): the choice is
made when the step is compiled for its literal law."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from numba import types
from numba.core.errors import TypingError

from copwalk.core import zero_dynamics as zd
from copwalk.core.laws import LAW_MONITOR, LAW_TRACK

N_SUB = 21  # _law_sub_steps' arguments; law is the sixth
N_START = 8  # _law_start_mode's; law is the fifth


def _called(impl):
    """The kernels an overload's implementation calls (its closure and globals)."""
    cells = [c.cell_contents for c in (impl.__closure__ or ())]
    return set(cells) | {impl.__globals__[n] for n in impl.__code__.co_names if n in impl.__globals__}


def _impl(ol, n, at, law):
    args = [types.float64] * n
    args[at] = law
    return ol(*args)


def test_law1_step_calls_only_the_failed_trial():
    called = _called(_impl(zd._ol_law_sub_steps, N_SUB, 5, types.IntegerLiteral(LAW_TRACK)))
    assert zd._failed_trial in called and zd._interval not in called
    assert zd._natural_mode not in _called(_impl(zd._ol_law_start_mode, N_START, 4, types.IntegerLiteral(LAW_TRACK)))


def test_law2_gets_the_sub_steps():
    law = types.IntegerLiteral(LAW_MONITOR)
    called = _called(_impl(zd._ol_law_sub_steps, N_SUB, 5, law))
    assert zd._interval in called and zd._failed_trial not in called
    assert zd._natural_mode in _called(_impl(zd._ol_law_start_mode, N_START, 4, law))


@pytest.mark.parametrize("law", [types.int64, types.IntegerLiteral(9)])
def test_a_runtime_or_unregistered_law_is_a_typing_error_not_another_laws_step(law):
    """The step is compiled per registered law's literal code; anything else is refused (it used to
    get law 2's sub-steps)."""
    for ol, n, at in ((zd._ol_law_sub_steps, N_SUB, 5), (zd._ol_law_start_mode, N_START, 4)):
        with pytest.raises(TypingError, match="literal|no zero-dynamics kernels"):
            _impl(ol, n, at, law)


WORKER = r"""
import json
from numba.core import event
rec = event.RecordingListener()
event.register("numba:compile", rec)
from copwalk.analysis.poincare import analyse
from copwalk.config import load_config
analyse(load_config(None, []))
print(json.dumps(sorted({e.data["dispatcher"].py_func.__qualname__ for _, e in rec.buffer if e.is_start})))
"""


@pytest.mark.slow
def test_a_cold_law1_analysis_compiles_no_sub_steps(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", WORKER], env=env, capture_output=True, text=True, check=True)
    compiled = set(json.loads(out.stdout.splitlines()[-1]))
    assert "_step" in compiled  # the listener saw the step compile
    assert not compiled & {"_interval", "_switch_point", "_after_switch", "_sub_rows", "_natural_mode"}
