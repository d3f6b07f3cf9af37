"""The history's one error: a database that cannot be read, named with what was expected of it."""

from __future__ import annotations

from bench.checked_toml import ConfigError


class HistoryError(ConfigError):
    """A history database that is missing, locked, corrupted or not a database (the CLI's exit 2)."""
