"""A write that failed, named for an operator: a full disk says so, with the space left where it went.

Every log the bench keeps (the CAN log, the unit's raw bytes) is written while the table moves; when one of
those writes fails the table is stopped, and the cause must be the disk's (not a lost port or bus).
"""

from __future__ import annotations

import errno
import shutil
from pathlib import Path

DISK_FULL = (errno.ENOSPC, errno.EDQUOT)


def write_failure(path: Path, exc: OSError) -> str:
    """The cause of ``exc`` raised writing ``path``: "disk full: 0.4 MB free on DIR" for a full disk or quota,
    the file-size limit for EFBIG, else what the system said."""
    if exc.errno in DISK_FULL:
        return f"disk full: {free_mb(path.parent):.1f} MB free on {path.parent} (writing {path.name})"
    if exc.errno == errno.EFBIG:
        return f"file size limit reached writing {path} ({exc.strerror})"
    return f"could not write {path}: {exc}"


def free_mb(directory: Path) -> float:
    """Space left to an unprivileged writer in ``directory`` (or its nearest existing parent), MB."""
    for candidate in (directory, *directory.parents):
        if candidate.exists():
            return shutil.disk_usage(candidate).free / 1e6
    return 0.0
