"""Run a procedure script on a station into a record directory, and say how it ended.

Everything that can be wrong with the input (station file, procedure, parameters, resume
directory) is checked before the table moves. The record directory is
``reports/<unit serial>/<campaign id>/`` (or ``--out``); a resumed campaign goes on in the
directory it names, with the parameters it was started with, and measures nothing twice.
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import math
import shutil
import uuid
from dataclasses import asdict, dataclass
from pathlib import Path
from types import ModuleType
from typing import Any, Callable

from bench.campaign.session import Session
from bench.config import ConfigError
from bench.engine.engine import Engine
from bench.engine.events import Event, State
from bench.engine.parameters import parse_assignments
from bench.records.history import History, entry_from_record
from bench.records.record import CAN_LOG, RESULTS, SERIAL_LOG, Record, campaign_id, software_identity
from bench.sgunit import calfile
from bench.sgunit.driver import UnitDriver
from bench.station import REPO_ROOT, Station, load_station
from bench.turntable.connect import open_turntable

EXIT_PASS, EXIT_FAIL, EXIT_UNFINISHED = 0, 1, 2

HISTORY = REPO_ROOT / "reports" / "history.sqlite"


@dataclass(frozen=True)
class Outcome:
    exit_code: int
    directory: Path
    results: dict[str, Any] | None
    detail: str = ""
    unit_seconds: float = 0.0
    """Unit time the campaign took (this attempt)."""


def load_procedure(name: str) -> ModuleType:
    """``procedures/<name>.py`` (or a path to a script): it must declare PARAMETERS and run()."""
    path = Path(name) if name.endswith(".py") else REPO_ROOT / "procedures" / f"{name}.py"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in (REPO_ROOT / "procedures").glob("*.py")))
        raise ConfigError("command line", "PROCEDURE", f"a procedure script (known: {known})", name)
    spec = importlib.util.spec_from_file_location(f"procedures.{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for attribute in ("PARAMETERS", "run"):
        if not hasattr(module, attribute):
            raise ConfigError(path, attribute, "a procedure script that declares PARAMETERS and run(session, p)")
    return module


def run_campaign(procedure: str, station_path: Path, *, sim_unit: Path | None = None,
                 assignments: list[str] = (), out: Path | None = None, resume: Path | None = None,
                 subscribers: list[Callable[[Event], None]] = (), history: Path = HISTORY,
                 on_open: Callable[[Any, UnitDriver], None] | None = None,
                 on_engine: Callable[[Engine], None] | None = None) -> Outcome:
    """The campaign, start to end (blocks). ``on_open(table, unit)`` runs once the station is open and
    before the record is created (it may raise ConfigError to refuse the unit); ``on_engine(engine)``
    runs just before the engine starts (a front end's handle for pause, stop and abort)."""
    station = load_station(station_path)
    module = load_procedure(procedure)
    record, params = _record_and_parameters(module, procedure, assignments, resume)
    if record is None and out is not None and (out / RESULTS).exists():
        raise ConfigError(out, "", "a new record directory (this one holds a campaign: use --resume)")
    if record is not None and sim_unit is None and "simulated_unit" in record.snapshot:
        sim_unit = Path(record.snapshot["simulated_unit"]["file"])  # resume with the unit it started with
    with contextlib.ExitStack() as stack:
        table, unit, directory = _open(station, sim_unit, record, out, stack)
        if on_open is not None:
            on_open(table, unit)
        if record is None:
            snapshot = _snapshot(station, station_path, module, procedure, params, unit)
            if station.simulation is not None:
                unit_file = Path(sim_unit or station.simulation.unit)
                snapshot["simulated_unit"] = {"file": str(unit_file), "text": unit_file.read_text()}
            record = Record.create(directory, snapshot)
        results: dict[str, Any] = {}

        def procedure_run(ctx, p):  # noqa: ANN001
            results.update(module.run(Session(station, table, unit, record, ctx), p))

        engine = Engine(procedure_run, params, quick_stop=table.quick_stop, unit_clock=lambda: unit.clock.now() or 0.0)
        engine.bus.subscribe(record.log_event)
        for subscriber in subscribers:
            engine.bus.subscribe(subscriber)
        started = unit.clock.now() or 0.0
        _remember(history, record, procedure, None, starting=True)
        if on_engine is not None:
            on_engine(engine)
        engine.start()
        try:
            state = engine.wait()
        except KeyboardInterrupt:  # Ctrl-C is the operator's abort: quick stop, clean-up, record kept
            engine.abort()
            state = engine.wait()
        spent = (unit.clock.now() or 0.0) - started
        if state is not State.FINISHED:
            _remember(history, record, procedure, None)
            return Outcome(EXIT_UNFINISHED, record.directory, None, str(engine.error or engine.detail or "aborted"), spent)
        summary = {"procedure": procedure, "unit_serial": record.snapshot["unit"]["serial_number"],
                   "latitude_deg": math.degrees(station.site.latitude), **results}
        sections = [v for v in results.values() if isinstance(v, dict) and "verdict" in v]
        summary["verdict"] = "PASS" if sections and all(s["verdict"] == "PASS" for s in sections) else "FAIL"
        record.write_json("results.json", summary)
        _remember(history, record, procedure, summary)
        return Outcome(EXIT_PASS if summary["verdict"] == "PASS" else EXIT_FAIL, record.directory, summary, "", spent)


def _remember(history: str | Path, record: Record, procedure: str, results: dict[str, Any] | None,
              starting: bool = False) -> None:
    """One row in the campaign history (default reports/history.sqlite), UNFINISHED from the start; a database
    that does not take it queues it and the operator is warned (the campaign goes on)."""
    store = History(history)
    entry = entry_from_record(record.directory, results, ended="" if starting else campaign_id())
    written = store.begin(entry) if starting else store.finish(entry)
    if not written.written:
        logging.getLogger("bench.history").warning(written.message)


def _record_and_parameters(module: ModuleType, procedure: str, assignments: list[str],
                           resume: Path | None) -> tuple[Record | None, dict[str, Any]]:
    given = parse_assignments(list(assignments))
    if resume is None:
        return None, module.PARAMETERS.resolve(given)
    record = Record.open(resume)
    snapshot = record.snapshot
    if snapshot["procedure"] != procedure:
        raise ConfigError(resume, "procedure", f"{procedure!r} (the record is of {snapshot['procedure']!r})")
    params = module.PARAMETERS.resolve(snapshot["parameters"])
    changed = {k: v for k, v in module.PARAMETERS.resolve({**snapshot["parameters"], **given}).items()
               if params[k] != v}
    if changed:
        raise ConfigError(resume, "parameters", "the parameters the campaign started with (no --param changes "
                          "on --resume)", changed)
    return record, params


def _open(station: Station, sim_unit: Path | None, record: Record | None, out: Path | None,
          stack: contextlib.ExitStack) -> tuple[Any, UnitDriver, Path]:
    """The station's table, then its unit (so the table's start-up does not stall an unthrottled unit
    being watched for silence), both logging into the record directory, named once the unit is known."""
    if record is not None:
        incoming = record.directory
    else:  # --out, or a private directory until the unit's serial names the record's place
        incoming = out or REPO_ROOT / "reports" / ".incoming" / f"{campaign_id()}-{uuid.uuid4().hex[:8]}"
    incoming.mkdir(parents=True, exist_ok=True)
    attempt = sum(1 for _ in incoming.glob("unit*.sgraw"))
    suffix = f"-{attempt}" if attempt else ""
    serial_log = incoming / SERIAL_LOG.replace(".sgraw", f"{suffix}.sgraw")
    can_log = incoming / CAN_LOG.replace(".asc", f"{suffix}.asc")
    table, unit = open_station(station, stack, sim_unit=sim_unit, can_log=can_log, serial_log=serial_log)
    directory = incoming
    if record is None and out is None:
        directory = _free(REPO_ROOT / "reports" / unit.identity().serial_number / incoming.name.split("-")[0])
        directory.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(incoming, directory)  # the open serial and CAN logs follow the rename
    return table, unit, directory


def open_station(station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None = None,
                 can_log: Path | None = None, serial_log: Path | None = None,
                 speed: float | None = None) -> tuple[Any, UnitDriver]:
    """The station's table (started), then its unit (open), closed by ``stack``. A simulated station
    is built in-process (``speed``: its pace, x real time; default the station file's)."""
    if station.simulation is not None:
        from bench.sim.station import SimulatedStation, default_memory  # simulation code only when simulated
        from bench.sim.unit.definition import load_unit

        definition = load_unit(sim_unit or station.simulation.unit)
        simulated = stack.enter_context(SimulatedStation(station, definition, memory=default_memory(definition),
                                                         speed=speed))
        table = stack.enter_context(simulated.open_turntable(can_log))
        unit = simulated.open_unit(serial_log)
    else:
        if station.unit.port is None:
            raise ConfigError(station.source, "unit.port", "the unit's port (pyserial URL or device path)")
        table = stack.enter_context(open_turntable(station, can_log))
        unit = UnitDriver(station.unit.port, station.unit.baudrate, record_to=serial_log).open()
    stack.callback(unit.shutdown)
    return table, unit


def _free(directory: Path) -> Path:
    """``directory``, or with a suffix if a campaign of the same unit started in the same second."""
    candidate, n = directory, 1
    while candidate.exists():
        n += 1
        candidate = directory.with_name(f"{directory.name}-{n}")
    return candidate


def _snapshot(station: Station, station_path: Path, module: ModuleType, procedure: str, params: dict[str, Any],
              unit: UnitDriver) -> dict[str, Any]:
    return {"procedure": procedure, "procedure_doc": (module.__doc__ or "").strip(), "parameters": params,
            "station_file": str(station_path), "station_text": Path(station_path).read_text(),
            "unit": asdict(unit.identity()), "unit_calibration": calfile.to_dict(unit.read_calibration()),
            "software": software_identity(REPO_ROOT), "started": campaign_id()}
