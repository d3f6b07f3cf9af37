"""Disk space for a record: refused at the start below what the campaign will write, stopped at a low-water mark.

A full disk mid-campaign tears logs and breaks every thread that writes (the serial and CAN recorders, the
event log): the bench refuses to start below the record's expected size and stops the campaign, safely and
resumably, once the free space on the record's file system falls below :data:`LOW_WATER` — enough left for
the campaign's ending (the fault line, the last events, the raw logs while the drives come to rest).

The expected size is the procedure's plan times the bytes a step writes: :data:`BYTES_PER_STEP` (measured:
the acceptance's 87 steps wrote 22 MB, 20.7 MB of it the unit's serial bytes at its 10 Hz output), or a
procedure's own ``RECORD_BYTES_PER_STEP``; on a resume, this record's own bytes per step recorded so far
when they are more.
"""

from __future__ import annotations

import errno
import os
import time
from pathlib import Path
from types import ModuleType

from bench.errors import BenchError

MB = 1_000_000
BYTES_PER_STEP = 260_000
"""What one step of a campaign adds to its record, bytes (22 MB / 87 steps of the default acceptance)."""
LOW_WATER = 2 * MB
"""Free bytes below which a running campaign stops (what its ending and the drives' coming to rest write)."""
CHECK_EVERY_S = 0.2
"""Wall time between two looks at the free space (one statvfs; the guard is called far more often)."""
FULL_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
"""A write refused for space: a full file system, a quota, a file-size limit (RLIMIT_FSIZE)."""


class DiskFull(BenchError):
    """No room for the record: named with the free space, the file system, the record and how to go on."""

    def __init__(self, directory: Path, free: int, why: str = "") -> None:
        self.directory, self.free = Path(directory), free
        super().__init__(f"disk full: {free / MB:.1f} MB free on {mount_point(directory)}"
                         f"{' (' + why + ')' if why else ''}")


def free_bytes(directory: Path) -> int:
    """Free bytes an unprivileged writer may use on ``directory``'s file system (its nearest existing parent)."""
    path = Path(directory).absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    stat = os.statvfs(path)
    return stat.f_bavail * stat.f_frsize


def mount_point(directory: Path) -> Path:
    path = Path(directory).absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    while not os.path.ismount(path):
        path = path.parent
    return path


def is_disk_full(exc: BaseException) -> bool:
    return isinstance(exc, DiskFull) or (isinstance(exc, OSError) and exc.errno in FULL_ERRNOS)


def expected_bytes(module: ModuleType, steps_left: int, recorded: tuple[int, int] = (0, 0)) -> int:
    """What the rest of a campaign will write: ``steps_left`` steps at the procedure's bytes per step, or at this
    record's own rate so far (``recorded`` = (bytes, steps) of a resumed record) when that is more."""
    per_step = int(getattr(module, "RECORD_BYTES_PER_STEP", BYTES_PER_STEP))
    written, steps = recorded
    if steps:
        per_step = max(per_step, written // steps)
    return steps_left * per_step


def require_space(directory: Path, needed: int) -> None:
    """Refuse to start a campaign that the disk cannot hold (with the low-water mark kept free)."""
    free = free_bytes(directory)
    if free < needed + LOW_WATER:
        raise DiskFull(directory, free, f"the campaign will write about {needed / MB:.1f} MB and the bench keeps "
                                        f"{LOW_WATER / MB:.0f} MB free: free some space or choose another --out")


def record_bytes(directory: Path) -> int:
    return sum(p.stat().st_size for p in Path(directory).iterdir() if p.is_file())


class LowWater:
    """The running campaign's look at the free space: :meth:`check` raises DiskFull below the mark."""

    def __init__(self, directory: Path, mark: int = LOW_WATER) -> None:
        self.directory, self.mark = directory, mark
        self._next = 0.0

    def check(self) -> None:
        now = time.monotonic()
        if now < self._next:
            return
        self._next = now + CHECK_EVERY_S
        free = free_bytes(self.directory)
        if free < self.mark:
            raise DiskFull(self.directory, free, f"below the {self.mark / MB:.0f} MB the bench keeps free: "
                                                 "the campaign was stopped")


def require_room_for(directory: Path, module: ModuleType, params: object, finished: dict[str, object],
                     recorded: Path | None = None) -> None:
    """Before the station opens: the steps of ``module.plan(params)`` not yet in ``finished`` must fit on
    ``directory``'s disk (at this record's own bytes per step so far, for a resume of ``recorded``)."""
    left = [key for key in module.plan(params) if key not in finished]
    rate = (record_bytes(recorded), len(finished)) if recorded is not None else (0, 0)
    require_space(directory, expected_bytes(module, len(left), rate))


def disk_cause(record: object, cause: str) -> str:
    """The cause of an unfinished campaign, named as the disk when the record's disk is full at its end: a
    recorder's failed write reaches the bench as a consequence (a unit "port gone", a CAN log error)."""
    if cause.startswith("disk full") or "disk full" in cause:
        return cause
    directory = record.directory  # type: ignore[attr-defined]
    free = free_bytes(directory)
    latched = getattr(record, "disk_full", None)
    if latched is None and free >= LOW_WATER:
        return cause
    return f"{DiskFull(directory, free, 'a write was refused for space')}; what the bench saw then: {cause}"
