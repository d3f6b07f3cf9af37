"""The campaign history: one row per campaign in an SQL database (SQLite by default, PostgreSQL for a lab),
its schema versioned by Alembic, rows that cannot be written queued and rebuildable from the records, and the
control charts of the stations' check-standard units."""

from bench.history.entry import Entry, entry_from_record, key_figures
from bench.history.errors import HistoryError
from bench.history.store import History, Written

__all__ = ["Entry", "History", "HistoryError", "Written", "entry_from_record", "key_figures"]
