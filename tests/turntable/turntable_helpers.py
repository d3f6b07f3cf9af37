"""Shared helpers: simulated stations (optionally edited) and an open table per test."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.station import REPO_ROOT, Station, load_station
from bench.backends import open_table
from bench.turntable import Turntable

STATIONS = REPO_ROOT / "fixtures" / "stations"


def edited_station(tmp_path: Path, name: str = "sim.toml", replace: dict[str, str] | None = None,
                   append: str = "") -> Station:
    """A copy of a shipped station with some lines replaced (each key must be found) or appended."""
    text = (STATIONS / name).read_text()
    for old, new in (replace or {}).items():
        assert old in text, f"{old!r} not in {name}"
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text + append)
    return load_station(path)


@pytest.fixture
def table(tmp_path: Path) -> Turntable:
    with open_table(load_station(STATIONS / "sim.toml"), tmp_path / "can.asc") as opened:
        yield opened


def master_table(station: Station, tmp_path: Path, network, bus_kwargs: dict, start: bool) -> Turntable:
    """The bench's master on a hardware-paced virtual bus beside test drives on ``network``; started unless
    ``start`` is False (a failed start closes the table and the drives' network before it re-raises)."""
    from bench.turntable.master import Master
    from bench.turntable.pacing import Pacing

    master = Master(station, Pacing.hardware(station.turntable.sync_period), tmp_path / "can.asc", bus_kwargs)
    table = Turntable(station, master)
    if start:
        try:
            table.start()
        except Exception:
            table.close()
            network.disconnect()
            raise
    return table
