"""``bench unit`` against the simulated unit on a pty: info, stream (CSV), calibration write/store."""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import pytest
from fake_core import FakeCore, heading_at
from samples import CALIBRATION

from bench.cli import main as cli_main
from bench.cli import unit
from bench.checked_toml import ConfigError
from bench.sgunit import calfile
from bench.sgunit.recorder import replay
from bench.sim.unit.serial_server import SerialServer


def run(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="bench")
    unit.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["unit", *argv])
    return args.run(args)


def test_unit_is_a_bench_command() -> None:
    assert "unit" in cli_main.COMMANDS


def test_info_json(server: SerialServer, capsys: pytest.CaptureFixture[str]) -> None:
    assert run("info", "--port", server.url, "--baudrate", "921600", "--json") == 0
    out = json.loads(capsys.readouterr().out)
    assert out["identity"]["serial_number"] == "SG-TEST-0001"
    assert out["calibration"]["gyro"]["bias_deg_h"] == [0.0, 0.0, 0.0]


def test_stream_to_csv_covers_the_unit_seconds(server: SerialServer, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    out_csv, rec = tmp_path / "stream.csv", tmp_path / "stream.sgraw"
    assert run("stream", "--port", server.url, "--seconds", "30", "--csv", str(out_csv), "--record", str(rec),
               "--attitude-rate", "10", "--raw-rate", "100", "--json") == 0
    summary = json.loads(capsys.readouterr().out)
    rows = list(csv.DictReader(out_csv.open()))
    attitude = [r for r in rows if r["kind"] == "attitude"]
    raw = [r for r in rows if r["kind"] == "raw"]
    span = float(rows[-1]["time_s"]) - float(rows[0]["time_s"])
    assert 29.9 <= span <= 30.0 + 1e-9 and len(attitude) >= 299 and len(raw) >= 2990
    assert summary["messages"]["attitude"] == len(attitude) and summary["link"]["crc_errors"] == 0
    for r in attitude[::50]:
        t_us = round(float(r["time_s"]) * 1e6)
        assert float(r["heading_deg"]) == pytest.approx(heading_at(t_us, 30.0, 0.01), abs=2e-7)
    messages, stats = replay(rec)
    assert stats.frames >= len(rows) and stats.crc_errors == 0


def test_calibration_write_and_store(server: SerialServer, core: FakeCore, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(calfile.to_dict(CALIBRATION)))
    assert run("calibration", "--port", server.url, "--write", str(path), "--store", "--json") == 0
    out = json.loads(capsys.readouterr().out)
    assert out["version"] == 1 and calfile.to_dict(core.stored)["gyro"] == out["gyro"]
    assert calfile.load(path) == type(CALIBRATION)(CALIBRATION.gyro, CALIBRATION.accel)


def test_bad_calibration_file_names_the_key(tmp_path: Path) -> None:
    data = calfile.to_dict(CALIBRATION)
    data["accel"]["misalignment_mrad"][1][1] = 0.5
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=r"accel\.misalignment_mrad.*zeros on the diagonal"):
        calfile.load(path)
    del data["accel"]["misalignment_mrad"]
    path.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=r"accel\.misalignment_mrad.*required"):
        calfile.load(path)


def test_no_port_is_a_clear_error() -> None:
    with pytest.raises(ConfigError, match="--port"):
        run("info")


def test_vanished_port_exits_2_with_one_message(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main.main(["unit", "info", "--port", str(tmp_path / "ttyNONE")]) == 2  # issue 16.2
    err = capsys.readouterr().err
    assert err.startswith("bench: error: cannot open") and err.count("[Errno") == 1


STATIONS = Path(__file__).parents[2] / "fixtures" / "stations"


def test_station_file_supplies_the_port(capsys: pytest.CaptureFixture[str]) -> None:
    assert run("info", "--station", str(STATIONS / "sim.toml"), "--json") == 0  # simulated: started in-process
    assert json.loads(capsys.readouterr().out)["identity"]["serial_number"] == "SIM-PAPER-0001"
    assert cli_main.main(["unit", "info", "--station", str(STATIONS / "socketcan-lab.toml")]) == 2  # no ttyUSB0
    assert "/dev/ttyUSB0" in capsys.readouterr().err


def test_bench_process_reads_the_simulated_unit_by_its_pty_path(server: SerialServer) -> None:
    """The real entry point, in another process, opens the pty exactly as it would open hardware."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "unit", "info", "--port", server.url, "--json"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["identity"]["model"] == "FakeCore"


def test_stream_csv_has_no_nmea_rows_from_before_its_window(core: FakeCore, tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    """Finding 6: each sentence follows the attitude frame of its sample; none from before the window."""
    from bench.sim.unit.core_interface import OutputConfig

    out_csv = tmp_path / "stream.csv"
    with SerialServer(core, output=OutputConfig(attitude_rate_hz=100, nmea_rate_hz=10)) as server:
        assert run("stream", "--port", server.url, "--seconds", "5", "--csv", str(out_csv), "--json",
                   "--attitude-rate", "100", "--nmea-rate", "10") == 0  # sentences flow during the command
    rows = list(csv.DictReader(out_csv.open()))
    assert rows[0]["kind"] == "attitude"
    start = float(rows[0]["time_s"])
    last_attitude = None
    for row in rows:
        if row["kind"] == "attitude":
            last_attitude = round(float(row["time_s"]) * 1000)
        else:
            assert last_attitude % 100 == 0 and last_attitude >= round(start * 1000)
    assert sum(r["kind"] == "nmea" for r in rows) == 2 * sum(r["kind"] == "attitude" and
                                                             round(float(r["time_s"]) * 1000) % 100 == 0
                                                             for r in rows)
