"""``procedures/heading_sweep.py``, a procedure added as one file, through the whole bench: the CLI's
parameters, progress, the record, kill-and-resume, the verdict, the history row and the report."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

from bench.records.record import RESULTS

ROOT = Path(__file__).parents[2]
OPTIONS = ["--param", "headings=6", "--param", "dwell_s=30", "--param", "average_s=20"]
KEYS = [f"heading at outer {outer} deg" for outer in (0, 60, 120, 180, 240, 300)]


def bench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def test_a_sweep_runs_through_into_a_verdict_a_history_row_and_a_report(tmp_path):
    record, history = tmp_path / "sweep", tmp_path / "history.sqlite"
    done = bench("run", "heading_sweep", *OPTIONS, "--out", str(record), "--history", str(history))
    assert done.returncode == 0, done.stderr
    assert "[##############################] 7/7" in done.stderr   # progress to its exact total
    results = json.loads((record / "results.json").read_text())
    assert results["verdict"] == "PASS" and [m["step"] for m in results["measurements"]] == KEYS
    worst = max((m["value"] for m in results["measurements"]), key=abs)
    assert all(abs(m["value"]) < 0.34 and m["verdict"] == "PASS" for m in results["measurements"])
    [row] = json.loads(bench("history", "--history", str(history), "--json").stdout)
    assert row["procedure"] == "heading_sweep" and row["verdict"] == "PASS"
    assert row["key_figures"] == {"worst_heading_error_deg": worst}
    html = (record / "report.html").read_text()
    assert "<h2>Heading sweep</h2>" in html and "heading error at outer 300 deg" in html
    assert (record / "report.pdf").read_bytes().startswith(b"%PDF")


def test_a_killed_sweep_resumes_with_every_heading_once_and_its_earlier_bytes_unchanged(tmp_path):
    record, history = tmp_path / "sweep", tmp_path / "history.sqlite"
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", "heading_sweep", *OPTIONS, "--out",
                                str(record), "--history", str(history)], cwd=ROOT, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if (record / RESULTS).exists() and len((record / RESULTS).read_bytes().splitlines()) >= 2:
            break
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    before = (record / RESULTS).read_bytes()
    done = bench("run", "heading_sweep", "--resume", str(record), "--history", str(history))
    assert done.returncode == 0, done.stderr
    assert "7/7" in done.stderr
    after = (record / RESULTS).read_bytes()
    assert after.startswith(before)
    assert [json.loads(line)["key"] for line in after.splitlines() if line.startswith(b'{"')] == KEYS
    results = json.loads((record / "results.json").read_text())
    assert [m["step"] for m in results["measurements"]] == KEYS and results["verdict"] == "PASS"


def test_a_parameter_typo_or_an_infinite_number_is_refused_before_anything_runs(tmp_path):
    for given, named in (("average_s=inf", "average_s"), ("heading=4", "heading")):
        done = bench("run", "heading_sweep", "--param", given, "--out", str(tmp_path / "r"), "--history",
                     str(tmp_path / "h.sqlite"))
        assert done.returncode == 2 and named in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "r").exists()
