"""``bench run run_to_run`` on the simulated station: record, results, resume after SIGKILL."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import can

from bench.records.record import RESULTS
from bench.sgunit.messages import Attitude
from bench.sgunit.recorder import replay

ROOT = Path(__file__).parents[2]
EXIT = {"PASS": 0, "FAIL": 1}
"""The exit code of a finished campaign, by its verdict."""


def complete_lines(raw: bytes) -> list[dict]:
    """The results log's entries (a line torn by the kill stays in the file, skipped)."""
    entries = []
    for line in raw.splitlines():
        try:
            entries.append(json.loads(line))
        except ValueError:
            pass
    return entries


def bench(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, **kwargs)


def test_campaign_records_everything_and_writes_results(tmp_path):
    record = tmp_path / "campaign"
    history = tmp_path / "history.sqlite"
    done = bench("run", "run_to_run", "--param", "runs=3", "--out", str(record), "--history", str(history))
    assert done.returncode == EXIT[json.loads((record / "results.json").read_text())["verdict"]], done.stderr
    listed = json.loads(bench("history", "--history", str(history), "--json").stdout)
    assert [(e["procedure"], e["verdict"], e["record_path"]) for e in listed] == [
        ("run_to_run", "PASS" if done.returncode == 0 else "FAIL", str(record))]
    results = json.loads((record / "results.json").read_text())
    section = results["run_to_run"]
    assert results["procedure"] == "run_to_run" and results["unit_serial"] == "SIM-PAPER-0001"
    assert results["verdict"] == section["verdict"] == ("PASS" if done.returncode == 0 else "FAIL")
    assert section["n_runs"] == len(section["headings_deg"]) == 3
    lo, hi = section["sigma_ci95_deg"]
    assert lo < section["sigma_heading_deg"] < hi
    assert all(abs((h + 180) % 360 - 180) < 1.0 for h in section["headings_deg"])  # table at north, unit aligned
    snapshot = json.loads((record / "snapshot.json").read_text())
    assert snapshot["parameters"]["runs"] == 3 and snapshot["software"]["commit"]
    sync_frames = sum(1 for message in can.LogReader(str(record / "can.asc")) if message.arbitration_id == 0x80)
    assert sync_frames > 10
    messages, stats = replay(record / "unit.sgraw")
    attitudes = [m for m in messages if isinstance(m, Attitude)]
    assert stats.crc_errors == 0
    assert len(attitudes) > 3 * 6000   # three alignments of 600 s at 10 Hz went over the line


def test_a_killed_campaign_resumes_and_measures_nothing_twice(tmp_path):
    record = tmp_path / "campaign"
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", "run_to_run", "--param", "runs=5",
                                "--out", str(record), "--history", str(tmp_path / "h.sqlite")], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        lines = (record / RESULTS).read_text().splitlines() if (record / RESULTS).exists() else []
        if len(lines) >= 2:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    raw = (record / RESULTS).read_bytes()
    before = complete_lines(raw)
    assert 2 <= len(before) < 5
    done = bench("run", "run_to_run", "--resume", str(record), "--history", str(tmp_path / "h.sqlite"))
    assert done.returncode == EXIT[json.loads((record / "results.json").read_text())["verdict"]], done.stderr
    assert (record / RESULTS).read_bytes().startswith(raw)   # only appended to
    keys = [entry["key"] for entry in complete_lines((record / RESULTS).read_bytes())]
    assert keys == [f"run {n}" for n in range(1, 6)]
    results = json.loads((record / "results.json").read_text())["run_to_run"]
    assert results["headings_deg"][:len(before)] == [entry["heading_deg"] for entry in before]
    assert len(list(record.glob("unit*.sgraw"))) == 2   # each attempt's raw serial bytes are kept


def test_bad_parameters_stop_before_anything_moves(tmp_path):
    done = bench("run", "run_to_run", "--param", "runs=1", "--out", str(tmp_path / "never"))
    assert done.returncode == 2 and "runs" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "never").exists()
    done = bench("run", "no_such_procedure")
    assert done.returncode == 2 and "run_to_run" in done.stderr



def test_a_resumed_campaign_gives_the_results_of_one_that_ran_through(tmp_path):
    """A deterministic unit (constant errors, no noise), realigned at each position: killed and resumed,
    the campaign's results are those of the run that went through."""
    unit_file = tmp_path / "constant.toml"
    unit_file.write_text('[unit]\nserial = "CONST-2"\n[gyro]\nbias_dph = [0.03, -0.04, 0.02]\n'
                         '[accel]\nbias_ug = [80.0, -60.0, 50.0]\n')
    options = ["--sim-unit", str(unit_file), "--param", "passes=1", "--param", "mode=realign", "--param", "dwell_s=0",
               "--param", "outer_step_deg=90", "--param", "middle_step_deg=60", "--param", "inner_step_deg=180",
               "--history", str(tmp_path / "h.sqlite")]
    through = tmp_path / "through"
    done = bench("run", "static_characteristic", "--out", str(through), *options)
    assert done.returncode == EXIT[json.loads((through / "results.json").read_text())["verdict"]], done.stderr
    resumed = tmp_path / "resumed"
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", "static_characteristic", "--out",
                                str(resumed), *options], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if (resumed / RESULTS).exists() and len((resumed / RESULTS).read_text().splitlines()) >= 3:
            break
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    done = bench("run", "static_characteristic", "--resume", str(resumed), "--history", str(tmp_path / "h.sqlite"))
    assert done.returncode == EXIT[json.loads((resumed / "results.json").read_text())["verdict"]], done.stderr
    a = json.loads((through / "results.json").read_text())["static_characteristic"]["positions"]
    b = json.loads((resumed / "results.json").read_text())["static_characteristic"]["positions"]
    assert len(a) == len(b) == 7
    for x, y in zip(a, b):
        for key in ("heading_error_deg", "pitch_error_deg", "roll_error_deg"):
            assert abs(x[key] - y[key]) < 0.001, (x, y, key)
