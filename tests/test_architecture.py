"""The layout of docs/architecture.md, checked on the sources: one direction of flow, no import
circle, no module over 500 lines, and numerics that never import click, h5py, xarray or matplotlib."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "copwalk"
MAX_LINES = 500
# each top-level part of copwalk, and the parts it may import (its own always; the flow of
# docs/architecture.md: config -> problem -> core kernels -> analyses -> sweeps -> storage -> plots -> CLI)
LAYERS = {
    "errors": set(),
    "registry": set(),
    "threads": set(),  # one BLAS thread in copwalk's own processes (the CLI, the pool workers)
    "outcomes": {"core"},  # the kernels' status codes (copwalk.core.status imports nothing)
    "config": {"errors"},
    "core": set(),
    "robot": {"errors"},
    "problem": {"config", "core", "errors", "outcomes", "registry"},
    "analysis": {"config", "core", "errors", "outcomes", "problem", "registry"},
    "optimize": {"analysis", "config", "core", "errors", "outcomes", "problem", "registry"},  # gait design
    "compile": {"analysis", "config", "problem"},
    "sweep": {"analysis", "config", "core", "errors", "optimize", "outcomes", "problem", "registry", "threads"},
    "storage": {"analysis", "config", "errors", "optimize", "outcomes", "problem", "sweep", "registry"},
    "plots": {"analysis", "config", "errors", "optimize", "outcomes", "problem", "registry", "storage", "sweep"},
    "paper": {"analysis", "config", "errors", "outcomes", "plots", "problem", "storage"},
    "cli": {"*"},
    "__main__": {"cli"},
    "": {"config", "errors", "outcomes", "storage"},  # copwalk/__init__.py: the public entry points
}
NUMERICS = ("errors", "registry", "threads", "outcomes", "config", "core", "robot", "problem", "analysis", "optimize",
            "sweep")
FORBIDDEN_IN_NUMERICS = ("click", "h5py", "xarray", "matplotlib")


def modules():
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(parts), path


def part_of(module: str) -> str:
    pieces = module.split(".")
    return pieces[1] if len(pieces) > 1 else ""


def _type_checking_only(tree) -> set[int]:
    """ids of the nodes under an ``if TYPE_CHECKING:`` (imports that never run)."""
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for child in node.body for n in ast.walk(child))
    return skip


def imports(path: Path, module: str, runtime_only: bool = False):
    """(imported module, line) for every import in the file, inside functions too; relative imports
    resolved. ``runtime_only``: without those under ``if TYPE_CHECKING:``, the imports that can run
    (a function-level import is a dependency all the same, only a later one)."""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    return _imports_of_text(path.read_text(), package, runtime_only)


def _imports_of_text(source: str, package: str, runtime_only: bool = True):
    tree = ast.parse(source)
    skip = _type_checking_only(tree) if runtime_only else set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            yield base, node.lineno
            for alias in node.names:  # `from copwalk.core import hybrid` imports copwalk.core.hybrid
                yield f"{base}.{alias.name}", node.lineno


ALL = dict(modules())


def resolve(name: str):
    while name and name not in ALL:
        name = name.rsplit(".", 1)[0] if "." in name else ""
    return name or None


@pytest.mark.parametrize("module", sorted(ALL))
def test_each_part_imports_only_the_layers_below_it(module):
    part = part_of(module)
    allowed = LAYERS[part]
    for name, line in imports(ALL[module], module):
        if not name.startswith("copwalk"):
            continue
        target = part_of(name)
        if target == part or "*" in allowed or name in ("copwalk", "copwalk.__version__"):  # the root
            continue
        assert target in allowed, f"{module}:{line} imports {name} ({part!r} may import {sorted(allowed)})"


@pytest.mark.parametrize("module", [m for m in sorted(ALL) if part_of(m) in NUMERICS])
def test_numerics_never_import_io_or_plotting(module):
    for name, line in imports(ALL[module], module):
        assert name.split(".")[0] not in FORBIDDEN_IN_NUMERICS, f"{module}:{line} imports {name}"


def import_graph() -> dict[str, set[str]]:
    """{module: the copwalk modules it imports at run time}, function-level imports included."""
    graph = {}
    for module, path in ALL.items():
        deps = set()
        for name, _ in imports(path, module, runtime_only=True):
            if name.startswith("copwalk"):
                target = resolve(name)
                if target and target != module and not module.startswith(target + "."):
                    deps.add(target)  # a package's __init__ is imported by its modules anyway
        graph[module] = deps
    return graph


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One circle through each back edge of a depth-first walk (every circle of the graph shares at
    least one with them, so none is empty only if the graph has none)."""
    state, stack, circles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == "open":
                circles.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d)
        stack.pop()
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m)
    return circles


def test_no_import_circle():
    circles = import_circles(import_graph())
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)


def test_the_circle_check_counts_function_level_imports_not_type_checking_ones():
    source = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from copwalk.plots import sweep\n"
              "def later():\n    from copwalk.config.loader import load_config\n")
    names = {n for n, _ in _imports_of_text(source, "copwalk.config") if n.startswith("copwalk")}
    assert names == {"copwalk.config.loader", "copwalk.config.loader.load_config"}
    assert import_circles({"a": {"b"}, "b": set()}) == []
    assert import_circles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]


@pytest.mark.parametrize("module", sorted(ALL))
def test_no_module_over_500_lines(module):
    n = len(ALL[module].read_text().splitlines())
    assert n <= MAX_LINES, f"{module}: {n} lines"
