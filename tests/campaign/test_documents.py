"""The campaign's documents and their subscribers: the record writer keeps every engine event and the fault,
and writes results.json once, at the stop, with what the subscribers before it added (the control charts)."""

from __future__ import annotations

import json

from bench.campaign.documents import Fault, Start, Stop, Stream
from bench.campaign.subscribers import RecordWriter
from bench.engine.events import LogLine
from bench.records.record import FAULTS, SUMMARY, Record


def _record(tmp_path):
    return Record.create(tmp_path / "record", {"procedure": "noise", "unit": {"serial_number": "SG-1"}})


def test_results_are_written_once_at_the_stop_with_the_sections_added_before(tmp_path, monkeypatch):
    record = _record(tmp_path)
    writes = []
    original = record.write_json
    monkeypatch.setattr(record, "write_json", lambda name, data: (writes.append(name), original(name, data)))
    seen = []

    def charts(document):  # as ControlCharts does: adds its section to the stop's summary
        seen.append(type(document).__name__)
        if isinstance(document, Stop) and document.summary is not None:
            document.summary["control_chart"] = {"alarm": False}

    stream = Stream([charts, RecordWriter(record)])
    stream.emit(Start(record, "noise"))
    stream.emit(LogLine("info", "a step"))
    assert not (record.directory / SUMMARY).exists()
    stream.emit(Stop(record, "noise", {"verdict": "PASS"}))
    assert writes == [SUMMARY]
    assert json.loads((record.directory / SUMMARY).read_text()) == {"verdict": "PASS", "control_chart": {"alarm": False}}
    assert seen == ["Start", "LogLine", "Stop"]
    assert "a step" in (record.directory / "events.jsonl").read_text()


def test_an_unfinished_campaign_keeps_its_fault_and_writes_no_results(tmp_path):
    record = _record(tmp_path)
    stream = Stream([RecordWriter(record)])
    stream.emit(Fault("table", "axis inner: drive in FAULT", 12.5, 1.0))
    stream.emit(Stop(record, "noise", None))
    assert not (record.directory / SUMMARY).exists()
    fault = json.loads((record.directory / FAULTS).read_text().splitlines()[-1])
    assert fault == {"source": "table", "cause": "axis inner: drive in FAULT", "station_time": 12.5, "wall_time": 1.0}
