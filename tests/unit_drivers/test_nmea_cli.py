"""``bench unit info|stream|calibration`` on the NMEA-only station: identity from the station file, rows of
heading, attitude and rate of turn, a CSV of the window only; calibration and rate options refused."""

import argparse
import csv
import json

import pytest

from bench.cli import unit
from bench.checked_toml import ConfigError
from bench.unit_interface import MissingCapability

STATION = "fixtures/stations/sim-nmea.toml"


@pytest.fixture(autouse=True)
def _memory(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_SIM_NVM", str(tmp_path / "nvm"))


def run(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="bench")
    unit.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["unit", *argv])
    return args.run(args)


def test_info_names_the_station_files_identity_and_what_the_line_carries(capsys):
    assert run("info", "--station", STATION, "--json") == 0
    out = json.loads(capsys.readouterr().out)
    assert out["protocol"] == "nmea" and out["identity_from"] == "station file"
    assert out["identity"]["serial_number"] == "SIM-NMEA-0001" and out["identity"]["model"] == "SG-SIM NMEA"
    assert out["capabilities"] == ["attitude"] and out["calibration"] is None   # no power source opened here
    assert out["line"]["cycles"] >= 10 and out["line"]["sentences"] >= 3 * out["line"]["cycles"] - 3


def test_stream_writes_attitude_rot_and_sentence_rows_of_its_window_only(tmp_path):
    path = tmp_path / "stream.csv"
    assert run("stream", "--station", STATION, "--seconds", "2", "--csv", str(path)) == 0
    rows = list(csv.DictReader(path.open()))
    attitude = [r for r in rows if r["kind"] == "attitude"]
    times = [float(r["time_s"]) for r in attitude]
    assert 20 <= len(attitude) <= 21 and times == sorted(times) and times[-1] - times[0] == pytest.approx(2.0, abs=0.11)
    assert all(times[0] <= float(r["time_s"]) <= times[-1] for r in rows)   # nothing from before the window
    assert sum(r["kind"] == "rot" for r in rows) == pytest.approx(len(attitude), abs=1)
    sentences = [r["text"] for r in rows if r["kind"] == "nmea"]
    assert {s[:6] for s in sentences} == {"$HETHS", "$PASHR", "$HEROT"}


def test_calibration_and_rate_options_are_refused_naming_what_the_unit_lacks():
    with pytest.raises(MissingCapability, match="calibration.*nmea"):
        run("calibration", "--station", STATION)
    with pytest.raises(ConfigError, match="--raw-rate.*takes no commands"):
        run("stream", "--station", STATION, "--seconds", "1", "--raw-rate", "10")
    with pytest.raises(ConfigError, match="--attitude-rate.*10 or none"):
        run("stream", "--station", STATION, "--seconds", "1", "--attitude-rate", "100")
