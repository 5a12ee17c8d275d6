"""Check the tables that docs/ quotes from the number tools against what the tools print today.

    python tools/doc_numbers.py                    # every cheap tool below (about 2 min once compiled)
    python tools/doc_numbers.py paper_numbers      # one tool
    python tools/doc_numbers.py -v                 # also list the rows no doc quotes in the tool's layout

Each tool's stdout is read as markdown. A table row it prints (``| a | b | ... |``) is looked up in
the docs that quote that tool, in tables with the same header: ``same`` when a doc has the row
verbatim, ``DIFFERS`` when a doc's table with that header has a row with the same first cell but other
cells (both rows are printed, and the exit status is 1), else ``not quoted`` (the doc gives that
table in another layout or not at all: compare those by hand, see docs/README.md). Prose lines with a
digit count as ``same`` when a doc has them verbatim (line breaks and spaces aside), else
``not quoted``.

The tools over ~15 min (tools/robustness_runs.sh, tools/pareto_bezier.py, tools/bezier_degrees.py's
chain) and the optimiser's runs (tools/optimize_runs.py, about 4 min, rewrites configs/optimized/)
are not run here: docs/README.md lists them with their cost.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# tool (run from the repository's root) -> the docs that quote its output
TOOLS = {
    "paper_numbers": (["tools/paper_numbers.py"], ["docs/paper-comparison.md"]),
    "stability_numbers": (["tools/stability_numbers.py"], ["docs/stability.md", "docs/paper-comparison.md"]),
    "estimate_scan": (["tools/estimate_scan.py"], ["docs/stability.md"]),
}


def _cells(line: str) -> tuple[str, ...]:
    return tuple(c.strip() for c in line.strip().strip("|").split("|"))


def tables(text: str) -> dict[tuple[str, ...], list[str]]:
    """Markdown tables of a text: header cells -> its data rows (lines as written)."""
    out: dict[tuple[str, ...], list[str]] = {}
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        if (lines[i].lstrip().startswith("|") and i + 1 < len(lines)
                and re.fullmatch(r"\s*\|(\s*:?-+:?\s*\|)+\s*", lines[i + 1])):
            rows = out.setdefault(_cells(lines[i]), [])
            i += 2
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(lines[i].strip())
                i += 1
        else:
            i += 1
    return out


def compare(output: str, docs: dict[str, str]) -> list[tuple[str, str, str]]:
    """(verdict, the tool's line, the doc's line or doc name) for each numeric line of the output."""
    doc_tables = {name: tables(text) for name, text in docs.items()}
    flat = {name: " ".join(text.split()) for name, text in docs.items()}  # prose wraps across lines
    result = []
    in_table = set()
    for header, rows in tables(output).items():
        for row in rows:
            in_table.add(row)
            if not re.search(r"\d", row):
                continue
            found = [name for name in docs if row in doc_tables[name].get(header, [])]
            if found:
                result.append(("same", row, ", ".join(found)))
                continue
            first = _cells(row)[0]
            rivals = [(name, r) for name in docs for r in doc_tables[name].get(header, [])
                      if _cells(r)[0] == first]
            if rivals:
                result.extend(("DIFFERS", row, f"{name}: {r}") for name, r in rivals)
            else:
                result.append(("not quoted", row, ""))
    for line in output.splitlines():
        line = line.strip()
        if not line or line in in_table or line.startswith(("|", "#")) or not re.search(r"\d", line):
            continue
        found = [name for name in docs if " ".join(line.split()) in flat[name]]
        result.append(("same", line, ", ".join(found)) if found else ("not quoted", line, ""))
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tools", nargs="*", metavar="TOOL", help=f"one or more of {', '.join(TOOLS)} (default: all)")
    parser.add_argument("-v", "--verbose", action="store_true", help="list the rows no doc quotes too")
    args = parser.parse_args()
    unknown = [t for t in args.tools if t not in TOOLS]
    if unknown:
        parser.exit(2, f"doc_numbers: unknown tool {unknown[0]!r} (one of {', '.join(TOOLS)})\n")
    differs = 0
    for tool in args.tools or TOOLS:
        cmd, doc_names = TOOLS[tool]
        run = subprocess.run([sys.executable, *cmd], cwd=ROOT, capture_output=True, text=True)
        if run.returncode != 0:
            print(f"{tool}: exit {run.returncode}\n{run.stderr.strip()}", file=sys.stderr)
            return 1
        docs = {name: (ROOT / name).read_text() for name in doc_names}
        verdicts = compare(run.stdout, docs)
        counts = {v: sum(1 for x in verdicts if x[0] == v) for v in ("same", "DIFFERS", "not quoted")}
        print(f"{tool} ({' '.join(cmd)}) against {', '.join(doc_names)}: "
              + ", ".join(f"{n} {v}" for v, n in counts.items()))
        for verdict, line, where in verdicts:
            if verdict == "DIFFERS" or (args.verbose and verdict == "not quoted"):
                print(f"  {verdict}: {line}" + (f"\n      doc {where}" if where else ""))
        differs += counts["DIFFERS"]
    return 1 if differs else 0


if __name__ == "__main__":
    sys.exit(main())
