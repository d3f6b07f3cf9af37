"""An old-schema history (the SQLite table the bench kept before migrations) is upgraded, never broken; several
writers at once on one database lose no row."""

import os
import sqlite3
import subprocess
import sys

import sqlalchemy as sa

from bench.history import History

OLD_SCHEMA = """CREATE TABLE campaigns (
    record_path TEXT PRIMARY KEY, unit_serial TEXT NOT NULL, procedure TEXT NOT NULL, started TEXT NOT NULL,
    ended TEXT NOT NULL, verdict TEXT NOT NULL, key_figures TEXT NOT NULL)"""
OLD_ROWS = [("reports/U1/20261213T200000Z", "U1", "acceptance", "20261213T200000Z", "20261213T210000Z", "PASS",
             '{"max_abs_heading_error_deg": 0.21}'),
            ("reports/U1/20261214T200000Z", "U1", "run_to_run", "20261214T200000Z", "", "UNFINISHED", "{}")]


def old_database(url: str) -> None:
    engine = sa.create_engine(url)
    with engine.begin() as connection:
        connection.exec_driver_sql(OLD_SCHEMA)
        for row in OLD_ROWS:
            connection.exec_driver_sql("INSERT INTO campaigns VALUES (%s)" % ", ".join(f"'{v}'" for v in row))
    engine.dispose()


def test_an_old_schema_database_is_upgraded_with_its_rows(database, tmp_path):
    old_database(database)
    rows = History(database, queue_dir=tmp_path / "q").entries()
    assert [(e.record_path, e.unit_serial, e.procedure, e.started, e.ended, e.verdict, e.key_figures)
            for e in rows] == [(*row[:6], {"max_abs_heading_error_deg": 0.21} if row[5] == "PASS" else {})
                               for row in OLD_ROWS]
    engine = sa.create_engine(database)
    with engine.connect() as connection:
        assert connection.exec_driver_sql("SELECT version_num FROM alembic_version").scalar() == "0002"
        columns = {c["name"] for c in sa.inspect(connection).get_columns("campaigns")}
    engine.dispose()
    assert {"host", "station", "unit_model"} <= columns


def test_the_sqlite_file_of_an_old_bench_upgrades_in_place(tmp_path):
    path = tmp_path / "history.sqlite"
    with sqlite3.connect(path) as db:
        db.execute(OLD_SCHEMA)
        db.executemany("INSERT INTO campaigns VALUES (?, ?, ?, ?, ?, ?, ?)", OLD_ROWS)
    assert [e.verdict for e in History(path).entries()] == ["PASS", "UNFINISHED"]
    assert [e.verdict for e in History(path).entries(unit="U1")] == ["PASS", "UNFINISHED"]  # upgraded once


WRITER = """
import sys
from bench.history import Entry, History
url, name, count = sys.argv[1], sys.argv[2], int(sys.argv[3])
history = History(url, timeout_s=30.0)
for i in range(count):
    path = f"reports/{name}/{i:03d}"
    assert history.begin(Entry(path, name, "acceptance", f"20261215T10{i // 60:02d}{i % 60:02d}Z", "", "UNFINISHED",
                               {}, name, "SG", "bench-" + name)).written
    assert history.finish(Entry(path, name, "acceptance", f"20261215T10{i // 60:02d}{i % 60:02d}Z",
                                "20261215T120000Z", "PASS", {"i": i}, name, "SG", "bench-" + name)).written
"""


def test_two_benches_writing_at_once_lose_no_row(database, tmp_path):
    writers = [subprocess.Popen([sys.executable, "-c", WRITER, database, name, "25"], stderr=subprocess.PIPE,
                                text=True, env={"BENCH_HISTORY_QUEUE": str(tmp_path / name), **os.environ})
               for name in ("station-a", "station-b")]
    for w in writers:
        assert w.wait(timeout=120) == 0, w.stderr.read()
    rows = History(database).entries()
    assert len(rows) == 50 and all(e.verdict == "PASS" for e in rows)
    assert sorted({e.station for e in rows}) == ["station-a", "station-b"]
    assert sorted(e.key_figures["i"] for e in rows if e.station == "station-a") == list(range(25))
    assert not (tmp_path / "station-a").exists() and not (tmp_path / "station-b").exists()  # nothing was queued
