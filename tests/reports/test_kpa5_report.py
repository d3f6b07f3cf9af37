"""sim-paper on sim-kpa5, end to end through the real station: the report states the lab, the operator, each
verdict's rule, the acceptance limit applied, U with its budget, the TUR and the specific risk, beside the paper."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SHORT = ["static.passes=2", "static.outer_step_deg=180", "static.middle_max_deg=0", "static.inner_step_deg=180",
         "static.dwell_s=60", "static.average_s=10", "run_to_run.runs=3", "run_to_run.average_s=10"]


def test_a_kpa5_acceptance_report_states_rule_limit_uncertainty_tur_and_risk(tmp_path: Path) -> None:
    args = [a for p in SHORT for a in ("--param", p)]
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "acceptance", "--station",
                           "fixtures/stations/sim-kpa5.toml", *args, "--param", "decision_rule=guarded-acceptance",
                           "--operator", "O. Perator", "--out", str(tmp_path / "record"),
                           "--history", str(tmp_path / "history.sqlite")],
                          cwd=ROOT, capture_output=True, text=True, timeout=900,
                          env={**os.environ, "BENCH_SIM_NVM": str(tmp_path / "nvm")})
    assert done.returncode in (0, 1), done.stderr
    results = json.loads((tmp_path / "record" / "results.json").read_text())
    static = next(m for m in results["measurements"] if m["name"] == "static max |heading error|")
    U = results["static_characteristic"]["budget"]["U"]  # noqa: N806
    assert static["acceptance_high"] == static["high"] - U and static["rule"].startswith("guarded acceptance")
    html = (tmp_path / "record" / "report.html").read_text(encoding="utf-8")
    for text in ("Bench Simulation Laboratory", "SIM-0000", "<th>Operator</th><td>O. Perator</td>",
                 "SIM-TT-0001, due 2027-12-31", "guarded acceptance (ILAC-G8:2019, w = U",
                 "Uncertainty budget of the maximum |heading error|", "Uncertainty budget of σ",
                 "(reduced method)", "2 passes instead of the paper&#39;s 3", "3 runs instead of the paper&#39;s 26"):
        assert text in html, text
    rows = re.findall(r"<tr><td>static max \|heading error\|</td>(.*?)</tr>", html, re.S)
    conformity = [[re.sub(r"<[^>]+>", "", c).strip() for c in re.findall(r"<td[^>]*>(.*?)</td>", r, re.S)]
                  for r in rows]
    [(_result, stated_u, seed, limit, applied, tur, risk, verdict)] = [c for c in conformity if len(c) == 8]
    assert seed == "0.34°" and limit == "0.34°" and f"{U:.2g}°" in stated_u
    assert applied == f"{0.34 - U:.4g}°" and tur == f"{0.34 / U:.1f}:1"
    assert re.fullmatch(r"(&lt; 0.01|[0-9.e-]+) % false (accept|reject)", risk) and verdict == static["verdict"]
    assert "Before this report is signed" not in html  # lab and operator recorded, certificate not yet due
