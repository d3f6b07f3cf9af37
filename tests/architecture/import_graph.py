"""The import graph of a package tree, read from the source (AST) without importing anything.

Every ``import`` counts, at module level or inside a function: an import deferred into a function
is still a dependency, only a later one. Not counted: imports under ``if TYPE_CHECKING:`` (annotations
only, never run) and names handed to :func:`importlib.import_module` as strings (the backends registry).
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path


def module_name(root: Path, path: Path) -> str:
    """``bench/turntable/axis.py`` → ``bench.turntable.axis``; a package's ``__init__`` is the package."""
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path) -> dict[str, Path]:
    """Every module under the package directory ``root`` by dotted name."""
    return {module_name(root, path): path for path in sorted(root.rglob("*.py"))}


def _imported(tree: ast.AST, name: str, is_package: bool, known: Mapping[str, Path]) -> Iterable[str]:
    """The modules a module's source imports: ``from a import b`` is ``a.b`` when that is a module, else ``a``."""
    base = name.split(".") if is_package else name.split(".")[:-1]
    typing_only = {id(inner) for node in ast.walk(tree) if _is_type_checking(node)
                   for statement in node.body for inner in ast.walk(statement)}
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                stem = base[:len(base) - node.level + 1]
                target = ".".join(stem + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                yield f"{target}.{alias.name}" if f"{target}.{alias.name}" in known else target


def _is_type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and isinstance(node.test, (ast.Name, ast.Attribute)) and \
        ast.unparse(node.test).endswith("TYPE_CHECKING")


def graph(root: Path) -> dict[str, set[str]]:
    """Module → the modules of the same tree it imports (a name that is not a module counts as its module)."""
    known = modules(root)
    edges: dict[str, set[str]] = {}
    for name, path in known.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        targets = {target for target in _imported(tree, name, path.name == "__init__.py", known) if target in known}
        edges[name] = targets - {name}
    return edges


def package_of(module: str, depth: int = 2) -> str:
    """The package a module belongs to: its first ``depth`` dotted parts (``bench.sim.unit.core`` → ``bench.sim``)."""
    return ".".join(module.split(".")[:depth])


def package_graph(edges: Mapping[str, set[str]], depth: int = 2) -> dict[str, set[str]]:
    """The graph between packages: an arrow wherever one of a package's modules imports another's."""
    packages: dict[str, set[str]] = {}
    for source, targets in edges.items():
        here = package_of(source, depth)
        packages.setdefault(here, set()).update(package_of(t, depth) for t in targets)
        packages[here].discard(here)
    return packages


def cycles(edges: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in edges.get(node, ()):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return found
