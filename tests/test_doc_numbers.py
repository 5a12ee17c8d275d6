"""tools/doc_numbers.py: the tables docs/ quotes from the number tools are what the tools print today
(issue 24). The comparison is tested on small texts; the real run is slow (about 2 min)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("doc_numbers", ROOT / "tools" / "doc_numbers.py")
doc_numbers = importlib.util.module_from_spec(spec)
spec.loader.exec_module(doc_numbers)

OUTPUT = """## Slope

| case | Delta | basin |
|---|---|---|
| law 1 | 0.6852394949 | [1.179, 6.744] |
| law 2 | 0.2199558756 | [0.872, 7.769] |
| law 3 | 0.5 | – |

T (the cyclic step duration): 0.4156157367 s
"""

DOC = """Text. T (the cyclic step duration): 0.4156157367 s

| case | Delta | basin |
|---|---|---|
| law 1 | 0.6852394949 | [1.179, 6.744] |
| law 2 | 0.2199558757 | [0.872, 7.769] |

| grid | Delta |
|---|---|
| law 3 | 0.5 |
"""


def _verdicts(output, doc):
    return {(v, line) for v, line, _ in doc_numbers.compare(output, {"doc.md": doc})}


def test_a_row_quoted_verbatim_is_the_same_and_one_with_other_digits_differs():
    v = _verdicts(OUTPUT, DOC)
    assert ("same", "| law 1 | 0.6852394949 | [1.179, 6.744] |") in v
    assert ("DIFFERS", "| law 2 | 0.2199558756 | [0.872, 7.769] |") in v  # the last digit
    assert ("same", "T (the cyclic step duration): 0.4156157367 s") in v


def test_rows_are_matched_within_the_table_of_the_same_header():
    # law 3's row exists in the doc only under another header: not a difference, not quoted
    assert ("not quoted", "| law 3 | 0.5 | – |") in _verdicts(OUTPUT, DOC)
    assert not any(verdict == "DIFFERS" for verdict, _ in _verdicts(OUTPUT, DOC.replace("558757", "558756")))


def test_an_unknown_tool_is_one_line_and_exit_2():
    run = subprocess.run([sys.executable, str(ROOT / "tools" / "doc_numbers.py"), "no_such_tool"],
                         capture_output=True, text=True)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1 and "no_such_tool" in run.stderr


@pytest.mark.slow
def test_every_quoted_table_row_is_what_the_tools_print():
    run = subprocess.run([sys.executable, str(ROOT / "tools" / "doc_numbers.py")], capture_output=True, text=True,
                         cwd=ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
