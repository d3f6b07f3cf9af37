"""A reduced acceptance on a scripted unit, reported: title, deviations, seed paper, rule, U, budget, risk."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "procedures"))

from fake_session import run_procedure  # noqa: E402
from test_report import SNAPSHOT, _record  # noqa: E402

from bench.reports import render_report  # noqa: E402

REDUCED = {"static.passes": "1", "static.outer_step_deg": "90", "static.middle_max_deg": "30",
           "static.inner_step_deg": "180", "static.dwell_s": "0", "run_to_run.runs": "6",
           "decision_rule": "guarded-acceptance"}


def test_a_reduced_acceptance_says_so_in_its_title_and_lists_its_deviations_beside_the_paper(tmp_path: Path):
    run = run_procedure("acceptance", REDUCED, errors=lambda angles, n: (0.1 + 0.01 * (n % 2), 0.0, 0.0))
    assert run.results["static_characteristic"]["method_deviations"][0] == (
        "static characteristic: 1 pass instead of the paper's 3")
    assert "run-to-run: 6 runs instead of the paper's 26" in run.results["run_to_run"]["method_deviations"]
    html, _ = render_report(_record(tmp_path, run.results, {**SNAPSHOT, "parameters": REDUCED}))
    text = html.read_text(encoding="utf-8")
    assert "<title>Acceptance test report (reduced method) " in text
    assert "<h1>Acceptance test report (reduced method): strapdown gyrocompass</h1>" in text
    for line in ("1 pass instead of the paper&#39;s 3", "6 runs instead of the paper&#39;s 26",
                 "7 positions instead of the reference method&#39;s 19", "dwell 0 s instead of the reference"):
        assert line in text, line
    assert "Seed paper: 0.34°" in text and "Uncertainty budget of σ" in text
    assert "Uncertainty budget of the maximum" in text
    assert "guarded acceptance (ILAC-G8:2019, w = U" in text and "false accept" in text
    assert "One pass only: U lacks the pass-to-pass repeatability" in text
    # one pass in tracking mode: the inversion cannot be judged, is withheld, and nothing shown comes from it
    assert "Estimates withheld:" in text and "the fit cannot be judged" in text
    for derived in ("Heading pred.", "Gyro drift, °/h", "East drift, °/h", "RMS residual", "Rank, χ²"):
        assert derived not in text, derived
    # every verdict with its specific risk and its ILAC-G8 statement
    for m in run.results["measurements"]:
        if m["risk"] is not None:
            assert m["risk_kind"] in ("false accept", "false reject") and m["statement"] in (
                "pass", "conditional pass", "conditional fail", "fail")
