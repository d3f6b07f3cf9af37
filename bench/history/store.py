"""The history database: SQLAlchemy Core on SQLite (a bench's default) or PostgreSQL (a lab's), its schema
brought to the head of the Alembic migrations before first use.

Writes are retried until a deadline; a row the database does not take in time (down, locked, corrupted) is
queued in a small durable file and written by the next write that gets through, and the caller is told: a
campaign never fails because of its history. Reads never create a database or its folders.
"""

from __future__ import annotations

import datetime as dt
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import sqlalchemy as sa
from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy.dialects.postgresql import insert as postgresql_insert
from sqlalchemy.dialects.sqlite import insert as sqlite_insert
from sqlalchemy.pool import NullPool

from bench.checked_toml import ConfigError
from bench.history.entry import VERDICTS, Entry, format_time, parse_time
from bench.history.errors import HistoryError
from bench.history.location import database_url, readable, shown, sqlite_file
from bench.history.queue import BEGIN, FINISH, Queue
from bench.history.rebuild import entry_on_disk, records_under
from bench.history.schema import campaigns
from bench.station import REPO_ROOT

DEFAULT_HISTORY = REPO_ROOT / "reports" / "history.sqlite"
QUEUE_ENV = "BENCH_HISTORY_QUEUE"
"""Overrides where rows are queued (default: beside an SQLite history, else reports/history-queue)."""
MIGRATIONS = Path(__file__).parent / "migrations"
MIGRATION_LOCK = 0x62656E6368  # PostgreSQL advisory lock key ("bench"): one bench migrates at a time
T = TypeVar("T")


@dataclass(frozen=True)
class Written:
    """How a write ended: written, or queued (``queued`` the file) with ``message`` for the operator."""
    written: bool
    queued: Path | None = None
    message: str = ""


@dataclass(frozen=True)
class Rebuilt:
    entries: list[Entry]
    problems: list[str] = field(default_factory=list)
    """One message per record that could not be read (named by its file)."""


