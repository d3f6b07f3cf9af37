"""An exclusive lock on a record directory for the whole of a campaign.

A second ``bench run --out DIR`` or ``--resume DIR`` on a record that a live process holds is refused
before it opens the station (on hardware an NMT reset of the drives under a running campaign), and
the refusal names the holder's pid. The lock is ``fcntl.flock`` on ``.lock`` in the directory: the
kernel drops it when its holder dies, however it dies, so a SIGKILLed campaign never leaves a stale
lock; the pid written in the file is only for the message.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

from bench.records.record import LOCK, RecordError


class RecordLock:
    """Held from :meth:`acquire` to :meth:`release` (or the process's end)."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self._fd: int | None = None
        self._created = False

    def acquire(self) -> RecordLock:
        self._created = not self.directory.exists()
        self.directory.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.directory / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
                os.close(fd)
                raise RecordError(self.directory, "", "a record no other campaign is using "
                                  f"(process {holder} holds it: wait for it to end, or stop it)") from None
            if _same_file(fd, self.directory / LOCK):
                break
            os.close(fd)  # its holder removed it as we opened it: take the lock on the file there now
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    @classmethod
    def refuse_if_held(cls, directory: Path) -> None:
        """Raise the lock's RecordError if a live campaign holds ``directory`` (its running campaign is the
        first thing to say about a record, before what its files hold); the record is left as it is."""
        try:
            fd = os.open(directory / LOCK, os.O_RDONLY)
        except FileNotFoundError:
            return
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
            raise RecordError(directory, "", "a record no other campaign is using "
                              f"(process {holder} holds it: wait for it to end, or stop it)") from None
        finally:
            os.close(fd)

    def release(self) -> None:
        if self._fd is not None:
            path = _path_of(self._fd) or self.directory / LOCK  # the directory may have been renamed since
            if _same_file(self._fd, path):
                path.unlink()
            os.close(self._fd)  # closing the descriptor drops the flock
            self._fd = None
            if self._created and self.directory.is_dir() and not any(self.directory.iterdir()):
                self.directory.rmdir()  # a start refused before the record was written leaves nothing

    def __enter__(self) -> RecordLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def _same_file(fd: int, path: Path) -> bool:
    try:
        return os.path.samestat(os.fstat(fd), os.stat(path))
    except FileNotFoundError:
        return False


def _path_of(fd: int) -> Path | None:
    """Where the open file is now (Linux's /proc: the directory may have been renamed under it)."""
    try:
        return Path(os.readlink(f"/proc/self/fd/{fd}"))
    except OSError:
        return None
