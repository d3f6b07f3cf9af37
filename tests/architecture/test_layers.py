"""The layer rule of docs/architecture.md, checked on bench/'s own imports: nothing imports upwards, no two
packages import each other, no import cycle joins more than three files; and the check is shown to fail on a
package tree built here with a backwards import in it."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest

from tests.architecture.import_graph import cycles, graph, package_graph

REPO = Path(__file__).resolve().parents[2]
ARCHITECTURE = REPO / "docs" / "architecture.md"


def layers(document: Path = ARCHITECTURE) -> dict[str, int]:
    """Package → its layer's height (0 the foundation), from the table of docs/architecture.md (top row first)."""
    rows = re.findall(r"^\| [a-z][^|]* \| (`bench[^|]*`) \|", document.read_text(encoding="utf-8"), re.MULTILINE)
    return {name: len(rows) - 1 - height for height, row in enumerate(rows) for name in re.findall(r"`([\w.]+)`", row)}


def room(module: str, known: dict[str, int]) -> str:
    """The longest package of the table that holds ``module``."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in known:
            return ".".join(parts[:n])
    raise AssertionError(f"{module} is in no layer of docs/architecture.md")


def backwards(root: Path, known: dict[str, int]) -> list[str]:
    """Every import of a module under ``root`` from a layer above its own: "importer -> imported"."""
    return sorted(f"{source} -> {target}" for source, targets in graph(root).items() for target in targets
                  if known[room(target, known)] > known[room(source, known)])


def test_the_table_names_every_package_of_bench_once():
    known = layers()
    packages = {"bench", *(f"bench.{p.stem}" for p in (REPO / "bench").iterdir()
                           if (p / "__init__.py").exists() or (p.suffix == ".py" and p.stem != "__init__"))}
    assert set(known) == packages


def test_nothing_in_bench_imports_from_a_layer_above_its_own():
    assert backwards(REPO / "bench", layers()) == []


def test_no_two_packages_import_each_other():
    assert cycles(package_graph(graph(REPO / "bench"))) == []


def test_no_import_cycle_joins_more_than_three_files():
    assert [c for c in cycles(graph(REPO / "bench")) if len(c) > 3] == []


def _tree(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return root / "bench"


LOW_AND_HIGH = {
    "bench/__init__.py": "",
    "bench/station/__init__.py": "",
    "bench/station/model.py": "STATION = 1\n",
    "bench/campaign/__init__.py": "",
    "bench/campaign/runner.py": "from bench.station.model import STATION\n",
}
TABLE = "| campaign | `bench.campaign` | up |\n| foundation | `bench`, `bench.station` | down |\n"


def test_the_check_passes_a_tree_that_imports_downwards(tmp_path):
    (tmp_path / "architecture.md").write_text(TABLE)
    assert backwards(_tree(tmp_path, LOW_AND_HIGH), layers(tmp_path / "architecture.md")) == []


@pytest.mark.parametrize("backwards_import", [
    "from bench.campaign.runner import run\n",           # at module level
    "def late():\n    from bench.campaign import runner\n",   # deferred into a function: still an import
])
def test_a_backwards_import_fails_the_check(tmp_path, backwards_import):
    (tmp_path / "architecture.md").write_text(TABLE)
    tree = _tree(tmp_path, {**LOW_AND_HIGH, "bench/station/loader.py": backwards_import})
    assert backwards(tree, layers(tmp_path / "architecture.md")) == ["bench.station.loader -> bench.campaign.runner"]


def test_two_packages_that_import_each_other_are_a_cycle(tmp_path):
    tree = _tree(tmp_path, {**LOW_AND_HIGH, "bench/station/loader.py": "from bench.campaign import runner\n"})
    assert cycles(package_graph(graph(tree))) == [["bench.campaign", "bench.station"]]


def test_an_import_for_annotations_only_is_no_dependency(tmp_path):
    guarded = "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from bench.campaign.runner import run\n"
    (tmp_path / "architecture.md").write_text(TABLE)
    tree = _tree(tmp_path, {**LOW_AND_HIGH, "bench/station/loader.py": guarded})
    assert backwards(tree, layers(tmp_path / "architecture.md")) == []
