"""A station's check standards ([control_chart] of its station file): read strictly, and listed by
`bench history --alarms` with the state of each at its latest campaign."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.cli.main import main
from bench.checked_toml import ConfigError
from bench.history import Entry, History
from bench.station import load_station

ROOT = Path(__file__).resolve().parents[2]


def _station(tmp_path: Path, section: str) -> Path:
    path = tmp_path / "station.toml"
    path.write_text((ROOT / "fixtures" / "stations" / "sim.toml").read_text() + f"\n[control_chart]\n{section}\n")
    return path


def test_the_check_standards_and_their_charts_are_read_from_the_station_file(tmp_path):
    config = load_station(_station(tmp_path, 'check_standards = ["CHECK-1", "CHECK-2"]\nbaseline = 5')).control_chart
    assert (config.check_standards, config.method, config.baseline) == (("CHECK-1", "CHECK-2"), "ewma", 5)
    assert load_station(ROOT / "fixtures" / "stations" / "sim.toml").control_chart.check_standards == ()


@pytest.mark.parametrize("section, key, expected", [
    ('check_standards = "CHECK-1"', "check_standards", "a list of strings"),
    ('check_standards = ["CHECK-1", "CHECK-1"]', "check_standards", "distinct, non-empty"),
    ('check_standards = [" "]', "check_standards", "distinct, non-empty"),
    ('method = "cusum"', "method", "one of 'shewhart', 'ewma'"),
    ("baseline = 1", "baseline", "a value >= 2"),
    ("limits = 3", "limits", "no such key"),
])
def test_a_bad_control_chart_section_names_the_file_and_the_key(tmp_path, section, key, expected):
    with pytest.raises(ConfigError, match=rf"station\.toml: control_chart\.{key}: expected {expected}"):
        load_station(_station(tmp_path, section))


def test_bench_history_alarms_lists_each_check_standard_and_exits_1_on_an_alarm(tmp_path, capsys):
    database = tmp_path / "history.sqlite"
    history = History(database, queue_dir=tmp_path / "q")
    for unit, values in (("CHECK-1", [0.050, 0.054] * 5 + [0.053]), ("CHECK-2", [0.050, 0.054] * 5 + [0.080])):
        for i, value in enumerate(values):
            started = f"20261203T{i:02d}00{unit[-1]}0Z"
            history.finish(Entry(f"/{unit}/{i}", unit, "run_to_run", started, started, "PASS",
                                 {"sigma_heading_deg": value}, "sim", "SG", "h"))
    watched = _station(tmp_path, 'check_standards = ["CHECK-1", "CHECK-2", "CHECK-3"]\nmethod = "shewhart"')
    assert main(["history", "--history", str(database), "--station-file", str(watched), "--alarms"]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("in control: CHECK-1 on sim, sigma_heading_deg (shewhart)")
    assert lines[1].startswith("OUT OF CONTROL: CHECK-2 on sim, sigma_heading_deg (shewhart)")
    assert lines[2] == "CHECK-3 on sim: fewer than two finished campaigns, nothing to chart yet"
    calm = _station(tmp_path, 'check_standards = ["CHECK-1"]')
    assert main(["history", "--history", str(database), "--station-file", str(calm), "--alarms"]) == 0
    assert main(["history", "--history", str(database), "--alarms"]) == 2
    assert "--station-file" in capsys.readouterr().err
