"""Run a procedure script on a station into a record directory, and say how it ended.

Everything that can be wrong with the input (station file, procedure, parameters, resume
directory) is checked before the table moves. The record directory is
``reports/<unit serial>/<campaign id>/`` (or ``--out``); a resumed campaign goes on in the
directory it names, with the parameters it was started with, and measures nothing twice.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import math
import re
import shutil
import time
import uuid
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from types import ModuleType
from typing import Any, Callable

from bench.campaign.documents import Fault, Start, Stop, Stream
from bench.campaign.identity import started_station, station_differences, station_digest
from bench.campaign.session import Session
from bench.campaign.subscribers import ControlCharts, HistoryWriter, RecordWriter
from bench.campaign.supervisor import Supervisor
from bench.checked_toml import ConfigError
from bench.engine.engine import Engine
from bench.engine.events import Event, LogLine, State
from bench.parameters import parse_assignments
from bench.engine.procedure import load_procedure
from bench.lab import Lab, certificate_warning, lab_of
from bench.history.control_chart import station_alarms
from bench.history.store import DEFAULT_HISTORY
from bench.history import History, HistoryError
from bench.records.integrity import check_resumable
from bench.records.lock import RecordLock
from bench.records.record import CAN_LOG, RESULTS, SERIAL_LOG, Record, campaign_id, software_identity
from bench.records.space import DiskFull, disk_cause, require_room_for
from bench.records.summary import results_view
from bench.records.text import require_printable, require_printable_identity
from bench.sgunit.driver import UnitDriver
from bench.sgunit.errors import UnitError
from bench.station import DEFAULT_STATION, REPO_ROOT, Station, load_station
from bench.backends import open_station
from bench.outcome import EXIT_CODES, ExitCode, Outcome
from bench.power.operator import Ask
from bench.unit_interface.capabilities import require
from bench.unit_drivers.registry import capabilities, describe
from bench.turntable.errors import TurntableFault

EXIT_PASS, EXIT_FAIL, EXIT_UNFINISHED = ExitCode.OK, ExitCode.FAILED, ExitCode.UNFINISHED

HISTORY = DEFAULT_HISTORY

STATION_COPY = "station.toml"
"""A resumed campaign's station, written from the snapshot's text when no --station is given."""


@dataclass(frozen=True)
class CampaignOutcome:
    exit_code: int
    directory: Path
    results: dict[str, Any] | None
    detail: str = ""
    unit_seconds: float = 0.0
    """Unit time the campaign took (this attempt)."""
    warning: str = ""
    """Something the operator must know that did not stop the campaign (e.g. a history not written)."""


def run_campaign(procedure: str, station_path: Path | None = None, *, sim_unit: Path | None = None,
                 assignments: list[str] = (), out: Path | None = None, resume: Path | None = None,
                 subscribers: list[Callable[[Event], None]] = (), history: str | Path | None = None,
                 on_open: Callable[[Any, UnitDriver], None] | None = None,
                 on_engine: Callable[[Engine], None] | None = None, ask: Ask | None = None,
                 operator: str = "") -> CampaignOutcome:
    """The campaign, start to end (blocks). ``on_open(table, unit)`` runs once the station is open and
    before the record is created (it may raise ConfigError to refuse the unit); ``on_engine(engine)``
    runs just before the engine starts (a front end's handle for pause, stop and abort); ``ask`` is
    the front end's operator prompt (a unit whose power the operator switches).

    ``station_path`` None is the default station, or on ``--resume`` the station the campaign started
    with (its text from the snapshot). A resume re-reads the unit's identity and refuses another unit,
    and refuses a station other than the snapshot's. The record is locked before the station opens.

    A new campaign reads the lab file the station names (its identity goes into the snapshot, its decision
    rule is the default of the procedure's rule parameters); ``history`` None is the station's database,
    else the lab's, else reports/history.sqlite. ``operator``: who runs the campaign, recorded in the
    snapshot ("" is recorded as absent, and the report says it cannot be signed as it stands).
    """
    require_printable(operator, "--operator", "NAME")
    module = load_procedure(procedure)
    record, params = _record_and_parameters(module, procedure, assignments, resume)
    if record is None and out is not None and (out / RESULTS).exists():
        raise ConfigError(out, "", "a new record directory (this one holds a campaign: use --resume)")
    station = _station(record, station_path)
    lab = lab_of(station.source, station.lab) if record is None else None
    if lab is not None and lab.decision_rule:
        params = _with_lab_rule(module, assignments, lab.decision_rule)
    history = history_target(history, station, lab.history if lab else lookup_lab_history(record))
    warnings = [certificate_warning(lab.certificate, dt.datetime.now(dt.UTC).date())] if lab else []
    warnings = [w for w in [*warnings, *check_standard_warnings(history, station)] if w]
    require(capabilities(station.unit), getattr(module, "REQUIRES", ()), procedure,  # before anything moves
            station.unit.protocol)
    require_room_for(record.directory if record else out or REPO_ROOT / "reports", module, params,
                     record.finished if record else {}, record.directory if record else None)
    if record is not None and sim_unit is None and "simulated_unit" in record.snapshot:
        sim_unit = Path(record.snapshot["simulated_unit"]["file"])  # resume with the unit it started with
    closing = _Closing()
    with closing as stack:
        lock_directory = record.directory if record is not None else out or _incoming()
        stack.enter_context(RecordLock(lock_directory))

        def accept(table, unit) -> None:  # noqa: ANN001 - the unit is checked before the record takes its name
            require_printable_identity(unit.identity(), "the unit's IDENTITY")
            if record is not None:
                _check_unit(record, unit)
            if on_open is not None:
                on_open(table, unit)

        table, unit, directory = _open(station, sim_unit, record, lock_directory, out is not None, stack, ask, accept)
        if record is None:
            record = Record.create(directory, _snapshot(station, module, procedure, params, unit, lab, operator,
                                                        sim_unit))
        campaign = _Campaign(module, procedure, station, table, unit, record, params, history)
        outcome = campaign.run([*warnings, *record.problems], subscribers, on_engine)
    record.seal()  # the station closed: the logs are complete, the manifest covers them whole
    if closing.problems or warnings:
        outcome = replace(outcome, warning="; ".join(filter(None, [*warnings, outcome.warning, *closing.problems])))
    return outcome


class _Campaign:
    """One attempt at a campaign on an open station: the engine runs the procedure, and the campaign's documents
    (:mod:`bench.campaign.documents`) go to the record, the history and the control charts."""

    def __init__(self, module: ModuleType, procedure: str, station: Station, table: Any, unit: UnitDriver,
                 record: Record, params: dict[str, Any], history: str | Path) -> None:
        self.module, self.procedure, self.station, self.table, self.unit = module, procedure, station, table, unit
        self.record, self.results = record, {}
        self.history = HistoryWriter(history)
        self.stream = Stream([self.history, ControlCharts(history, station.control_chart), RecordWriter(record)])
        self.supervisor = Supervisor(table, unit, lambda event: self.engine.bus.publish(event))
        self.engine = Engine(self._procedure, params, quick_stop=self._quick_stop,
                             unit_clock=lambda: unit.clock.now() or 0.0, store=record)

    def _procedure(self, ctx, p) -> None:  # noqa: ANN001
        ctx.plan(self.module.plan(p))
        session = Session(self.station, self.table, self.unit, self.record, ctx, p, self.supervisor)
        try:
            self.results.update(self.module.run(session, p) or {})
        except UnitError as exc:  # seen first by the procedure (a time-out, the data clock's watchdog)
            self.supervisor.report("unit", str(exc))
            raise
        except TurntableFault as exc:
            self.supervisor.report("table", str(exc))
            raise
        except DiskFull as exc:  # the low-water mark, or a write the disk refused
            self.supervisor.report("record", str(exc))
            raise

    def _quick_stop(self) -> None:
        try:
            self.table.quick_stop()
        except TurntableFault:
            if self.table.master.fault is None:
                raise  # a latched fault means the master's own quick stop has done: nothing to add

    def run(self, warnings: list[str], subscribers: list[Callable[[Event], None]],
            on_engine: Callable[[Engine], None] | None) -> CampaignOutcome:
        """The engine from start to end, its events and the campaign's documents to their subscribers."""
        engine, supervisor = self.engine, self.supervisor
        supervisor.attach(engine.abort)
        for subscriber in (self.stream.emit, supervisor.on_event, *subscribers):
            engine.bus.subscribe(subscriber)
        for problem in warnings:  # the certificate; what resuming skipped in the results log
            engine.bus.publish(LogLine("warning", problem))
        started = self.unit.clock.now() or 0.0
        self.stream.emit(Start(self.record, self.procedure))
        for queued in self.history.warnings:
            engine.bus.publish(LogLine("warning", queued))
        if on_engine is not None:
            on_engine(engine)
        engine.start()
        state = _wait_for(engine, supervisor)
        spent = (self.unit.clock.now() or 0.0) - started
        self.history.warnings.clear()
        if state is not State.FINISHED or supervisor.fault is not None:
            return self._unfinished(spent)
        summary = results_view(self.procedure, self.record.snapshot["unit"]["serial_number"],
                               math.degrees(self.station.site.latitude), self.results, engine.context.measurements)
        self.stream.emit(Stop(self.record, self.procedure, summary))
        exit_code = EXIT_CODES[Outcome(summary["verdict"])]
        return CampaignOutcome(exit_code, self.record.directory, summary, "", spent, "; ".join(self.history.warnings))

    def _unfinished(self, spent: float) -> CampaignOutcome:
        fault = self.supervisor.fault
        cause = self.supervisor.cause() if fault is not None else str(self.engine.error or self.engine.detail)
        cause = disk_cause(self.record, cause)  # a thread's write failure on a full disk is named as the disk
        self.stream.emit(Fault(fault.source if fault else "procedure", cause,
                               fault.station_time if fault else None, time.time()))
        self.stream.emit(Stop(self.record, self.procedure, None))
        return CampaignOutcome(EXIT_UNFINISHED, self.record.directory, None, cause or "aborted", spent,
                               "; ".join(self.history.warnings))


class _Closing(contextlib.ExitStack):
    """The station's closing after a campaign: an error while closing (a CAN bus already gone, a unit
    server that died) is kept as a warning, never raised over the campaign's own end or cause."""

    def __init__(self) -> None:
        super().__init__()
        self.problems: list[str] = []

    def __exit__(self, *exc: object) -> bool:
        try:
            return super().__exit__(*exc)
        except Exception as error:
            self.problems.append(f"closing the station: {type(error).__name__}: {error}")
            return False  # an exception of the campaign itself still propagates, unchanged


CTRL_C = "aborted by the operator (Ctrl-C)"


def _wait_for(engine: Engine, supervisor: Supervisor) -> State:
    """The run's end. A first Ctrl-C aborts (quick stop) and waits until the procedure thread has really
    ended; a further one sends the quick stop again and waits once more, so the station is never closed
    under a procedure still running, and the record stays resumable. A Ctrl-C may land anywhere here,
    even inside the abort: every step is inside the ``try``."""
    abort = False
    while True:
        try:
            if abort:
                abort = False
                supervisor.report("operator", CTRL_C, abort=False)
                engine.abort(CTRL_C)
            return engine.wait()
        except KeyboardInterrupt:
            abort = True


def _station(record: Record | None, station_path: Path | None) -> Station:
    """The station to run on: the one named; on a resume without one, the snapshot's own text."""
    if record is None:
        return load_station(station_path or DEFAULT_STATION)
    snapshot = record.snapshot
    if station_path is None:
        saved = record.directory / STATION_COPY
        if not saved.exists() or saved.read_text() != snapshot["station_text"]:
            record.write_text(STATION_COPY, snapshot["station_text"])
        return load_station(saved)
    station = load_station(station_path)
    differs = station_differences(started_station(snapshot["station_text"]), station)  # the record untouched
    if differs:
        raise ConfigError(station_path, ", ".join(differs), "the station the campaign started with "
                          f"({snapshot.get('station_file')}; leave --station out to use it)")
    return station


def _check_unit(record: Record, unit: UnitDriver) -> None:
    """A resumed campaign goes on with the very unit it started with (read again at every attempt)."""
    started = record.snapshot["unit"]
    written = record.finished.get("write", {}).get("coefficients", {}).get("version")
    expected = {"serial_number": started["serial_number"], "model": started["model"],
                "firmware": started["firmware"],
                "calibration_version": started["calibration_version"] if written is None else written}
    found = asdict(unit.identity())
    differs = [f"{key} {found[key]!r} (the campaign's: {value!r})" for key, value in expected.items()
               if found[key] != value]
    if differs:
        raise ConfigError(record.directory, "unit", "the unit the campaign started with; this one differs in "
                          + ", ".join(differs))


def _record_and_parameters(module: ModuleType, procedure: str, assignments: list[str],
                           resume: Path | None) -> tuple[Record | None, dict[str, Any]]:
    given = parse_assignments(list(assignments))
    if resume is None:
        return None, module.PARAMETERS.resolve(given)
    record = Record.open(resume)
    check_resumable(record)  # finished, approved or changed by hand: refused before any frame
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


def _incoming() -> Path:
    """A private directory for a new record until the unit's serial names the record's place."""
    return REPO_ROOT / "reports" / ".incoming" / f"{campaign_id()}-{uuid.uuid4().hex[:8]}"


def _open(station: Station, sim_unit: Path | None, record: Record | None, incoming: Path, named: bool,
          stack: contextlib.ExitStack, ask: Ask | None,
          accept: Callable[[Any, UnitDriver], None]) -> tuple[Any, UnitDriver, Path]:
    """The station's table, then its unit (so the table's start-up does not stall an unthrottled unit
    being watched for silence), both logging into the record directory, named once the unit is known
    and accepted (``accept`` raises to refuse it; a refused new record leaves no directory behind)."""
    incoming.mkdir(parents=True, exist_ok=True)
    attempt = sum(1 for _ in incoming.glob("unit*.sgraw"))
    suffix = f"-{attempt}" if attempt else ""
    serial_log = incoming / SERIAL_LOG.replace(".sgraw", f"{suffix}.sgraw")
    can_log = incoming / CAN_LOG.replace(".asc", f"{suffix}.asc")
    try:
        table, unit = open_station(station, stack, sim_unit=sim_unit, can_log=can_log, serial_log=serial_log, ask=ask)
        accept(table, unit)
    except BaseException:
        if record is None and not named:
            shutil.rmtree(incoming, ignore_errors=True)  # a refused start leaves no empty record behind
        elif record is None:  # --out: its logs go (the lock removes the directory if it made it)
            for log in (serial_log, can_log):
                log.unlink(missing_ok=True)
        raise
    directory = incoming
    if record is None and not named:
        directory = _free(REPO_ROOT / "reports" / path_segment(unit.identity().serial_number)
                          / incoming.name.split("-")[0])
        directory.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(incoming, directory)  # the open serial and CAN logs (and the lock) follow the rename
    return table, unit, directory


def path_segment(serial: str) -> str:
    """A unit serial as one safe directory name: the serial comes from the unit (untrusted), and
    ``../x`` or ``/abs`` must never place a record outside reports/."""
    segment = re.sub(r"[^A-Za-z0-9._-]", "_", serial).strip(".")
    return segment or "unnamed-unit"


def _free(directory: Path) -> Path:
    """``directory``, or with a suffix if a campaign of the same unit started in the same second."""
    candidate, n = directory, 1
    while candidate.exists():
        n += 1
        candidate = directory.with_name(f"{directory.name}-{n}")
    return candidate


def history_target(given: str | Path | None, station: Station, lab_history: str) -> str | Path:
    """Where the campaign's history row goes: ``--history`` > the station's ``[station] history`` > the lab's
    ``[history] url`` > reports/history.sqlite (issue 18)."""
    return given if given is not None else station.history or lab_history or HISTORY


def check_standard_warnings(history: str | Path, station: Station) -> list[str]:
    """One warning per chart of the station's check standards out of control at its latest campaign, before a
    campaign starts on it (and again at its end, in the CLI). An unreadable history warns, never stops it."""
    if not station.control_chart.check_standards:
        return []
    try:
        charts = station_alarms(History(history), station=station.name, config=station.control_chart)
    except HistoryError as exc:
        return [f"the station's check standards could not be read from the history: {exc}"]
    return [f"check standard {chart.summary()}" for chart in charts]


def station_history(station: Station) -> str | Path:
    """The history a station's campaigns go to when none is given (for the GUI and ``bench history``)."""
    lab = lab_of(station.source, station.lab)
    return history_target(None, station, lab.history if lab else "")


def lookup_lab_history(record: Record | None) -> str:
    """A resumed campaign's lab database, as its snapshot recorded the lab."""
    lab = (record.snapshot.get("lab") or {}) if record is not None else {}
    return str(lab.get("history") or "")


def _with_lab_rule(module: ModuleType, assignments: list[str], rule: dict[str, Any]) -> Any:
    """The parameters with the lab's decision rule as the default of the rule parameters the procedure declares
    (``--param`` still wins)."""
    given = parse_assignments(list(assignments))
    declared = module.PARAMETERS.declared
    return module.PARAMETERS.resolve({**{k: v for k, v in rule.items() if k in declared}, **given})


def _snapshot(station: Station, module: ModuleType, procedure: str, params: dict[str, Any],
              unit: UnitDriver, lab: Lab | None, operator: str, sim_unit: Path | None) -> dict[str, Any]:
    """What the campaign ran with (the record's snapshot.json): procedure, parameters, station, unit, software,
    and what its report takes from the procedure script."""
    snapshot = {"procedure": procedure, "procedure_doc": (module.__doc__ or "").strip(), "parameters": dict(params),
            "operator": operator.strip(), "lab": lab.to_dict() if lab else None,
            "station_file": str(station.source), "station_text": Path(station.source).read_text(),
            "station_digest": station_digest(station), "unit": asdict(unit.identity()), **describe(unit),
            "software": software_identity(REPO_ROOT), "started": campaign_id(), "report": report_needs(module)}
    if station.simulation is not None:
        unit_file = Path(sim_unit or station.simulation.unit)
        snapshot["simulated_unit"] = {"file": str(unit_file), "text": unit_file.read_text()}
    return snapshot


def report_needs(module: ModuleType) -> dict[str, Any]:
    """What the report takes from the procedure script, kept in the record so that the record renders as it
    was run when the script has changed or gone: its report kind and its parameters' units and descriptions."""
    kind = getattr(module, "REPORT_KIND", None)
    return {"kind": list(kind) if kind else None,
            "parameters": {name: {"unit": p.unit, "doc": p.doc} for name, p in module.PARAMETERS.declared.items()}}
