"""A full disk, as a lab meets it: refused at the start, stopped at the low-water mark, named, resumable.

The record goes on a tmpfs mounted for the test (root only: skipped elsewhere), of a size chosen for each case."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bench.engine.events import LogLine
from bench.records.record import EVENTS, RESULTS, Record
from bench.records.space import LOW_WATER, MB, DiskFull, free_bytes

ROOT = Path(__file__).parents[2]
PROCEDURE = str(ROOT / "tests" / "campaign" / "procedures" / "phases.py")
SHORT = ["--param", "rate_s=120", "--param", "settle_s=400", "--param", "average_s=60"]


@pytest.fixture
def small_disk(tmp_path):
    """A tmpfs of ``size`` bytes at tmp_path/disk (unmounted at the end)."""
    mounted = []

    def mount(size: int) -> Path:
        point = tmp_path / f"disk{len(mounted)}"
        point.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(point)],
                              capture_output=True, text=True)
        if done.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here ({done.stderr.strip()}): a full disk needs root")
        mounted.append(point)
        return point

    yield mount
    for point in mounted:
        subprocess.run(["umount", "-l", str(point)], capture_output=True)


def bench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def fill(disk: Path, leave: int) -> Path:
    """A ballast file that leaves ``leave`` bytes free on ``disk``."""
    ballast = disk / "ballast"
    with ballast.open("wb", buffering=0) as handle:
        while (room := free_bytes(disk) - leave) > 0:  # the campaign writes meanwhile
            try:
                handle.write(b"\0" * min(room, MB))
            except OSError:
                break  # full to the last byte
    return ballast


def test_a_campaign_is_refused_before_the_station_opens_on_a_disk_below_its_expected_size(small_disk, tmp_path):
    disk = small_disk(3 * MB)
    done = bench("run", "acceptance", "--out", str(disk / "record"), "--history", str(tmp_path / "h.sqlite"))
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert f"disk full: 3.0 MB free on {disk}" in done.stderr
    assert "the campaign will write about 22.6 MB" in done.stderr  # 87 steps of the acceptance
    assert not (disk / "record").exists()  # no frame, no empty record


def _run_until_settling(record: Path, history: Path) -> subprocess.Popen:
    """The short campaign into ``record``, started and waited for until its settle step has begun."""
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", PROCEDURE, "--out", str(record),
                                "--history", str(history), *SHORT], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not _started(record, "settle"):
        if time.monotonic() > deadline or process.poll() is not None:
            process.kill()
            raise AssertionError(process.communicate()[1])
        time.sleep(0.02)
    return process


def test_a_campaign_stops_at_the_low_water_mark_names_the_disk_and_resumes_with_its_bytes_unchanged(small_disk,
                                                                                                   tmp_path):
    disk = small_disk(24 * MB)
    record, history = disk / "record", tmp_path / "h.sqlite"
    process = _run_until_settling(record, history)
    try:
        ballast = fill(disk, LOW_WATER // 2)
        _, err = process.communicate(timeout=120)
    finally:
        process.kill()
    assert process.returncode == 2 and "Traceback" not in err, err
    assert re.search(rf"\nbench run: unfinished: disk full: [01]\.[0-9] MB free on {disk} \(below the 2 MB the bench "
                     r"keeps free: the campaign was stopped\); quick stop sent to 3 axes, 3 confirmed at rest\n", err), err
    assert f"record kept in {record}" in err and f"resume with: bench run {PROCEDURE} --resume {record}" in err
    faults = [json.loads(line) for line in (record / "faults.jsonl").read_text().splitlines()]
    assert len(faults) == 1 and faults[0]["source"] == "record" and faults[0]["cause"].startswith("disk full:")
    assert all(p.read_bytes().endswith(b"\n") for p in (record / RESULTS, record / EVENTS))  # nothing torn
    before = {name: (record / name).read_bytes() for name in (RESULTS, EVENTS, "faults.jsonl", "snapshot.json")}
    finished = [json.loads(line)["key"] for line in before[RESULTS].decode().splitlines()]
    assert finished[:2] == ["move", "rate"] and len(finished) < 4  # stopped in the settle step or right after it

    ballast.unlink()
    done = bench("run", PROCEDURE, "--resume", str(record), "--history", str(history))
    assert done.returncode == 0, done.stderr
    for name, earlier in before.items():
        assert (record / name).read_bytes().startswith(earlier), name


def test_a_disk_filled_to_the_last_byte_is_named_as_the_cause_and_the_record_resumes(small_disk, tmp_path):
    """Every writer fails at once (the serial and CAN recorders too: what they raise is the busfaults' half of
    issue 26); the campaign's cause is the disk, its logs end on whole lines, and it resumes once space is freed."""
    disk = small_disk(24 * MB)
    record, history = disk / "record", tmp_path / "h.sqlite"
    process = _run_until_settling(record, history)
    try:
        ballast = fill(disk, 0)
        _, err = process.communicate(timeout=120)
    finally:
        process.kill()
    assert process.returncode == 2, err
    assert re.search(rf"\nbench run: unfinished: (.*: )?disk full: 0\.0 MB free on {disk}", err), err  # the disk named
    assert f"resume with: bench run {PROCEDURE} --resume {record}" in err
    assert all(p.read_bytes().endswith(b"\n") for p in (record / RESULTS, record / EVENTS))  # nothing torn
    before = {name: (record / name).read_bytes() for name in (RESULTS, EVENTS, "snapshot.json")}
    ballast.unlink()
    done = bench("run", PROCEDURE, "--resume", str(record), "--history", str(history))
    assert done.returncode == 0, done.stderr
    for name, earlier in before.items():
        assert (record / name).read_bytes().startswith(earlier), name


def _started(record: Path, step: str) -> bool:
    events = record / EVENTS
    return events.exists() and any(line.endswith("}") and json.loads(line).get("name") == step
                                   and json.loads(line)["type"] == "StepStarted"
                                   for line in events.read_text().splitlines())


def test_an_append_the_disk_refuses_is_taken_back_whole_and_named(small_disk):
    disk = small_disk(1 * MB)
    record = Record.create(disk / "c", {"procedure": "run_to_run"})
    record.add("run 1", {"heading_deg": 0.1})
    before = (disk / "c" / RESULTS).read_bytes()
    fill(disk, 0)
    with pytest.raises(DiskFull, match=rf"disk full: 0.0 MB free on {disk} \(writing results.jsonl"):
        record.add("run 2", {"padding": "x" * 20000})
    assert (disk / "c" / RESULTS).read_bytes() == before  # not a byte of the torn line left
    assert "run 2" not in Record.open(disk / "c").finished


def test_a_torn_event_or_fault_line_is_named_on_resume_and_the_next_line_starts_fresh(tmp_path):
    record = Record.create(tmp_path / "c", {"procedure": "run_to_run"})
    record.add("run 1", {"heading_deg": 0.1})
    (tmp_path / "c" / EVENTS).write_bytes(b'{"type": "StepStarted"}\n{"type": "Step')
    again = Record.open(tmp_path / "c")
    assert again.problems == ["events.jsonl: a torn last line (a write cut short), left in place"]
    again.log_event(LogLine("warning", "resumed"))
    lines = (tmp_path / "c" / EVENTS).read_text().split("\n")
    assert lines[1] == '{"type": "Step' and json.loads(lines[2])["text"] == "resumed" and lines[3] == ""
