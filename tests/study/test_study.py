"""bench study: a small acceptance study on a LocalCluster of 2 workers, resumed, and the same study on an
explicit `dask scheduler` + two `dask worker` processes on 127.0.0.1.

Same seeds give the same units (drawn member, serial, station seed, true errors: compared exactly) and
the same measurements to within the station's timing jitter: the unthrottled simulated station is not
bit-reproducible, because the unit time at which a bench command (restart, move, the start of an
averaging window) takes effect depends on when it arrives. Repeated campaigns of one seed on one
machine differ by up to ~0.01 deg in a run's heading and ~0.025 deg in a static position's heading
after a 30 s dwell (docs/study.md); JITTER_DEG bounds that, well below the population's spread."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from bench.cli.main import main
from bench.station import DEFAULT_STATION, REPO_ROOT
from bench.study.runner import SUMMARY, StudySpec, load_summaries, run_study

POPULATION = REPO_ROOT / "fixtures" / "populations" / "sim-paper.toml"
SHORT = ["static.passes=1", "static.outer_step_deg=180", "static.middle_max_deg=0", "static.inner_step_deg=360",
         "static.dwell_s=30", "static.average_s=10", "static.settle_s=1", "run_to_run.average_s=10",
         "run_to_run.runs=2", "run_to_run.settle_s=1"]
"""Two static positions, two power-ons: about 40 min of unit time a campaign."""
SEEDS = 2
NOISE_RUNS = 3
"""Power-ons of the model for the noise part of the true run-to-run sigma: few, to keep the test short."""
DASK = Path(sys.executable).with_name("dask")
SPEC = StudySpec("acceptance", str(DEFAULT_STATION), SEEDS, SHORT, population=str(POPULATION), noise_runs=NOISE_RUNS)

pytestmark = pytest.mark.slow


JITTER_DEG = 0.2
"""The simulated station is not bit-reproducible (a command lands at whatever unit time it arrives): the same
seed's figures differed by up to 0.025 deg on an idle machine, 0.072 deg and once 0.111 deg under CI load (a 30-s
dwell in tracking mode, where the heading still moves)."""


def figures(summary: dict) -> list[float]:
    r = summary["results"]
    return ([p["heading_error_deg"] for p in r["static_characteristic"]["positions"]]
            + [((h + 180.0) % 360.0) - 180.0 for h in r["run_to_run"]["headings_deg"]])


def assert_same_seeds(these: list[dict], those: list[dict]) -> None:
    """Same units exactly, the same measurements and truths to the station's timing jitter (a unit's truth is a
    noise-free campaign of it: computed again, not read from the study's truths/, it jitters as one)."""
    assert [(s["seed"], s["unit_serial"]) for s in these] == [(s["seed"], s["unit_serial"]) for s in those]
    for a, b in zip(these, those):
        assert max(abs(x - y) for x, y in zip(figures(a), figures(b))) < JITTER_DEG
        assert a["truth"].keys() == b["truth"].keys()
        for key, value in a["truth"].items():
            other = b["truth"][key]
            if isinstance(value, bool) or not isinstance(value, (int, float, list)):
                assert value == other, key
            else:
                assert np.allclose(value, other, rtol=0.0, atol=JITTER_DEG), key


@pytest.fixture(scope="module")
def local_study(tmp_path_factory):
    directory = tmp_path_factory.mktemp("local") / "study"
    args = ["study", "acceptance", "--population", str(POPULATION), "--seeds", str(SEEDS), "--out", str(directory),
            "--workers", "2", "--noise-runs", str(NOISE_RUNS), *[a for p in SHORT for a in ("--param", p)]]
    assert main(args) == 0
    return directory, args


def test_a_study_keeps_a_full_record_per_seed_and_reports(local_study):
    directory, _ = local_study
    summaries = load_summaries(directory)
    assert [s["seed"] for s in summaries] == list(range(SEEDS))
    assert len({s["unit_serial"] for s in summaries}) == SEEDS  # each seed its own member of the population
    for s in summaries:
        record = Path(s["record"])
        assert (record / "results.json").exists() and (record / "unit.sgraw").stat().st_size > 0
        assert s["verdict"] in ("PASS", "FAIL") and s["truth"] is not None
        station = (directory / f"seed-{s['seed']:04d}" / "station.toml").read_text()
        assert f"seed = {s['seed']}" in station
    # the seeds' simulated units really differ (own seed, own member): their measurements are not equal
    figures = [s["results"]["static_characteristic"]["max_abs_heading_error_deg"] for s in summaries]
    assert len(set(figures)) == SEEDS
    statistics = json.loads((directory / "statistics.json").read_text())
    assert statistics["verdict_rates"]["campaign"]["total"] == SEEDS
    passed = sum(s["verdict"] == "PASS" for s in summaries)
    assert statistics["verdict_rates"]["campaign"]["count"] == passed
    assert "static_characteristic.max_abs_heading_error_deg" in statistics["distributions"]
    decisions = statistics["decision_rates"]
    good = sum(s["truth"]["good"] for s in summaries)
    assert decisions["truly good units"]["count"] == good
    assert decisions["false accept (of all units)"]["count"] == sum(
        s["verdict"] == "PASS" and not s["truth"]["good"] for s in summaries)
    html = (directory / "study.html").read_text()
    assert "Wilson" in html and "false accept" in html and (directory / "study.png").stat().st_size > 0


def test_a_study_resumes_keeping_the_finished_seeds(local_study, tmp_path):
    directory, args = local_study
    copy = tmp_path / "study"
    shutil.copytree(directory, copy)
    kept = copy / "seed-0000" / SUMMARY
    kept_text, kept_time = kept.read_text(), kept.stat().st_mtime_ns
    (copy / "seed-0001" / SUMMARY).unlink()  # seed 1 as if interrupted
    again = run_study(SPEC, copy, workers=1)
    assert kept.read_text() == kept_text and kept.stat().st_mtime_ns == kept_time  # seed 0 not run again
    assert_same_seeds(again, load_summaries(directory))  # seed 1 run again: the same unit, the same figures


def test_a_changed_study_is_not_resumed_into_the_same_folder(local_study, capsys):
    directory, args = local_study
    changed = [a if a != "run_to_run.runs=2" else "run_to_run.runs=3" for a in args]
    assert main(changed) == 2
    assert "study.json" in capsys.readouterr().err


def test_an_explicit_scheduler_gives_the_same_units_and_figures(local_study, tmp_path):
    directory, _ = local_study
    scheduler_file = tmp_path / "scheduler.json"
    processes = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                   "--scheduler-file", str(scheduler_file)],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            processes.append(subprocess.Popen([str(DASK), "worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                                               "--no-dashboard"], cwd=tmp_path,
                                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
            assert len(client.scheduler_info()["workers"]) == 2
        explicit = tmp_path / "explicit"
        summaries = run_study(SPEC, explicit, scheduler=address)
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
    assert_same_seeds(summaries, load_summaries(directory))
    for s in range(SEEDS):  # the same population member ran, whichever worker drew it
        assert (explicit / f"seed-{s:04d}" / "unit.toml").read_text() == \
            (directory / f"seed-{s:04d}" / "unit.toml").read_text()
