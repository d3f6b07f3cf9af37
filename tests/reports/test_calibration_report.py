"""The calibration report says exactly what its verification re-estimated and judges only that; the version at the
start is the state before; residual and before/after figures; no run-together words or "-0.00′ ± 0.00′".

data/calibration-write-results.json is the results.json of a real campaign: ``bench run calibration --sim-unit
fixtures/units/sim-degraded.toml --param write=true --param static_s=20 --param verify_s=20``."""

from __future__ import annotations

import json
import re
from pathlib import Path

from bench.reports import render_report
from test_report import SNAPSHOT, _record

RESULTS = json.loads((Path(__file__).parent / "data" / "calibration-write-results.json").read_text())
CALIBRATION = {**SNAPSHOT, "procedure": "calibration", "parameters": {"write": True},
               "unit": {**SNAPSHOT["unit"], "calibration_version": 0}}


def _html(tmp_path: Path, results: dict) -> str:
    return render_report(_record(tmp_path, results, CALIBRATION))[0].read_text(encoding="utf-8")


def test_after_a_write_the_verification_claims_only_what_it_re_estimated(tmp_path: Path) -> None:
    html = _html(tmp_path, RESULTS)
    statement = html[html.index("<h2>Conformity statement</h2>"):]
    assert ("Calibration: residual errors after the write, re-estimated by the verification: gyro bias, accel bias, "
            "accel scale factor, accel misalignment (not re-estimated, not judged: gyro scale factor, gyro "
            "misalignment, g-sensitivity)") in statement
    assert "100 ppm" not in statement and "0.2 mrad" not in statement  # no limit claimed for what was not checked
    assert "re-estimated gyro bias, accel bias, accel scale factor, accel misalignment only" in html
    assert "0 (at the start of this campaign, before any write); written by this campaign: version 1" in html
    assert "stored before (the state before this campaign)" in html
    section = html[html.index("Calibration of the instrument errors</h2>"):html.index("<h2>Measurements</h2>")]
    assert section.count("<svg") == 2  # residuals per window; before/after the write
    assert not re.search(r"-0\.0+′ ± 0\.0+′", html) and "test.Gyro" not in html and "windows)where" not in html


def test_without_a_write_the_errors_are_judged_as_estimated_and_there_is_no_before_after(tmp_path: Path) -> None:
    calibration = {k: v for k, v in RESULTS["calibration"].items() if k not in ("verification", "coefficients_after")}
    html = _html(tmp_path, {**RESULTS, "calibration": {**calibration, "written": False}})
    assert "Calibration: errors of the unit&#39;s output" in html and "not re-estimated, not judged" not in html
    assert "were not written (parameter write = false)" in html and "written by this campaign" not in html
    section = html[html.index("Calibration of the instrument errors</h2>"):html.index("<h2>Measurements</h2>")]
    assert section.count("<svg") == 1
