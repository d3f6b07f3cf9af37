"""The campaign history, where the runner and the GUI find it (it lives in bench.history)."""

from bench.history import Entry, History, HistoryError, Written, entry_from_record, key_figures

__all__ = ["Entry", "History", "HistoryError", "Written", "entry_from_record", "key_figures"]
