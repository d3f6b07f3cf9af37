"""A record that knows itself: files deleted, cut or changed by hand are named by a resume and by ``bench
report``; a resume on a changed station, or on a finished or approved record, is refused before any frame,
the record left byte-identical."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bench.records.manifest import MANIFEST
from bench.records.record import APPROVALS, EVENTS, RESULTS, SUMMARY

ROOT = Path(__file__).parents[2]
PROCEDURE = str(ROOT / "tests" / "campaign" / "procedures" / "phases.py")
LONG = ["--param", "rate_s=900", "--param", "settle_s=900", "--param", "average_s=900"]
SHORT = ["--param", "rate_s=5", "--param", "settle_s=1", "--param", "average_s=5"]


def bench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def killed_after_first_step(record: Path, history: Path, *extra: str, procedure: str = PROCEDURE,
                            params: tuple[str, ...] = tuple(LONG)) -> Path:
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", procedure, "--out", str(record),
                                "--history", str(history), *params, *extra], cwd=ROOT,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not _committed(record):
            assert time.monotonic() < deadline and process.poll() is None, "the campaign never finished a step"
            time.sleep(0.02)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=60)
    return record


def _committed(record: Path) -> bool:
    """The first step recorded and its manifest written (a kill between the two leaves the manifest a step
    behind: what it covers is still checked)."""
    try:
        return json.loads((record / MANIFEST).read_text())["files"][RESULTS]["size"] > 0
    except (OSError, ValueError, KeyError):
        return False


def files(record: Path) -> dict[str, bytes]:
    return {str(p.relative_to(record)): p.read_bytes() for p in sorted(record.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("finished")
    done = bench("run", PROCEDURE, "--out", str(folder / "record"), "--history", str(folder / "h.sqlite"), *SHORT)
    assert done.returncode == 0, done.stderr
    return folder / "record"


def copy_of(record: Path, tmp_path: Path) -> Path:
    subprocess.run(["cp", "-a", str(record), str(tmp_path / "copy")], check=True)
    return tmp_path / "copy"


def test_the_manifest_covers_every_file_the_campaign_wrote(finished):
    assert not (finished / ".lock").exists()  # the lock goes with the campaign: no stale pid file
    manifest = json.loads((finished / MANIFEST).read_text())["files"]
    assert {RESULTS, EVENTS, SUMMARY, "snapshot.json", "unit.sgraw", "can.asc"} <= set(manifest)
    assert all(manifest[name]["size"] == (finished / name).stat().st_size for name in manifest)


def test_a_report_of_a_record_with_half_its_results_cut_names_the_file_and_exits_2(finished, tmp_path):
    record = copy_of(finished, tmp_path)
    results = record / RESULTS
    os.truncate(results, results.stat().st_size // 2)
    done = bench("report", str(record))
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert f"results.jsonl: cut to {results.stat().st_size} bytes" in done.stderr
    assert not (record / "report-r2.html").exists()


def test_a_report_of_a_record_with_a_changed_byte_names_the_file(finished, tmp_path):
    record = copy_of(finished, tmp_path)
    text = (record / EVENTS).read_bytes()
    (record / EVENTS).write_bytes(text.replace(b'"StepStarted"', b'"StepStartex"', 1))
    done = bench("report", str(record))
    assert done.returncode == 2 and "events.jsonl: changed" in done.stderr, done.stderr


def test_a_report_of_an_unfinished_record_says_it_is_unfinished_and_how_to_resume(tmp_path):
    record = killed_after_first_step(tmp_path / "record", tmp_path / "h.sqlite")
    done = bench("report", str(record))
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "this one is unfinished: 1 step(s) recorded" in done.stderr, done.stderr
    assert f"resume it with: bench run {PROCEDURE} --resume {record}" in done.stderr


def test_a_resume_without_events_log_warns_naming_it_and_the_record_keeps_saying_so(tmp_path):
    record = killed_after_first_step(tmp_path / "record", tmp_path / "h.sqlite")
    (record / EVENTS).unlink()
    done = bench("run", PROCEDURE, "--resume", str(record), "--history", str(tmp_path / "h.sqlite"), *LONG)
    assert done.returncode == 0, done.stderr
    assert "the record was changed since its last step: events.jsonl: missing" in done.stderr
    assert any("events.jsonl: missing" in p for p in json.loads((record / MANIFEST).read_text())["problems"])
    report = bench("report", str(record))
    assert report.returncode == 0 and "bench report: warning: events.jsonl: missing" in report.stderr


def test_a_resume_with_its_results_cut_is_refused_naming_the_file(tmp_path):
    record = killed_after_first_step(tmp_path / "record", tmp_path / "h.sqlite")
    os.truncate(record / RESULTS, 10)
    before = files(record)
    done = bench("run", PROCEDURE, "--resume", str(record), "--history", str(tmp_path / "h.sqlite"), *LONG)
    assert done.returncode == 2 and "results.jsonl: cut to 10 bytes" in done.stderr, done.stderr
    assert files(record) == before


def test_a_resume_on_the_same_named_station_with_another_azimuth_offset_is_refused_naming_the_key(tmp_path):
    station = tmp_path / "station.toml"
    station.write_text((ROOT / "fixtures/stations/sim.toml").read_text())
    record = killed_after_first_step(tmp_path / "record", tmp_path / "h.sqlite", "--station", str(station))
    station.write_text(station.read_text().replace("azimuth_offset_deg = 0.0", "azimuth_offset_deg = 2.0"))
    before = files(record)
    done = bench("run", PROCEDURE, "--resume", str(record), "--station", str(station),
                 "--history", str(tmp_path / "h.sqlite"), *LONG)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert f"bench: error: {station}: installation.azimuth_offset_deg: expected the station the campaign " \
           "started with" in done.stderr, done.stderr
    assert files(record) == before


@pytest.mark.parametrize("approved", [False, True])
def test_a_finished_or_approved_record_is_refused_before_any_frame_and_left_byte_identical(finished, tmp_path,
                                                                                           approved):
    record = copy_of(finished, tmp_path)
    if approved:
        (record / APPROVALS).write_text('{"by": "A. Reviewer", "role": "reviewer"}\n')
    before = files(record)
    done = bench("run", PROCEDURE, "--resume", str(record), "--history", str(tmp_path / "h.sqlite"), *SHORT)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert ("this one is finished and approved" if approved else "this one is finished: results.json") \
        in done.stderr, done.stderr
    assert files(record) == before


STATIC = ("--param", "outer_step_deg=120", "--param", "middle_max_deg=0", "--param", "inner_step_deg=360",
          "--param", "passes=2", "--param", "dwell_s=600", "--param", "average_s=5")
"""Three positions a pass (0, 120, 240 degrees), two passes, in tracking mode."""


def test_a_resume_inside_a_tracking_pass_says_it_splits_the_pass_over_two_power_ons(tmp_path):
    record = killed_after_first_step(tmp_path / "record", tmp_path / "h.sqlite", procedure="static_characteristic",
                                     params=STATIC)
    done_before = len((record / RESULTS).read_text().splitlines())
    assert 1 <= done_before < 3, "the kill must land inside the first pass"
    done = bench("run", "static_characteristic", "--resume", str(record), "--history", str(tmp_path / "h.sqlite"),
                 *STATIC)
    assert done.returncode in (0, 1), done.stderr
    assert f"this resume splits pass 1 over two power-ons: positions 1-{done_before} were measured before" \
        in done.stderr
