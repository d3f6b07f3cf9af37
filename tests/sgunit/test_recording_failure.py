"""A failed write of the unit's raw recording (a full disk) is the unit link's failure, named as the disk's, never as
a lost port."""

from __future__ import annotations

import errno
import threading
import time

from bench.sgunit.driver import UnitDriver
from bench.sgunit.errors import UnitRecordingFailed


class FullDisk:
    def __init__(self, file) -> None:  # noqa: ANN001
        self._file = file

    def write(self, data: bytes) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")

    def __getattr__(self, name: str) -> object:
        return getattr(self._file, name)


def test_a_full_disk_under_the_raw_recording_names_the_disk(driver: UnitDriver, tmp_path) -> None:
    failures = []
    threading.excepthook, hook = (lambda args: failures.append(args)), threading.excepthook
    try:
        driver.identity()  # the stream runs
        recorder = driver.recorder
        recorder._file = FullDisk(recorder._file)
        deadline = time.monotonic() + 10.0
        while driver.failure is None and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        threading.excepthook = hook
    assert isinstance(driver.failure, UnitRecordingFailed), driver.failure
    assert str(driver.failure).startswith(f"the unit's raw recording failed: disk full: "), driver.failure
    assert f"MB free on {tmp_path}" in str(driver.failure)
    assert "went away" not in str(driver.failure)
    assert failures == []
