"""Interruptions cannot move a verdict: a simulated unit keeps its power-on count in its memory, so a
campaign killed and resumed goes on drawing new turn-on biases (a resumed process that started counting
again would repeat the first runs' biases and shrink sigma: a FAIL turned into a PASS by interrupting it).

On 10 seeds a 6-run campaign killed 3 times and resumed draws headings all distinct from its earlier
runs', and its sigma matches a run-through's statistically. The repeated draw is caught by the first
check alone; the statistical ones guard against subtler shrinkage at a false alarm of about 0.1 % a run
(at 1 % they failed one CI run in some ten: p = 0.0073, while 30 seeds run afterwards gave p = 0.19 and the
killed campaigns' variance 1.38 times the run-throughs', no sign of a bias).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import f, mannwhitneyu

from bench.records.record import RESULTS

ROOT = Path(__file__).parents[2]
SEEDS = range(1, 11)
RUNS = 6
KILL_AFTER = (1, 3, 5)
"""Results recorded when each of the three kills lands."""
ALPHA = 0.001
"""Each statistical check's false-alarm probability."""


def command(station: Path, record: Path, resume: bool) -> list[str]:
    args = ["--resume", str(record)] if resume else ["--out", str(record), "--station", str(station),
                                                     "--param", f"runs={RUNS}", "--param", "average_s=20"]
    return [sys.executable, "-m", "bench.cli.main", "run", "run_to_run", *args, "--history",
            str(record.parent / "history.sqlite")]


def recorded(record: Path) -> list[dict]:
    path = record / RESULTS
    return [json.loads(line) for line in path.read_text().splitlines() if line.endswith("}")] if path.exists() else []


def finished_with_its_verdict(finished: subprocess.CompletedProcess, record: Path) -> None:
    """Exit 0 for a PASS and 1 for a FAIL, as results.json says (the seeds decide which)."""
    assert (record / "results.json").exists(), finished.stderr
    verdict = json.loads((record / "results.json").read_text())["verdict"]
    assert finished.returncode == {"PASS": 0, "FAIL": 1}[verdict], finished.stderr


def killed_and_resumed(station: Path, record: Path) -> list[float]:
    for attempt, kill_at in enumerate(KILL_AFTER):
        process = subprocess.Popen(command(station, record, resume=attempt > 0), cwd=ROOT,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 300
        while len(recorded(record)) < kill_at and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=60)
    finished = subprocess.run(command(station, record, resume=True), cwd=ROOT, capture_output=True, text=True,
                              timeout=600)
    finished_with_its_verdict(finished, record)
    return [entry["heading_deg"] for entry in recorded(record)]


def run_through(station: Path, record: Path) -> list[float]:
    finished = subprocess.run(command(station, record, resume=False), cwd=ROOT, capture_output=True, text=True,
                              timeout=600)
    finished_with_its_verdict(finished, record)
    return [entry["heading_deg"] for entry in recorded(record)]


def sigma(headings: list[float]) -> float:
    deviations = (np.asarray(headings) - headings[0] + 180.0) % 360.0 - 180.0
    return float(np.std(deviations, ddof=1))


@pytest.mark.slow
def test_a_killed_and_resumed_campaign_draws_new_biases_and_the_same_sigma(tmp_path):
    text = (ROOT / "fixtures/stations/sim.toml").read_text()
    jobs = []
    for seed in SEEDS:
        station = tmp_path / f"seed-{seed}.toml"
        station.write_text(text.replace("seed = 1", f"seed = {seed}"))
        jobs.append((station, tmp_path / f"killed-{seed}", tmp_path / f"through-{seed}"))
    with ThreadPoolExecutor(max_workers=2) as pool:
        killed = list(pool.map(lambda job: killed_and_resumed(job[0], job[1]), jobs))
        through = list(pool.map(lambda job: run_through(job[0], job[2]), jobs))
    for headings in killed:
        assert len(headings) == RUNS
        assert all(abs(a - b) > 1e-6 for a, b in combinations(headings, 2)), headings  # no repeated draw
    killed_sigma, through_sigma = [sigma(h) for h in killed], [sigma(h) for h in through]
    assert mannwhitneyu(killed_sigma, through_sigma).pvalue > ALPHA, (killed_sigma, through_sigma)
    ratio = np.mean(np.square(killed_sigma)) / np.mean(np.square(through_sigma))
    dof = len(SEEDS) * (RUNS - 1)  # pooled variances of 10 x 5 degrees of freedom each: an F(50, 50) band
    assert f.ppf(ALPHA / 2, dof, dof) < ratio < f.ppf(1 - ALPHA / 2, dof, dof), ratio
