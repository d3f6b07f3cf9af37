"""``bench run acceptance`` end to end on the NMEA-only station, its SCPI supply cycling the unit's power, beside
the binary unit on the same seeds (short parameters: one pass of 6 positions, 4 runs)."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
SHORT = ["--param", "static.passes=1", "--param", "static.outer_step_deg=120", "--param", "static.middle_step_deg=60",
         "--param", "static.inner_step_deg=180", "--param", "static.dwell_s=60", "--param", "static.average_s=30",
         "--param", "run_to_run.runs=4", "--param", "run_to_run.average_s=30"]
SAME_SEEDS_DEG = 0.1
"""How far the same seeds' headings may differ between the two units: two campaigns of the same station differ
by up to ~0.02 deg (the simulated table lands commands at whatever unit time they arrive), the NMEA line rounds
to 0.001 deg; a turn-on bias draw is ~0.05 deg, a wrong decoding degrees."""


def start(tmp_path: Path, station: str) -> tuple[subprocess.Popen, Path]:
    out = tmp_path / station
    env = {**os.environ, "BENCH_SIM_NVM": str(tmp_path / f"nvm-{station}")}   # each unit from its first power-on
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", "acceptance", "--station",
                                str(ROOT / "fixtures" / "stations" / f"{station}.toml"), "--out", str(out),
                                "--history", str(tmp_path / f"{station}.sqlite"), *SHORT],
                               cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return process, out


def finished(process: subprocess.Popen, out: Path) -> dict:
    _, stderr = process.communicate(timeout=600)
    results = json.loads((out / "results.json").read_text())
    assert process.returncode == {"PASS": 0, "FAIL": 1}[results["verdict"]], stderr
    return results


@pytest.mark.slow
def test_acceptance_on_the_nmea_unit_with_the_scpi_supply_matches_the_binary_unit(tmp_path):
    nmea, binary = start(tmp_path, "sim-nmea"), start(tmp_path, "sim")
    got, reference = finished(*nmea), finished(*binary)
    record = nmea[1]
    snapshot = json.loads((record / "snapshot.json").read_text())
    assert snapshot["protocol"] == "nmea" and snapshot["power_source"] == "scpi"
    html = (record / "report.html").read_text()
    assert "<td>nmea</td>" in html and "scpi: SCPI supply BENCH-SIM" in html and "TCPIP0::127.0.0.1::" in html
    assert "<td>sg-binary</td>" in (binary[1] / "report.html").read_text()
    events = [json.loads(line) for line in (record / "events.jsonl").read_text().splitlines()]
    cycles = [e for e in events if "power cycle (scpi): the unit was off" in str(e.get("text", ""))]
    assert len(cycles) == 1 + 4   # the static characteristic's alignment, then each run's

    static, static_ref = got["static_characteristic"], reference["static_characteristic"]
    assert len(static["positions"]) == len(static_ref["positions"]) == 6
    for position, ref in zip(static["positions"], static_ref["positions"]):
        assert abs(position["heading_error_deg"] - ref["heading_error_deg"]) < SAME_SEEDS_DEG, (position, ref)
    runs, runs_ref = got["run_to_run"], reference["run_to_run"]
    assert runs["n_runs"] == runs_ref["n_runs"] == 4
    for heading, ref in zip(runs["headings_deg"], runs_ref["headings_deg"]):
        assert abs(math.remainder(heading - ref, 360.0)) < SAME_SEEDS_DEG
    # one verdict from the measurements, by the same limits as the binary unit's
    passed = (static["max_abs_heading_error_deg"] <= 0.34 and runs["sigma_heading_deg"] <= 0.054
              and runs["spread_heading_deg"] <= 0.3)
    assert got["verdict"] == ("PASS" if passed else "FAIL")


def test_calibration_on_the_nmea_unit_is_refused_before_the_station_opens(tmp_path, capsys):
    from bench.cli.main import main

    out = tmp_path / "record"
    code = main(["run", "calibration", "--station", str(ROOT / "fixtures" / "stations" / "sim-nmea.toml"),
                 "--out", str(out), "--history", str(tmp_path / "history.sqlite")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("bench: error:") and "Traceback" not in err
    assert "procedure calibration" in err and "raw_data" in err and "would do instead" in err
    assert not out.exists() and not list(tmp_path.rglob("can*.asc"))   # no record, the table never opened
