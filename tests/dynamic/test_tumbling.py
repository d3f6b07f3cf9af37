"""``procedures/tumbling.py`` on the simulated station: the unit through pitch ±90 deg at 10 deg/s with no fault,
the error map in the report; sim-paper passes its default limit, sim-degraded fails and the report says why."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]


def campaign(tmp_path: Path, unit: str) -> tuple[int, dict, str]:
    record = tmp_path / unit
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "tumbling", "--sim-unit",
                           f"fixtures/units/{unit}.toml", "--param", "sweeps=1", "--out", str(record), "--history",
                           str(tmp_path / "history.sqlite")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr  # finished: no fault through pitch ±90 deg
    return done.returncode, json.loads((record / "results.json").read_text()), (record / "report.html").read_text()


def test_sim_paper_tumbles_through_pitch_90_and_passes(tmp_path):
    code, results, html = campaign(tmp_path, "sim-paper")
    assert code == 0 and results["verdict"] == "PASS"
    section = results["tumbling"]
    visited = [edge for edge, row in zip(section["pitch_edges_deg"], section["maps"]["heading"]) if any(row)]
    assert visited[0] == -90.0 and visited[-1] == 75.0  # both the lowest and the highest pitch bins were reached
    # the heading error in motion stays at the unit's static level: no jump through the singular attitudes
    worst = abs(section["maxima"]["heading"]["error_deg"])
    assert worst < abs(section["error_before_deg"]) + 0.2
    assert "Tumbling (every attitude)" in html and "<svg" in html


def test_sim_degraded_fails_and_the_report_says_where_and_why(tmp_path):
    code, results, html = campaign(tmp_path, "sim-degraded")
    assert code == 1 and results["verdict"] == "FAIL"
    assert results["tumbling"]["failures"] and "FAIL:</strong>" in html
    assert "at rest before the tumble" in html
