"""A campaign on a station that names a lab, run by a named operator: the snapshot keeps both, the lab's rule is
the procedure's default, its certificate's coming due date is warned of on the command line and in the report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SHORT = ["--param", "runs=2", "--param", "average_s=5", "--param", "settle_s=0"]


def test_bench_run_records_the_operator_and_the_lab_and_warns_of_the_certificate(tmp_path: Path) -> None:
    lab = tmp_path / "lab.toml"
    lab.write_text((ROOT / "fixtures" / "labs" / "sim-lab.toml").read_text()
                   .replace("warn_days = 30", "warn_days = 3650")
                   .replace('rule = "simple"', 'rule = "guarded-acceptance"'))
    station = tmp_path / "station.toml"
    station.write_text((ROOT / "fixtures" / "stations" / "sim-kpa5.toml").read_text().replace(
        'lab = "fixtures/labs/sim-lab.toml"', f'lab = "{lab}"'))
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "run_to_run", "--station", str(station),
                           *SHORT, "--operator", "O. Perator", "--out", str(tmp_path / "record"),
                           "--history", str(tmp_path / "history.sqlite")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode in (0, 1), done.stderr
    assert "warning: the table's certificate SIM-TT-0001 is due on 2027-12-31" in done.stderr
    snapshot = json.loads((tmp_path / "record" / "snapshot.json").read_text())
    assert snapshot["operator"] == "O. Perator" and snapshot["lab"]["name"] == "Bench Simulation Laboratory"
    assert snapshot["parameters"]["decision_rule"] == "guarded-acceptance"
    results = json.loads((tmp_path / "record" / "results.json").read_text())
    rules = {m["name"]: m["rule"] for m in results["measurements"] if m.get("verdict") != "INFO"}
    assert rules["run-to-run sigma of heading"].startswith("guarded acceptance")
    assert rules["run-to-run spread of heading"].startswith("guarded acceptance")  # its own distribution now
    html = (tmp_path / "record" / "report.html").read_text(encoding="utf-8")
    assert "Bench Simulation Laboratory" in html and "O. Perator" in html and "is due on 2027-12-31" in html
