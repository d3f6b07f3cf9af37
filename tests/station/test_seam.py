"""One seam between hardware and simulation: only bench/station/open.py imports bench.sim from outside it."""

from __future__ import annotations

import ast

from bench.station import REPO_ROOT


def test_only_the_seam_imports_the_simulation():
    importers = []
    for path in (REPO_ROOT / "bench").rglob("*.py"):
        if path.is_relative_to(REPO_ROOT / "bench" / "sim"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else \
                [alias.name for alias in node.names] if isinstance(node, ast.Import) else []
            if any(name == "bench.sim" or name.startswith("bench.sim.") for name in names):
                importers.append(path.relative_to(REPO_ROOT).as_posix())
    assert sorted(set(importers)) == ["bench/station/open.py"]
