"""A simulated unit's memory with two writers at once (a campaign and the one resuming it, two processes on one
unit folder): every write lands whole, none fails on the other's temporary file."""

from __future__ import annotations

import json
import threading

from bench.sim.unit.core import NonVolatileMemory


def test_two_writers_of_one_memory_never_trip_over_each_others_temporary(tmp_path):
    path = tmp_path / "SIM-0001.json"
    errors: list[BaseException] = []

    def write(start: int) -> None:
        memory = NonVolatileMemory(path)
        try:
            for n in range(start, start + 300):
                memory.count_power_on(n)
        except OSError as exc:
            errors.append(exc)

    writers = [threading.Thread(target=write, args=(k * 1000,)) for k in range(2)]
    for writer in writers:
        writer.start()
    for writer in writers:
        writer.join()
    assert not errors, errors[0]
    assert NonVolatileMemory(path).power_ons() in (299, 1299)  # the last write of one of them, whole
    assert json.loads(path.read_text()) and not list(tmp_path.glob("*.tmp"))
