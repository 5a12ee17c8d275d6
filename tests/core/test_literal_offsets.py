"""numba compiles a kernel once more for every literal int a caller passes (docs/compile.md). Where
two callers of a kernel differ only by such a constant, the offset is a run-time int (``np.int64(W_C)``),
so that the kernel is compiled once per dtype: the CoP gradients and the torque Jacobian of the model (the model Jacobian's test entry
and the closed loop's Jacobian), the toe landing's ankle. The right-hand sides of the flat and the toe
loops keep their literal offsets into the model's and the solve's blocks: run-time ones cost 1.03-1.07x
on a 20-step ``simulate`` (``benchmarks/bench_ab.py``), for a few seconds of compile; so do the one-row
callers of ``table_row`` (the closed form's nodes, the basin's rows): with ``side`` a run-time int law 1's
reduced MFPT chain ran 1.4x slower (``benchmarks/bench_mfpt_reduced.py --reduced-only 7``: 0.1375 against
0.0996 s fastest), the l^d side and toe-roll tests no longer folded."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import numpy as np

import copwalk.core

# kernel name -> the positions of its offset arguments
OFFSETS = {
    "cop_gradients_into": (2, 4, 6, 8, 10),
    "gamma_jacobian_b_into": (2, 4, 7, 9),
    "ankle_from_toe_into": (3,),
}


def _literal(node: ast.expr, names: dict) -> bool:
    """An int constant, or a global bound to a Python int: numba types either as a literal (a numpy
    scalar global, such as copwalk.core.cop.RIGHT, is not one)."""
    if isinstance(node, ast.Constant):
        return isinstance(node.value, int)
    if isinstance(node, ast.Name):
        return isinstance(names.get(node.id), int)
    return False


def literal_offsets(source: str, names: dict) -> list[tuple[int, str, int]]:
    """(line, kernel, position) of every offset passed as a literal in ``source``, whose globals are
    ``names``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in OFFSETS:
            for i in OFFSETS[node.func.id]:
                if i < len(node.args) and _literal(node.args[i], names):
                    found.append((node.lineno, node.func.id, i))
    return found


def test_the_cores_offsets_are_run_time_ints():
    core = Path(copwalk.core.__file__).parent
    bad = {}
    for f in sorted(core.glob("*.py")):
        names = vars(importlib.import_module(f"copwalk.core.{f.stem}")) if f.stem != "__init__" else {}
        if hits := literal_offsets(f.read_text(), names):
            bad[f.name] = hits
    assert not bad, bad


def test_a_literal_offset_is_found():
    names = {"W_C": 0, "W_V": 203, "RIGHT": np.int64(0)}
    assert literal_offsets("cop_gradients_into(p, w, W_C, u, 0, v, np.int64(W_V), g, js + 3, t, o)", names) == [
        (1, "cop_gradients_into", 2), (1, "cop_gradients_into", 4)]
    assert literal_offsets("ankle_from_toe_into(p, c, w, RIGHT, r)", names) == []
    assert literal_offsets("ankle_from_toe_into(p, c, w, 0, r)", names) == [(1, "ankle_from_toe_into", 3)]