class History:
    """A campaign history at ``target``: a path (an SQLite file) or a database URL."""

    def __init__(self, target: str | Path = DEFAULT_HISTORY, *, timeout_s: float = 10.0,
                 queue_dir: Path | None = None) -> None:
        self.url = database_url(target)
        self.name = shown(self.url)
        self.timeout_s = timeout_s
        self.queue = Queue(queue_dir or _queue_directory(self.url), self.name)
        self._engine: sa.Engine | None = None
        self._schema_ready = False

    def begin(self, entry: Entry) -> Written:
        """The UNFINISHED row of a campaign that starts (a resumed campaign keeps the row it has)."""
        return self._write(entry, BEGIN)

    def finish(self, entry: Entry) -> Written:
        """The row of a campaign that ended (PASS, FAIL or UNFINISHED), replacing the one it began with."""
        return self._write(entry, FINISH)

    add = finish

    def entries(self, *, unit: str | None = None, station: str | None = None, procedure: str | None = None,
                verdict: str | None = None, since: str | None = None, until: str | None = None) -> list[Entry]:
        """Rows, oldest first (none while no SQLite file exists: reading creates nothing); ``since``/``until`` are
        dates (YYYY-MM-DD, ``until`` inclusive) or campaign ids."""
        if not readable(self.url):
            return []
        query = sa.select(campaigns).order_by(campaigns.c.started, campaigns.c.id)
        for column, value in ((campaigns.c.unit_serial, unit), (campaigns.c.station, station),
                              (campaigns.c.procedure, procedure), (campaigns.c.verdict, verdict)):
            if value is not None:
                query = query.where(column == value)
        if since is not None:
            query = query.where(campaigns.c.started >= _moment("--since", since))
        if until is not None:
            end = _moment("--until", until)
            query = query.where(campaigns.c.started < end + dt.timedelta(days=1) if len(until) == 10
                                else campaigns.c.started <= end)
        rows = self._run(lambda connection: connection.execute(query).all(), write=False)
        return [_entry(row) for row in rows]

    def flush(self) -> int:
        """Write the queued rows now (raises HistoryError if the database still cannot take them)."""
        pending = self.queue.pending()
        if not pending:
            return 0
        self._run(lambda connection: self._upsert_all(connection, pending), write=True)
        for _, entry in pending:
            self.queue.remove(entry)
        return len(pending)

    def rebuild(self, directories: Iterable[Path]) -> Rebuilt:
        """Rows from the record directories under ``directories`` alone (raises HistoryError if not written)."""
        entries, problems = [], []
        for directory in records_under(directories):
            try:
                entries.append(entry_on_disk(directory))
            except ConfigError as exc:
                problems.append(str(exc))
        self._run(lambda connection: self._upsert_all(connection, [(FINISH, e) for e in entries]), write=True)
        return Rebuilt(entries, problems)

    def _write(self, entry: Entry, kind: str) -> Written:
        pending = self.queue.pending()
        try:
            self._run(lambda connection: self._upsert_all(connection, [*pending, (kind, entry)]), write=True)
        except HistoryError as exc:
            try:
                path = self.queue.put(entry, kind)
            except OSError as error:
                return Written(False, None, f"history not written: {exc}; nor queued ({error}): "
                                            f"`bench history --rebuild {entry.record_path}` restores the row")
            return Written(False, path, f"history not written: {exc}; the row is queued in {path}, written by the "
                                        f"next campaign or `bench history --flush` (or --rebuild the record)")
        for _, queued in pending:
            self.queue.remove(queued)
        self.queue.remove(entry)
        note = f" (and {len(pending)} queued row{'s' * (len(pending) != 1)})" if pending else ""
        return Written(True, None, f"history {self.name}: row written{note}")

    @staticmethod
    def _upsert_all(connection: sa.Connection, rows: list[tuple[str, Entry]]) -> None:
        insert = postgresql_insert if connection.dialect.name == "postgresql" else sqlite_insert
        for kind, entry in rows:
            values = _row(entry)
            statement = insert(campaigns).values(**values)
            key = ["host", "record_path"]
            if kind == BEGIN:
                statement = statement.on_conflict_do_nothing(index_elements=key)
            else:
                statement = statement.on_conflict_do_update(
                    index_elements=key, set_={k: statement.excluded[k] for k in values if k not in key})
            connection.execute(statement)

    def _run(self, operation: Callable[[sa.Connection], T], *, write: bool) -> T:
        """``operation`` in one transaction, retried on a transient failure until the deadline."""
        deadline = time.monotonic() + self.timeout_s
        delay = 0.2
        while True:
            try:
                engine = self._engine_for(write)
                if not self._schema_ready:
                    self._prepare_schema(engine, write)
                with engine.connect().execution_options(sqlite_write=write) as connection, connection.begin():
                    return operation(connection)
            except (sa.exc.SQLAlchemyError, OSError) as exc:
                if _transient(exc) and time.monotonic() + delay < deadline:
                    time.sleep(delay)
                    delay = min(2 * delay, 2.0)
                    continue
                raise HistoryError(self.name, "", _expectation(exc, self.timeout_s), _message(exc)) from None

    def _engine_for(self, write: bool) -> sa.Engine:
        if self._engine is not None:
            return self._engine
        file = sqlite_file(self.url)
        if file is None:
            engine = sa.create_engine(self.url, poolclass=NullPool,
                                      connect_args={"connect_timeout": max(1, round(self.timeout_s / 2))})
        else:
            if write:
                file.parent.mkdir(parents=True, exist_ok=True)
            engine = sa.create_engine(self.url, poolclass=NullPool, connect_args={"timeout": self.timeout_s})
            # pysqlite opens no transaction for DDL and a deferred one for writes, which SQLite may refuse
            # without waiting: every transaction is begun here, a writer's as IMMEDIATE (waits for the lock)
            sa.event.listen(engine, "connect", lambda dbapi, _: setattr(dbapi, "isolation_level", None))
            sa.event.listen(engine, "begin", lambda connection: connection.exec_driver_sql(
                "BEGIN IMMEDIATE" if connection.get_execution_options().get("sqlite_write") else "BEGIN"))
        self._engine = engine
        return engine

    def _prepare_schema(self, engine: sa.Engine, write: bool) -> None:
        """The schema at the migrations' head: a new database gets it, an old one is upgraded in place."""
        config = Config()
        config.set_main_option("script_location", str(MIGRATIONS))
        head = ScriptDirectory.from_config(config).get_current_head()
        with engine.connect() as connection:
            current = MigrationContext.configure(connection).get_current_revision()
            connection.rollback()
        if current != head:
            with engine.connect().execution_options(sqlite_write=True) as connection, connection.begin():
                if connection.dialect.name == "postgresql":
                    connection.execute(sa.text("SELECT pg_advisory_xact_lock(:key)"), {"key": MIGRATION_LOCK})
                tables = set(sa.inspect(connection).get_table_names())
                if "alembic_version" not in tables:
                    if "campaigns" in tables:  # the history as the bench kept it before migrations
                        config.attributes["connection"] = connection
                        command.stamp(config, "0001")
                    elif tables or not write:
                        raise HistoryError(self.name, "", "a bench history database (it has no campaigns table)",
                                           sorted(tables) or None)
                config.attributes["connection"] = connection
                command.upgrade(config, "head")
        self._schema_ready = True


