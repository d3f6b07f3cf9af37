"""The CLI interrupted as people and crashes interrupt it: Ctrl-C (once, twice) and SIGKILL in every phase
of a campaign, and resumes that must not go on with another unit, another station, or beside a live run."""

from __future__ import annotations

import json
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bench.campaign.runner import path_segment
from bench.records.record import RESULTS

ROOT = Path(__file__).parents[2]
PROCEDURE = str(Path(__file__).parent / "procedures" / "phases.py")
PHASES = ("move", "rate", "settle", "alignment", "window")
LONG = ["--param", "move_deg=180", "--param", "move_rate_deg_s=2", "--param", "rate_s=900",
        "--param", "settle_s=900", "--param", "average_s=900"]
"""Phases long enough in wall time (about a second each) for a signal to land inside the one chosen."""


def bench(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, **kwargs)


_started: list[subprocess.Popen] = []
"""The campaigns a test started: one still running when the test ends (it failed waiting) is killed."""


@pytest.fixture(autouse=True)
def _no_campaign_left_running():
    yield
    while _started:
        process = _started.pop()
        if process.poll() is None:
            process.kill()
            process.communicate()


def start(record: Path, history: Path, *extra: str) -> subprocess.Popen:
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", PROCEDURE, "--out", str(record),
                                "--history", str(history), *LONG, *extra], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    _started.append(process)
    return process


def wait_for_step(record: Path, phase: str, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        events = record / "events.jsonl"
        if events.exists() and any(json.loads(line).get("name") == phase and json.loads(line)["type"] == "StepStarted"
                                   for line in events.read_text().splitlines() if line.endswith("}")):
            time.sleep(0.2)  # well inside the phase
            return
        time.sleep(0.01)
    raise AssertionError(f"the campaign never began {phase!r}")


def keys(record: Path) -> list[str]:
    return [json.loads(line)["key"] for line in (record / RESULTS).read_text().splitlines() if line.strip()]


def history_rows(history: Path) -> list[tuple[str, str]]:
    with sqlite3.connect(history) as db:
        return db.execute("SELECT record_path, verdict FROM campaigns").fetchall()


def resume_and_check(record: Path, history: Path) -> None:
    before = (record / RESULTS).read_bytes()
    done = bench("run", PROCEDURE, "--resume", str(record), "--history", str(history))
    assert done.returncode == 0, done.stderr
    assert keys(record) == list(PHASES)
    assert (record / RESULTS).read_bytes().startswith(before)
    assert history_rows(history) == [(str(record), "PASS")]


@pytest.mark.slow
@pytest.mark.parametrize("phase", PHASES)
def test_ctrl_c_in_any_phase_aborts_leaves_an_unfinished_row_and_a_resumable_record(phase, tmp_path):
    record, history = tmp_path / "record", tmp_path / "history.sqlite"
    process = start(record, history)
    wait_for_step(record, phase)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 2, err
    last = err.strip().splitlines()
    assert "unfinished: aborted by the operator (Ctrl-C)" in last[-3]
    assert last[-2].strip() == f"record kept in {record}"
    assert last[-1].strip() == f"resume with: bench run {PROCEDURE} --resume {record}"
    assert "Traceback" not in err
    events = [json.loads(line) for line in (record / "events.jsonl").read_text().splitlines()]
    assert events[-1]["type"] == "StateChanged" and events[-1]["state"] == "failed"  # the thread really ended
    assert history_rows(history) == [(str(record), "UNFINISHED")]
    resume_and_check(record, history)


@pytest.mark.slow
def test_a_second_ctrl_c_quick_stops_again_and_still_leaves_a_resumable_record(tmp_path):
    record, history = tmp_path / "record", tmp_path / "history.sqlite"
    process = start(record, history)
    wait_for_step(record, "rate")
    process.send_signal(signal.SIGINT)
    time.sleep(0.01)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 2 and "Traceback" not in err, err
    assert "aborted by the operator (Ctrl-C)" in err
    assert history_rows(history) == [(str(record), "UNFINISHED")]
    resume_and_check(record, history)


@pytest.mark.slow
@pytest.mark.parametrize("phase", PHASES)
def test_sigkill_in_any_phase_loses_nothing_and_resumes(phase, tmp_path):
    record, history = tmp_path / "record", tmp_path / "history.sqlite"
    process = start(record, history)
    wait_for_step(record, phase)
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=60)
    done = keys(record)
    assert done == list(PHASES[:len(done)])
    resume_and_check(record, history)


