"""Every exception the bench raises on purpose is a BenchError, so each front end catches the root once; only
an operator's stop or abort (control flow, not an error) stands beside it."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

from bench.errors import BenchError

BENCH = Path(__file__).resolve().parents[1] / "bench"
CONTROL_FLOW = {"bench.engine.engine.Aborted", "bench.engine.engine.Stopped", "bench.gui.campaign_process.Cancelled"}


def _exception_classes() -> list[str]:
    """Every class of bench/ whose base is named like an exception (…Error, …Fault, …Exception, Aborted)."""
    found = []
    for path in BENCH.rglob("*.py"):
        module = ".".join(path.relative_to(BENCH.parent).with_suffix("").parts)
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.ClassDef) and any(
                    ast.unparse(base).split(".")[-1].endswith(("Error", "Fault", "Exception", "Aborted", "Disconnected"))
                    for base in node.bases):
                found.append(f"{module}.{node.name}")
    return found


def test_every_exception_of_the_bench_is_under_the_error_root():
    outside = []
    for name in _exception_classes():
        if name in CONTROL_FLOW:
            continue
        module, cls = name.rsplit(".", 1)
        exception = getattr(importlib.import_module(module.removesuffix(".__init__")), cls)
        if issubclass(exception, BaseException) and not issubclass(exception, BenchError):
            outside.append(name)
    assert outside == []


def test_the_four_that_were_outside_are_found_by_the_scan():
    assert {"bench.power.base.PowerError", "bench.campaign.supervisor.CampaignFault",
            "bench.analysis.calibration.fit.NotObservable", "bench.gui.station.StationUnavailable"} <= \
        set(_exception_classes())
