"""Every station value the master writes to a drive is bounded when the file is read, by the data type of the object
it lands in (in counts) and by physics, naming the file and the key, before any frame; a failure while closing a
table whose start failed never hides the first cause."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from bench.station import load_station
from bench.turntable import connect
from bench.turntable.master import Master

ROOT = Path(__file__).resolve().parents[2]
STATION = ROOT / "fixtures" / "stations" / "sim.toml"


@pytest.mark.parametrize("old, new, expected", [
    ("max_accel_deg_s2 = 120.0", "max_accel_deg_s2 = 1e308", "at most 92160: in counts it lands in 0x6085"),
    ("max_accel_deg_s2 = 120.0", "max_accel_deg_s2 = 1e5", "at most 92160: in counts it lands in 0x6085"),
    ("max_accel_deg_s2 = 120.0", "max_accel_deg_s2 = 5e4", "at most 36000 (100 rev/s^2"),
    ("max_jerk_deg_s3 = 1200.0", "max_jerk_deg_s3 = 1e308", "at most 184320: in counts it lands in 0x60A4"),
    ("position_window_arcsec = 2.0", "position_window_arcsec = 1e308", "lands in 0x6067 position window"),
    ("position_window_arcsec = 2.0", "position_window_arcsec = 7200.0", "at most 3600 (a degree"),
    ("following_error_window_deg = 0.05", "following_error_window_deg = 1e9", "lands in 0x6065"),
    ("max_rate_deg_s = 60.0", "max_rate_deg_s = 20000.0", "at most 10000"),
])
def test_a_value_beyond_its_object_or_physics_is_refused_before_any_frame(tmp_path, old, new, expected):
    text = STATION.read_text()
    assert old in text
    station = tmp_path / "station.toml"
    station.write_text(text.replace(old, new, 1))
    log = tmp_path / "can.asc"
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "table", "move", "--station", str(station),
                           "--outer", "10", "--can-log", str(log)], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    key = new.split(" = ")[0]
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("bench: error: "), done.stderr
    assert str(station) in lines[0] and f"turntable.outer.{key}" in lines[0] and expected in lines[0], lines[0]
    assert not log.exists()  # no bus opened, no frame sent


def test_a_failure_closing_after_a_failed_start_is_chained_to_the_first_cause(tmp_path, monkeypatch):
    def refused_start(table) -> None:  # noqa: ANN001
        raise OverflowError("0x6085 quick stop deceleration: the first cause")

    def broken_close(master: Master) -> None:
        original_close(master)
        raise KeyError("24640 not found in map")
    original_close = Master.close
    monkeypatch.setattr(connect.Turntable, "start", refused_start)
    monkeypatch.setattr(Master, "close", broken_close)
    from bench.sim.table.connect import open_simulated_turntable

    with pytest.raises(OverflowError, match="the first cause") as caught:
        open_simulated_turntable(load_station(STATION), tmp_path / "can.asc")
    assert any("KeyError" in note and "24640 not found in map" in note for note in caught.value.__notes__)