def killed_after_first_phase(tmp_path: Path, *extra: str) -> Path:
    record = tmp_path / "record"
    process = start(record, tmp_path / "history.sqlite", *extra)
    wait_for_step(record, "rate")
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=60)
    return record


def test_a_resume_with_another_unit_is_refused_naming_what_differs(tmp_path):
    record = killed_after_first_phase(tmp_path)
    refused = bench("run", PROCEDURE, "--resume", str(record), "--sim-unit", "fixtures/units/sim-degraded.toml",
                    "--history", str(tmp_path / "history.sqlite"))
    assert refused.returncode == 2 and "Traceback" not in refused.stderr
    assert "serial_number 'SIM-DEGRADED-01' (the campaign's: 'SIM-PAPER-0001')" in refused.stderr
    assert keys(record) == ["move"]


def test_a_resume_on_another_station_is_refused_and_without_station_uses_the_snapshots(tmp_path):
    station = tmp_path / "bench-7.toml"
    station.write_text((ROOT / "fixtures/stations/sim.toml").read_text().replace('name = "sim"', 'name = "bench-7"'))
    record = killed_after_first_phase(tmp_path, "--station", str(station))
    refused = bench("run", PROCEDURE, "--resume", str(record), "--station", "fixtures/stations/sim.toml",
                    "--history", str(tmp_path / "history.sqlite"))
    assert refused.returncode == 2 and "station.name" in refused.stderr and "Traceback" not in refused.stderr
    station.unlink()  # the file is gone: the snapshot's text still names the station
    done = bench("run", PROCEDURE, "--resume", str(record), "--history", str(tmp_path / "history.sqlite"))
    assert done.returncode == 0, done.stderr
    assert json.loads((record / "snapshot.json").read_text())["station_text"] == (record / "station.toml").read_text()


def test_a_concurrent_resume_is_refused_naming_the_holder(tmp_path):
    record, history = tmp_path / "record", tmp_path / "history.sqlite"
    process = start(record, history)
    try:
        wait_for_step(record, "rate")
        process.send_signal(signal.SIGSTOP)  # held mid-campaign, the lock still its: it cannot finish meanwhile
        second = bench("run", PROCEDURE, "--resume", str(record), "--history", str(history))
        again = bench("run", PROCEDURE, "--out", str(record), "--history", str(history))
    finally:
        process.send_signal(signal.SIGKILL)
        process.communicate(timeout=60)
    assert second.returncode == 2 and f"process {process.pid} holds it" in second.stderr
    assert again.returncode == 2 and "Traceback" not in again.stderr
    assert not list(record.glob("unit-*.sgraw"))  # refused before the station was opened: no second attempt's logs


@pytest.mark.parametrize("serial", ["../../x", "/etc/passwd", "..", "a b/c", ""])
def test_a_hostile_serial_is_one_safe_directory_name(serial):
    segment = path_segment(serial)
    assert segment and "/" not in segment and segment not in (".", "..") and not segment.startswith(".")
    assert (Path("/reports") / segment).resolve().parent == Path("/reports")


def test_a_hostile_serial_from_the_unit_keeps_the_record_under_reports(tmp_path):
    unit = tmp_path / "hostile.toml"
    unit.write_text((ROOT / "fixtures/units/sim-ideal.toml").read_text().replace(
        _serial_line(ROOT / "fixtures/units/sim-ideal.toml"), 'serial = "../../x"'))
    done = bench("run", PROCEDURE, "--sim-unit", str(unit), "--param", "rate_s=5", "--param", "settle_s=1",
                 "--param", "average_s=5", "--history", str(tmp_path / "history.sqlite"))
    try:
        assert done.returncode == 0, done.stderr
        record = Path(done.stdout.split("record ")[1].split()[0])
        assert record.resolve().is_relative_to((ROOT / "reports").resolve())
        assert json.loads((record / "snapshot.json").read_text())["unit"]["serial_number"] == "../../x"
    finally:
        shutil.rmtree(ROOT / "reports" / path_segment("../../x"), ignore_errors=True)


def _serial_line(unit_file: Path) -> str:
    return next(line for line in unit_file.read_text().splitlines() if line.startswith("serial"))
