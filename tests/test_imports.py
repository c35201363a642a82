"""The package's import graph: no cycle, counting the imports inside functions too, and a top
level that imports nothing heavy until a name is used.

The graph is read from the source with the standard library's ``ast``: an edge for every
``import`` and ``from ... import`` of a gearvib module anywhere in a module (at the top, in a
function, under ``if TYPE_CHECKING``), so a function-level import may delay loading but can
never hide a cycle. ``from . import name`` is an edge to the submodule ``name`` when there is one
(the package's own ``__init__`` is already running), and to the package otherwise.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import gearvib

ROOT = Path(gearvib.__file__).parent


def _modules() -> dict[str, tuple[Path, str]]:
    mods = {}
    for path in ROOT.rglob("*.py"):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            name = ".".join(parts[:-1])
            package = name
        else:
            name = ".".join(parts)
            package = ".".join(parts[:-1])
        mods[name] = (path, package)
    return mods


def import_graph() -> dict[str, set[str]]:
    """Module -> the gearvib modules it imports (anywhere in its source)."""
    mods = _modules()
    graph = {}
    for name, (path, package) in mods.items():
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                edges |= {a.name for a in node.names if a.name in mods}
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target not in mods:
                    continue
                subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in mods]
                edges |= set(subs)
                if len(subs) < len(node.names):  # a name from the module (or package) itself
                    edges.add(target)
        edges.discard(name)
        graph[name] = edges
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    assert len(graph) > 30  # the walk found the package
    cycles = _cycles(graph)
    detail = [{m: sorted(graph[m] & set(c)) for m in c} for c in cycles]
    assert not cycles, f"import cycles (module -> what it imports within the cycle): {detail}"


def test_the_cycle_check_can_fail():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]


def test_the_graph_reads_relative_and_function_level_imports():
    graph = import_graph()
    # a top-level relative import, and a function-level one (the plot methods)
    assert "gearvib.dynamics._kernels" in graph["gearvib.dynamics.mesh"]
    assert "gearvib.plotting.dynamics" in graph["gearvib.dynamics.response"]


def test_kernels_and_foundations_import_no_other_gearvib_module():
    graph = import_graph()
    assert graph["gearvib.dynamics._kernels"] == set()
    assert graph["gearvib.errors"] == set()
    for module in graph:
        if module.startswith("gearvib.plotting"):
            bad = {m for m in graph[module] if m.startswith(("gearvib.dynamics", "gearvib.signal"))}
            assert not bad, f"{module} imports the results it draws: {bad}"


def _run(code: str) -> str:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()


@pytest.mark.parametrize("call", ["dir(gv)", "gv.__all__", "gv.Gear, gv.mesh_stiffness"])
def test_top_level_names_import_nothing_heavy(call):
    heavy = ("numba", "scipy.signal", "matplotlib", "xarray", "pandas", "gearvib.dynamics")
    out = _run(
        f"import sys; import gearvib as gv; {call}; "
        f"print(','.join(m for m in {heavy!r} if m in sys.modules))"
    )
    assert out == "", f"{call} imported {out}"


def test_top_level_is_curated():
    names = set(gearvib.__all__)
    assert 20 <= len(names) <= 40
    expected = {
        "Gear",
        "GearPair",
        "Material",
        "mesh_stiffness",
        "MeshStiffness",
        "RootCrack",
        "simulate",
        "simulate_batch",
        "Response",
        "DynamicParameters",
        "Housing",
        "StaticTransmissionError",
        "indicators",
        "analyze_signal",
        "time_synchronous_average",
        "read_signal",
        "Signal",
        "ParameterError",
        "GearvibError",
    }
    assert expected <= names
    assert set(dir(gearvib)) >= names
    for name in sorted(names):
        assert getattr(gearvib, name) is not None
