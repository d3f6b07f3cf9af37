"""The history a station's campaigns go to, found from its file by the GUI and `bench history` as by `bench run`."""

from __future__ import annotations

from pathlib import Path

from bench.campaign.runner import HISTORY, station_history
from bench.cli.main import main
from bench.station import load_station

ROOT = Path(__file__).resolve().parents[2]


def _station(tmp_path: Path, header: str, lab: str | None = None) -> Path:
    text = (ROOT / "fixtures" / "stations" / "sim.toml").read_text().replace('lab = "fixtures/labs/sim-lab.toml"\n', "")
    text = text.replace('name = "sim"', f'name = "sim"\n{header}')
    station = tmp_path / "station.toml"
    station.write_text(text)
    if lab is not None:
        (tmp_path / "lab.toml").write_text(f'[lab]\nname = "L"\naddress = "A"\n\n[history]\nurl = "{lab}"\n')
    return station


def test_the_station_the_lab_and_the_default_in_that_order(tmp_path):
    own, labs = str(tmp_path / "own.sqlite"), str(tmp_path / "lab.sqlite")
    both = _station(tmp_path, f'history = "{own}"\nlab = "{tmp_path / "lab.toml"}"', lab=labs)
    assert station_history(load_station(both)) == own
    only_lab = _station(tmp_path, f'lab = "{tmp_path / "lab.toml"}"', lab=labs)
    assert station_history(load_station(only_lab)) == labs
    assert station_history(load_station(ROOT / "fixtures" / "stations" / "sim.toml")) == HISTORY


def test_bench_history_reads_the_station_files_database(tmp_path, capsys):
    own = tmp_path / "own.sqlite"
    station = _station(tmp_path, f'history = "{own}"')
    assert main(["history", "--station-file", str(station)]) == 2  # that database, which no campaign created yet
    assert str(own) in capsys.readouterr().err
