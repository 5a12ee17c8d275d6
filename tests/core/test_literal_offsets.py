"""numba compiles a kernel once more for every literal int a caller passes (docs/compile.md): the offsets
into the model's and the loop's work arrays are run-time ints (``np.int64(W_P)``), so that the biped's
model terms, the toe model's, the SPD solve, a table row, the path point, the CoP profile, the
finite-time term's series and the model Jacobian's blocks are each compiled once per dtype, whichever
block they fill. A bare int constant at one of those places is a
second specialisation of a large kernel (model_terms was compiled four times for floats)."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import numpy as np

import copwalk.core

# kernel name -> the positions of its offset arguments
OFFSETS = {
    "model_terms": (2, 4),
    "toe_terms": (2, 4),
    "spd_solve_into": (2, 4, 6, 8),
    "table_row": (5,),
    "path_into": (3,),
    "cop_at": (2,),
    "series": (2,),
    "sig": (5,),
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
    names = {"X_Q": 0, "W_P": 125, "B": 3, "RIGHT": np.int64(0)}
    assert literal_offsets("model_terms(p, x, X_Q, w, np.int64(W_P))", names) == [(1, "model_terms", 2)]
    assert literal_offsets("spd_solve_into(5, w, W_P + TB_M, w, 0, b, np.int64(B), L, n)", names) == [
        (1, "spd_solve_into", 4)]
    assert literal_offsets("cop_at(cop, s, side)", names) == []
    assert literal_offsets("table_row(p, c, cop, lp, s, RIGHT, pt, w, r)", names) == []