def _row(entry: Entry) -> dict[str, Any]:
    if entry.verdict not in VERDICTS:
        raise ValueError(f"verdict {entry.verdict!r}: expected one of {VERDICTS}")
    return {"host": entry.host, "record_path": entry.record_path, "station": entry.station,
            "unit_serial": entry.unit_serial, "unit_model": entry.unit_model, "procedure": entry.procedure,
            "started": parse_time(entry.started), "ended": parse_time(entry.ended) if entry.ended else None,
            "verdict": entry.verdict, "key_figures": entry.key_figures}


def _entry(row: sa.Row) -> Entry:
    return Entry(record_path=row.record_path, unit_serial=row.unit_serial, procedure=row.procedure,
                 started=format_time(row.started), ended=format_time(row.ended), verdict=row.verdict,
                 key_figures=dict(row.key_figures), station=row.station, unit_model=row.unit_model, host=row.host)


def _moment(option: str, text: str) -> dt.datetime:
    try:
        return parse_time(text)
    except ValueError:
        raise ConfigError("command line", option, "a date (YYYY-MM-DD), a date-time or a campaign id", text) from None


def _queue_directory(url: sa.URL) -> Path:
    if os.environ.get(QUEUE_ENV):
        return Path(os.environ[QUEUE_ENV])
    file = sqlite_file(url)
    return (file.parent if file is not None else REPO_ROOT / "reports") / "history-queue"


def _message(exc: BaseException) -> str:
    original = getattr(exc, "orig", None) or exc
    return str(original).strip().splitlines()[0] if str(original).strip() else type(original).__name__


def _transient(exc: BaseException) -> bool:
    """A database that is down, unreachable or locked may come back; a corrupted file or a bad schema will not."""
    if isinstance(exc, sa.exc.OperationalError):
        text = _message(exc).lower()
        return not any(s in text for s in ("not a database", "malformed", "no such table", "unable to open"))
    return isinstance(exc, sa.exc.InterfaceError)


def _expectation(exc: BaseException, timeout_s: float) -> str:
    text = _message(exc).lower()
    if "locked" in text or "busy" in text:
        return f"a history no other process holds locked (waited {timeout_s:.0f} s)"
    if "not a database" in text or "malformed" in text:
        return "an SQLite database (this file is corrupted or not one)"
    if isinstance(exc, sa.exc.OperationalError):
        return f"a reachable database (tried for {timeout_s:.0f} s)"
    return "a working bench history database"
