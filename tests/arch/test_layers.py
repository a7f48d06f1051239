"""The package graph points down and has no circles (docs/ARCHITECTURE.md, "Layers").

    schemas  <-  splatraster  <-  mapstore  <-  mapper, planner  <-  queryd

Every import counts, the lazy ones inside functions too: a circle through a lazy import is still a circle a reader
has to untangle. A package may import only packages of a lower layer, and a module only the public `__init__` of a
subpackage other than its own (never `pkg.sub._private` from outside `pkg.sub`).
"""
from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LAYERS = {"schemas": 0, "splatraster": 1, "mapstore": 2, "mapper": 3, "planner": 3, "queryd": 4}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    mods = {}
    for pkg in LAYERS:
        for path in (ROOT / pkg).rglob("*.py"):
            mods[_module_name(path)] = path
    return mods


def _imports(mods: dict[str, Path]) -> dict[str, set[str]]:
    """module -> the project modules it imports (resolved to the deepest module that exists)."""
    # Native extensions are modules too, built or not (an unbuilt one must not read as an import of its package).
    compiled = set(re.findall(r'Extension\(\s*"([\w.]+)"', (ROOT / "setup.py").read_text()))
    compiled |= {_module_name(p).split(".cpython")[0] for pkg in LAYERS for p in (ROOT / pkg).rglob("*.so")}
    graph: dict[str, set[str]] = defaultdict(set)
    for mod, path in mods.items():
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base = base[: len(base) - (node.level - 1)]
                    prefix = ".".join(base + ([node.module] if node.module else []))
                else:
                    prefix = node.module or ""
                targets = [f"{prefix}.{a.name}" if f"{prefix}.{a.name}" in mods | dict.fromkeys(compiled)
                           else prefix for a in node.names]
            for t in targets:
                if t in compiled:
                    continue
                while t not in mods and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t in mods and t != mod:
                    graph[mod].add(t)
    return graph


GRAPH = _imports(_modules())


def test_the_scan_sees_the_packages():
    # A broken scan would pass every rule below: check it found the imports that must be there.
    assert "mapstore" in GRAPH["mapper._build"] and "splatraster" in GRAPH["mapstore._render"]
    assert len(GRAPH) > 80


def test_no_import_points_up_or_sideways():
    bad = [f"{m} -> {t}" for m, ts in GRAPH.items() for t in ts
           if m.split(".")[0] != t.split(".")[0] and LAYERS[t.split(".")[0]] >= LAYERS[m.split(".")[0]]]
    assert not bad, "imports against the layers:\n" + "\n".join(sorted(bad))


def test_no_reach_into_another_subpackages_private_module():
    bad = []
    for m, ts in GRAPH.items():
        for t in ts:
            parts = t.split(".")
            for i, part in enumerate(parts[1:], 1):
                if part.startswith("_"):
                    owner = ".".join(parts[:i])
                    if not (m == owner or m.startswith(owner + ".")):
                        bad.append(f"{m} -> {t}")
                    break
    assert not bad, "imports of another package's private module (use its __init__):\n" + "\n".join(sorted(bad))


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:   # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_circle():
    cycles = _cycles(GRAPH)
    assert not cycles, "import circles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


@pytest.mark.parametrize("graph, expected", [
    ({"a": {"b"}, "b": {"a"}}, [["a", "b"]]),
    ({"a": {"b"}, "b": {"c"}}, []),
])
def test_the_circle_finder_finds_circles(graph, expected):
    assert _cycles(graph) == expected
