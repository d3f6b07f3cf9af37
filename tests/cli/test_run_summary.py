"""The end of ``bench run`` as a person reads it: the phase beside the progress, each measurement beside
its limit and the seed paper's figure, and an aborted run's resume command."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]


def test_a_campaign_prints_its_phases_and_each_measurement_beside_its_limit_and_the_paper(tmp_path):
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "run_to_run", "--param", "runs=2",
                           "--param", "average_s=10", "--out", str(tmp_path / "r"), "--history",
                           str(tmp_path / "h.sqlite")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1) and "Traceback" not in done.stderr, done.stderr
    progress = [line for line in done.stderr.splitlines() if line.startswith("[")]
    assert [line.split("]")[1].split()[0] for line in progress[1:]] == ["1/4", "2/4", "3/4", "4/4"]
    assert ["position the table" in progress[1], "run 1" in progress[2], "run 2" in progress[3],
            "statistics" in progress[4]] == [True] * 4
    sigma = next(line for line in done.stdout.splitlines() if "run-to-run sigma of heading" in line)
    verdict = "PASS" if done.returncode == 0 else "FAIL"
    assert sigma.split()[0] in ("PASS", "FAIL") and "limit <= 0.054" in sigma and "(seed paper: 0.054)" in sigma
    assert done.stdout.splitlines()[-2].startswith(f"{verdict}  record {tmp_path / 'r'}")
