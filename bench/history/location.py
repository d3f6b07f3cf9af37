"""Where a history is: a database URL from a path or a URL, checked before anything is created in it."""

from __future__ import annotations

from pathlib import Path

import sqlalchemy as sa
from sqlalchemy.engine import URL

from bench.history.errors import HistoryError

SQLITE_HEADER = b"SQLite format 3\x00"
DIALECTS = ("sqlite", "postgresql")


def database_url(target: str | Path) -> URL:
    """``sqlite:///…`` or ``postgresql+psycopg://…`` as given, a plain path as an SQLite file's URL."""
    text = str(target)
    if "://" not in text:
        return URL.create("sqlite", database=str(Path(text).absolute()))
    try:
        url = sa.make_url(text)
    except sa.exc.ArgumentError:
        raise HistoryError("--history", "", "a database URL (sqlite:///PATH or postgresql+psycopg://…) or a path",
                           text) from None
    if url.get_backend_name() not in DIALECTS:
        raise HistoryError("--history", "", "an SQLite or PostgreSQL database URL", url.get_backend_name())
    if url.get_backend_name() == "postgresql" and url.get_driver_name() != "psycopg":
        url = url.set(drivername="postgresql+psycopg")
    return url


def sqlite_file(url: URL) -> Path | None:
    """The SQLite file of ``url`` (None for a server's database or an in-memory one)."""
    if url.get_backend_name() != "sqlite" or url.database in (None, "", ":memory:"):
        return None
    return Path(url.database)


def shown(url: URL) -> str:
    """How messages name a database: an SQLite file by its path, a server's URL without its password."""
    file = sqlite_file(url)
    return str(file) if file is not None else url.render_as_string(hide_password=True)


def readable(url: URL) -> bool:
    """Whether there is a history to read (False: no SQLite file yet, and none is made). A file that is there
    must be an SQLite database."""
    file = sqlite_file(url)
    if file is None:
        return True
    if not file.is_file():
        return False
    with file.open("rb") as handle:
        header = handle.read(len(SQLITE_HEADER))
    if header != SQLITE_HEADER:
        raise HistoryError(file, "", "an SQLite database (this file is not one)" if header else
                           "an SQLite database (this file is empty)")
    return True


def require_existing(url: URL) -> None:
    """A history named on the command line must exist: a misspelt path is an error, not a new empty database."""
    if not readable(url):
        raise HistoryError(sqlite_file(url), "", "an existing history database (nothing is created by reading; "
                                                 "a campaign creates it)")
