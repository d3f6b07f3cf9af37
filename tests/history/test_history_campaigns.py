"""Real campaigns on the simulated station writing the history: two stations at once on one database, the
database stopped in the middle of a campaign or locked throughout (nothing lost, the report made), a killed
campaign's UNFINISHED row, and a drifting check standard's control chart."""

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bench.campaign.runner import run_campaign
from bench.history import History
from bench.history.control_chart import station_chart
from bench.history.store import QUEUE_ENV
from bench.sim.station import NVM_DIRECTORY_ENV

ROOT = Path(__file__).parents[2]
SHORT = ["--param", "runs=2", "--param", "average_s=5", "--param", "settle_s=0"]
STATIC_AT_NORTH = ["passes=1", "outer_step_deg=360", "middle_max_deg=0", "inner_step_deg=360", "dwell_s=0",
                   "average_s=5", "settle_s=0"]


def campaign(station: str, out: Path, history: str, queue: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", "run_to_run", "--station",
                             f"fixtures/stations/{station}.toml", *SHORT, "--out", str(out), "--history", history],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, QUEUE_ENV: str(queue)})


def wait_for_row(url: str, verdict: str, timeout_s: float = 240.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if [e.verdict for e in History(url, timeout_s=1.0).entries()] == [verdict]:
                return
        except Exception:  # noqa: BLE001 - not created yet
            pass
        time.sleep(0.2)
    raise AssertionError(f"no {verdict} row in {timeout_s} s")


def test_two_campaigns_on_two_stations_at_once_on_one_database(database, tmp_path):
    runs = [campaign(station, tmp_path / station, database, tmp_path / "queue") for station in ("sim", "sim-kpa5")]
    for run in runs:
        out, err = run.communicate(timeout=600)
        assert run.returncode in (0, 1), err
        assert "history not written" not in err
    rows = History(database).entries()
    assert sorted((e.station, e.record_path, e.unit_serial) for e in rows) == [
        ("sim", str(tmp_path / "sim"), "SIM-PAPER-0001"), ("sim-kpa5", str(tmp_path / "sim-kpa5"), "SIM-PAPER-0001")]
    assert all(e.verdict in ("PASS", "FAIL") and "sigma_heading_deg" in e.key_figures and e.ended for e in rows)


def test_the_database_stopped_in_the_middle_of_a_campaign_loses_nothing(proxy, postgres_url, tmp_path):
    run = campaign("sim", tmp_path / "record", proxy.url, tmp_path / "queue")
    wait_for_row(postgres_url, "UNFINISHED")  # the row of the campaign that started
    proxy.cut()
    out, err = run.communicate(timeout=600)
    assert run.returncode in (0, 1), err  # the campaign finished
    assert "history not written" in err and "queued" in err
    assert [e.verdict for e in History(postgres_url).entries()] == ["UNFINISHED"]
    proxy.restore()
    assert History(proxy.url, queue_dir=tmp_path / "queue").flush() == 1  # written once the database is back
    verdict = "PASS" if run.returncode == 0 else "FAIL"
    [row] = History(postgres_url).entries()
    assert row.verdict == verdict and row.key_figures["sigma_heading_deg"] > 0
    History(postgres_url).rebuild([tmp_path / "record"])  # or rebuilt from the record alone: the same row
    [rebuilt] = History(postgres_url).entries()
    assert (rebuilt.verdict, rebuilt.key_figures, rebuilt.record_path) == (verdict, row.key_figures, row.record_path)


def test_a_killed_campaign_leaves_its_unfinished_row(tmp_path):
    history = str(tmp_path / "history.sqlite")
    run = campaign("sim", tmp_path / "record", history, tmp_path / "queue")
    wait_for_row(history, "UNFINISHED")
    run.send_signal(signal.SIGKILL)
    run.wait(timeout=60)
    [row] = History(history).entries()
    assert row.verdict == "UNFINISHED" and row.record_path == str(tmp_path / "record") and row.station == "sim"


NOISE_KEYS = ("bias_instability_dph", "arw_deg_rth", "quantization_arcsec", "bias_instability_ug", "noise_ug_rthz",
              "quantization_um_s")


def quiet(unit_text: str) -> str:
    """A unit file with every noise term zero (its fixed errors and turn-on draw kept)."""
    lines = unit_text.splitlines()
    for i, line in enumerate(lines):
        key = line.split("=")[0].strip()
        if key in NOISE_KEYS:
            lines[i] = f"{key} = " + ("0.0" if "quantization" in key else "[0.0, 0.0, 0.0]")
    quieted = "\n".join(lines)
    assert sum(f"{k} = " in quieted for k in NOISE_KEYS) == len(NOISE_KEYS), "the unit file's noise keys changed"
    return quieted


@pytest.mark.slow
def test_a_drifting_check_standard_raises_the_alarm_at_the_campaign_that_leaves_its_limits(tmp_path, monkeypatch):
    """Nine static campaigns at north of one simulated unit: five at its nominal east gyro bias set the limits,
    then the bias drifts by 0.001 deg/h a campaign (a few thousandths of a degree of heading each). The alarm
    is at the first campaign outside the limits computed here from the baseline's values, none before.

    The check standard is sim-paper with its noise switched off: with noise, each campaign's heading depends on
    where in the noise stream the unit's restart happens to land (a few seconds of unit time on a loaded
    machine, 0.02-0.05 deg of heading), which would hide the drift and could put a baseline campaign outside
    its own limits. Without it the campaigns scatter by 1e-4 deg and the drift is the only signal."""
    history = str(tmp_path / "history.sqlite")
    text = quiet((ROOT / "fixtures" / "units" / "sim-paper.toml").read_text())
    nominal = "bias_dph = [0.030, -0.025, 0.020]"
    assert nominal in text
    for n in range(1, 10):
        east = -0.025 + 0.001 * max(0, n - 5)
        unit = tmp_path / f"unit-{n}.toml"
        unit.write_text(text.replace(nominal, f"bias_dph = [0.030, {east:.4f}, 0.020]"))
        # a fresh memory each campaign: the same power-on draw (its turn-on biases), so that only the
        # programmed drift changes from campaign to campaign (the unit keeps its power-on count in memory)
        monkeypatch.setenv(NVM_DIRECTORY_ENV, str(tmp_path / f"nvm-{n}"))
        outcome = run_campaign("static_characteristic", ROOT / "fixtures" / "stations" / "sim.toml", sim_unit=unit,
                               assignments=STATIC_AT_NORTH, out=tmp_path / f"campaign-{n}", history=history)
        assert outcome.results is not None, outcome.detail
        time.sleep(1.0)  # campaign ids are to the second: one campaign a second at most
    drawn = station_chart(History(history), station="sim", unit="SIM-PAPER-0001", figure="max_abs_heading_error_deg",
                          baseline=5)
    values = [p.value for p in drawn.points]
    center = sum(values[:5]) / 5
    sigma = sum(abs(b - a) for a, b in zip(values[:5], values[1:5])) / 4 / 1.128
    outside = [i for i, v in enumerate(values) if abs(v - center) > 3 * sigma]
    assert len(values) == 9 and outside and 5 <= outside[0] < 9, values  # the drift, not the baseline, leaves
    assert [p.out for p in drawn.points][:outside[0] + 1] == [False] * outside[0] + [True]
    assert drawn.first_alarm.record_path == str(tmp_path / f"campaign-{outside[0] + 1}")


def test_a_campaign_on_a_locked_history_finishes_with_its_report_and_its_row_queued(tmp_path):
    history = tmp_path / "history.sqlite"
    sqlite3.connect(history).close()
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sqlite3, time\n"
        f"db = sqlite3.connect({str(history)!r}, isolation_level=None)\n"
        "db.execute('BEGIN EXCLUSIVE'); print('locked', flush=True); time.sleep(600)")],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        run = campaign("sim", tmp_path / "record", str(history), tmp_path / "queue")
        out, err = run.communicate(timeout=600)
    finally:
        holder.kill()
        holder.wait()
    assert run.returncode in (0, 1), err
    assert "locked" in err and "queued" in err and (tmp_path / "record" / "report.pdf").is_file()
    assert History(history, queue_dir=tmp_path / "queue").flush() == 1
    [row] = History(history).entries()
    assert row.verdict == ("PASS" if run.returncode == 0 else "FAIL")
