"""Loading a procedure script: what it must declare, checked once, before anything runs.

A procedure module declares ``PARAMETERS`` (:class:`~bench.parameters.Parameters`),
``plan(p) -> list[str]`` (the keys of the steps it will take) and ``run(session, p)`` (returns
its results sections, plain data for results.json and the report). Optional: ``REQUIRES`` (the
unit capabilities it needs), ``REPORT_KIND`` (report id prefix and title word, default an
acceptance test) and ``SECTIONS`` (report sections it brings, :class:`bench.reports.sections.Section`).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

from bench.checked_toml import ConfigError

PROCEDURES = Path(__file__).resolve().parents[2] / "procedures"
REQUIRED = ("PARAMETERS", "plan", "run")


def load_procedure(name: str) -> ModuleType:
    """``procedures/<name>.py`` (or a path to a script), checked to declare PARAMETERS, plan() and run()."""
    path = Path(name) if name.endswith(".py") else PROCEDURES / f"{name}.py"
    if not path.is_file():
        raise ConfigError("command line", "PROCEDURE", f"a procedure script (known: {', '.join(known())})", name)
    spec = importlib.util.spec_from_file_location(f"procedures.{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    missing = [attribute for attribute in REQUIRED if not hasattr(module, attribute)]
    if missing:
        raise ConfigError(path, missing[0], "a procedure script that declares PARAMETERS, plan(p) and run(session, p)")
    return module


def known(folder: Path = PROCEDURES) -> list[str]:
    """The procedures a test engineer can run: every script of ``folder`` (not a ``_helper.py``), by name.
    The one list of procedures: ``bench run``, ``bench procedures`` and the GUI's picker all read it."""
    return sorted(p.stem for p in folder.glob("*.py") if not p.name.startswith("_"))
