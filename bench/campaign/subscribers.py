"""What the campaign's documents (:mod:`bench.campaign.documents`) are written into: the record, the history
and the control charts. Each subscriber takes only the documents it needs."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

from bench.campaign.documents import Fault, Start, Stop
from bench.engine.events import Event
from bench.history.control_chart import record_charts
from bench.history.entry import entry_from_record
from bench.history.store import History
from bench.records.record import SUMMARY, Record, campaign_id
from bench.station.model import ControlChartConfig


class RecordWriter:
    """Every engine event into events.jsonl, the fault into faults.jsonl, and at a finished campaign's end its
    results into results.json, once (after the sections other subscribers added)."""

    def __init__(self, record: Record) -> None:
        self.record = record

    def __call__(self, document: Any) -> None:
        if isinstance(document, Event):
            self.record.log_event(document)
        elif isinstance(document, Fault):
            self.record.log_fault(asdict(document))
        elif isinstance(document, Stop) and document.summary is not None:
            self.record.write_json(SUMMARY, document.summary)


class HistoryWriter:
    """The campaign's row in the history: UNFINISHED at the start, its verdict at the end. A database that does
    not take it queues it; what the operator must know is kept in ``warnings`` (the campaign goes on: the
    record has everything)."""

    def __init__(self, history: str | Path) -> None:
        self.history = history
        self.warnings: list[str] = []

    def __call__(self, document: Any) -> None:
        if isinstance(document, (Start, Stop)):
            starting = isinstance(document, Start)
            summary = None if starting else document.summary
            entry = entry_from_record(document.record.directory, summary, ended="" if starting else campaign_id())
            store = History(self.history)
            written = store.begin(entry) if starting else store.finish(entry)
            if not written.written:
                self.warnings.append(written.message)


class ControlCharts:
    """A finished campaign's ``control_chart`` section, from the history once its row is in (subscribe after
    the :class:`HistoryWriter`, before the :class:`RecordWriter`)."""

    def __init__(self, history: str | Path, config: ControlChartConfig) -> None:
        self.history = history
        self.config = config

    def __call__(self, document: Any) -> None:
        if isinstance(document, Stop) and document.summary is not None:
            charts = record_charts(self.history, document.record.directory, document.summary, self.config)
            if charts is not None:
                document.summary["control_chart"] = charts
