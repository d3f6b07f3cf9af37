"""One seam between hardware and simulation: outside ``bench/sim`` only the simulated backend, the study of
simulated units and the simulator's own commands import the simulation."""

from __future__ import annotations

import ast

from bench.station import REPO_ROOT

ALLOWED = ("bench/backends/simulated.py", "bench/cli/sim.py", "bench/cli/simulate.py", "bench/cli/study.py")
"""The simulated backend; ``bench sim`` and ``bench simulate`` (the simulator's commands); ``bench study``."""


def _importers() -> list[str]:
    importers = []
    for path in (REPO_ROOT / "bench").rglob("*.py"):
        if path.is_relative_to(REPO_ROOT / "bench" / "sim") or path.is_relative_to(REPO_ROOT / "bench" / "study"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else \
                [alias.name for alias in node.names] if isinstance(node, ast.Import) else []
            if any(name == "bench.sim" or name.startswith("bench.sim.") for name in names):
                importers.append(path.relative_to(REPO_ROOT).as_posix())
    return sorted(set(importers))


def test_only_the_seam_imports_the_simulation():
    assert set(_importers()) <= set(ALLOWED)
    assert "bench/backends/simulated.py" in _importers()


def test_the_backends_are_registered_by_name_and_imported_on_first_use():
    from bench.backends import BACKENDS, backend
    from bench.backends.base import Backend

    assert sorted(BACKENDS) == ["hardware", "simulated"]
    for name in BACKENDS:
        assert isinstance(backend(name), Backend)


def test_every_unit_driver_implements_the_abstract_base():
    from bench.sgunit.driver import UnitDriver
    from bench.unit_interface.base import UnitDriverABC
    from bench.unit_drivers.nmea_driver import NmeaUnitDriver

    for driver in (UnitDriver, NmeaUnitDriver):
        assert issubclass(driver, UnitDriverABC)
        assert not driver.__abstractmethods__
