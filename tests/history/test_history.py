"""The campaign history on SQLite and PostgreSQL: rows, queries, begin/finish, queued rows, rebuild."""

import json
import sqlite3
import subprocess
import sys
import time

import pytest

from bench.checked_toml import ConfigError
from bench.history import Entry, History, HistoryError, entry_from_record, key_figures

STATION_TEXT = '[station]\nname = "{name}"\n'


def entry(path, unit="U1", procedure="acceptance", started="20261213T200000Z", ended="", verdict="UNFINISHED",
          figures=None, station="sim"):
    return Entry(path, unit, procedure, started, ended, verdict, figures or {}, station, "SG-1", "bench-a")


def make_record(directory, *, unit="U1", station="sim", procedure="run_to_run", started="20261213T200000Z",
                results=None):
    directory.mkdir(parents=True)
    snapshot = {"procedure": procedure, "started": started, "station_file": f"fixtures/stations/{station}.toml",
                "station_text": STATION_TEXT.format(name=station),
                "unit": {"serial_number": unit, "model": "SG-1", "firmware": "1.0"}}
    (directory / "snapshot.json").write_text(json.dumps(snapshot))
    (directory / "results.jsonl").write_text("")
    if results is not None:
        (directory / "results.json").write_text(json.dumps(results))
    return directory


def test_rows_carry_each_sections_headline_figures_and_a_resumed_campaign_updates_its_row(database, tmp_path):
    history = History(database, queue_dir=tmp_path / "queue")
    figures = [("max_abs_gyro_bias_dph", 0.3), ("max_abs_accel_bias_ug", 700.0), ("table_azimuth_offset_deg", 0.08),
               *(("max_gyro_arw_deg_rth", v) for v in (0.0016, 0.0017, 0.0015)),
               ("max_gyro_bias_instability_dph", 0.001), (None, 5.0)]
    results = {"verdict": "FAIL", "measurements": [{"name": f"m{i}", "value": v, "figure": f}
                                                   for i, (f, v) in enumerate(figures)]}
    assert history.begin(entry("reports/U1/a", procedure="calibration")).written
    assert history.finish(entry("reports/U1/a", procedure="calibration", ended="20261213T210000Z", verdict="FAIL",
                                figures=key_figures(results))).written
    assert history.begin(entry("reports/U1/a", procedure="calibration")).written  # a resume keeps the row
    rows = history.entries()
    assert len(rows) == 1 and rows[0].verdict == "FAIL" and rows[0].ended == "20261213T210000Z"
    assert rows[0].key_figures == {"max_abs_gyro_bias_dph": 0.3, "max_abs_accel_bias_ug": 700.0,
                                   "table_azimuth_offset_deg": 0.08, "max_gyro_arw_deg_rth": 0.0017,
                                   "max_gyro_bias_instability_dph": 0.001}
    assert (rows[0].station, rows[0].unit_model, rows[0].host) == ("sim", "SG-1", "bench-a")
    assert key_figures(None) == {}


def test_queries_by_unit_station_procedure_verdict_and_date(database, tmp_path):
    history = History(database, queue_dir=tmp_path / "queue")
    rows = [entry("r/1", "U1", "acceptance", "20261201T080000Z", "20261201T090000Z", "PASS", {"x": 1.0}, "sim"),
            entry("r/2", "U1", "run_to_run", "20261202T080000Z", "20261202T090000Z", "FAIL", {"x": 2.0}, "kpa5"),
            entry("r/3", "U2", "acceptance", "20261203T235959Z", "", "UNFINISHED", {}, "sim"),
            entry("r/4", "U1", "acceptance", "20261204T000000Z", "20261204T010000Z", "PASS", {"x": 3.0}, "sim")]
    for row in reversed(rows):
        history.finish(row)
    paths = lambda **query: [e.record_path for e in history.entries(**query)]  # noqa: E731
    assert paths() == ["r/1", "r/2", "r/3", "r/4"]  # oldest first, whatever order they were written in
    assert paths(unit="U1") == ["r/1", "r/2", "r/4"]
    assert paths(station="sim", procedure="acceptance") == ["r/1", "r/3", "r/4"]
    assert paths(verdict="PASS") == ["r/1", "r/4"]
    assert paths(since="2026-12-02", until="2026-12-03") == ["r/2", "r/3"]  # until a date: that whole day
    assert paths(until="20261203T080000Z") == ["r/1", "r/2"]
    assert [e.key_figures["x"] for e in history.entries(unit="U1", station="sim")] == [1.0, 3.0]
    with pytest.raises(ConfigError, match="--since"):
        history.entries(since="last tuesday")


def test_a_database_that_is_down_queues_the_row_and_the_next_write_delivers_it(proxy, tmp_path):
    history = History(proxy.url, timeout_s=2.0, queue_dir=tmp_path / "queue")
    assert history.begin(entry("r/1")).written
    proxy.cut()
    started = time.monotonic()
    finished = history.finish(entry("r/1", ended="20261213T210000Z", verdict="PASS", figures={"x": 1.0}))
    other = history.begin(entry("r/2", "U2"))
    assert not finished.written and finished.queued.is_file() and str(finished.queued) in finished.message
    assert not other.written  # retried until the deadline, then queued
    assert time.monotonic() - started < 40.0  # a hang guard only, 10x the two writes' timeout_s
    with pytest.raises(HistoryError, match="reachable"):
        History(proxy.url, timeout_s=1.0).entries()
    proxy.restore()
    note = History(proxy.url, queue_dir=tmp_path / "queue").begin(entry("r/3", "U3"))
    assert note.written and "2 queued rows" in note.message
    rows = {e.record_path: e.verdict for e in History(proxy.url).entries()}
    assert rows == {"r/1": "PASS", "r/2": "UNFINISHED", "r/3": "UNFINISHED"}
    assert list((tmp_path / "queue").iterdir()) == []


def test_a_history_another_process_holds_locked_is_waited_for_then_the_row_is_queued(tmp_path):
    path = tmp_path / "history.sqlite"
    History(path, queue_dir=tmp_path / "queue").begin(entry("r/1"))
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sqlite3, sys, time\n"
        f"db = sqlite3.connect({str(path)!r}, isolation_level=None)\n"
        "db.execute('BEGIN EXCLUSIVE'); print('locked', flush=True); time.sleep(30)")],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        history = History(path, timeout_s=1.5, queue_dir=tmp_path / "queue")
        started = time.monotonic()
        written = history.finish(entry("r/1", ended="20261213T210000Z", verdict="PASS"))
        waited = time.monotonic() - started
        assert not written.written and written.queued.is_file()
        assert waited > 1.4  # waited for the lock as long as timeout_s said, then queued
        assert waited < 15.0  # a hang guard only, 10x timeout_s
        with pytest.raises(HistoryError, match="locked"):
            History(path, timeout_s=1.0).entries()
    finally:
        holder.kill()
        holder.wait()
    assert History(path, queue_dir=tmp_path / "queue").flush() == 1
    assert [e.verdict for e in History(path).entries()] == ["PASS"]


def test_damaged_or_foreign_files_are_errors_naming_them_and_reading_creates_nothing(tmp_path):
    missing = tmp_path / "no" / "such" / "histroy.sqlite"
    assert History(missing).entries() == []  # nothing to read yet (the CLI calls a misspelt path an error)
    assert not (tmp_path / "no").exists()
    garbage = tmp_path / "notes.txt"
    garbage.write_text("not a database")
    with pytest.raises(HistoryError, match="not one"):
        History(garbage).entries()
    corrupted = tmp_path / "corrupted.sqlite"
    History(corrupted, queue_dir=tmp_path / "queue").begin(entry("r/1"))
    data = bytearray(corrupted.read_bytes())
    data[100:] = b"\xff" * (len(data) - 100)
    corrupted.write_bytes(bytes(data))
    with pytest.raises(HistoryError, match=str(corrupted)):
        History(corrupted).entries()
    foreign = tmp_path / "foreign.sqlite"
    with sqlite3.connect(foreign) as db:
        db.execute("CREATE TABLE stock (item TEXT)")
    with pytest.raises(HistoryError, match="no campaigns table"):
        History(foreign).entries()
    queued = History(foreign, queue_dir=tmp_path / "queue").finish(entry("r/2"))
    assert not queued.written and queued.queued.is_file()  # a campaign is never failed by its history
    with sqlite3.connect(foreign) as db:
        assert db.execute("SELECT name FROM sqlite_master").fetchall() == [("stock",)]


def test_rebuild_from_the_records_alone(database, tmp_path):
    reports = tmp_path / "reports"
    make_record(reports / "U1" / "20261201T080000Z", started="20261201T080000Z", results={
        "verdict": "PASS", "measurements": [{"name": "sigma", "value": 0.05, "figure": "sigma_heading_deg"},
                                            {"name": "spread", "value": 0.2, "figure": "spread_heading_deg"}]})
    make_record(reports / "U2" / "20261202T080000Z", unit="U2", station="kpa5", started="20261202T080000Z")
    broken = reports / "U3" / "20261203T080000Z"
    broken.mkdir(parents=True)
    (broken / "snapshot.json").write_text('{"procedure": "acc')
    history = History(database, queue_dir=tmp_path / "queue")
    rebuilt = history.rebuild([reports])
    assert len(rebuilt.entries) == 2 and len(rebuilt.problems) == 1 and str(broken / "snapshot.json") in \
        rebuilt.problems[0]
    rows = history.entries()
    assert [(e.unit_serial, e.station, e.verdict, e.key_figures) for e in rows] == [
        ("U1", "sim", "PASS", {"sigma_heading_deg": 0.05, "spread_heading_deg": 0.2}),
        ("U2", "kpa5", "UNFINISHED", {})]
    assert rows[0].record_path == str(reports / "U1" / "20261201T080000Z")
    assert history.rebuild([reports]).entries and len(history.entries()) == 2  # idempotent: one row a record
    assert entry_from_record(reports / "U1" / "20261201T080000Z").host == rows[0].host  # the runner's key
