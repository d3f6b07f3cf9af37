"""Acceptance campaigns on the simulated station against the seed paper's figures."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from bench.gyrocompass import error_equations as ee
from bench.sim.unit.definition import load_unit
from bench.station import load_station

ROOT = Path(__file__).parents[2]
EXIT = {"PASS": 0, "FAIL": 1}
"""The exit code of a finished campaign, by its verdict."""
STATION = load_station(ROOT / "fixtures" / "stations" / "sim.toml")


def campaign(tmp_path: Path, procedure: str, *options: str) -> tuple[int, dict]:
    out = tmp_path / "record"
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", procedure, "--out", str(out),
                           "--history", str(tmp_path / "history.sqlite"), *options],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)
    results = json.loads((out / "results.json").read_text())
    assert done.returncode == EXIT[results["verdict"]], done.stderr
    return done.returncode, results


def test_the_paper_unit_reproduces_the_paper(tmp_path):
    code, results = campaign(tmp_path, "acceptance")
    static, runs = results["static_characteristic"], results["run_to_run"]
    assert abs(static["max_abs_heading_error_deg"] - 0.34) < 0.3 * 0.34
    # sigma over 26 runs scatters by 14 % (1 sigma): the paper's 0.054 must lie in the measured sigma's
    # 99 % interval (chi-square, 25 dof); sim-paper's own sigma is about 0.06 (docs/study.md)
    sigma, dof = runs["sigma_heading_deg"], runs["n_runs"] - 1
    assert sigma * math.sqrt(dof / chi2.ppf(0.995, dof)) < 0.054 < sigma * math.sqrt(dof / chi2.ppf(0.005, dof))
    assert runs["n_runs"] == 26 and static["passes"] == 3
    passed = (static["max_abs_heading_error_deg"] <= 0.34 and sigma <= 0.054 and runs["spread_heading_deg"] <= 0.3)
    assert results["verdict"] == ("PASS" if passed else "FAIL") and code == (0 if passed else 1)
    assert (tmp_path / "record" / "report.pdf").read_bytes().startswith(b"%PDF")


def test_the_degraded_unit_fails_and_the_report_says_why(tmp_path):
    code, results = campaign(tmp_path, "acceptance", "--sim-unit", str(ROOT / "fixtures/units/sim-degraded.toml"),
                             "--param", "static.passes=1", "--param", "run_to_run.runs=4")
    assert code == 1 and results["verdict"] == "FAIL"
    assert results["static_characteristic"]["verdict"] == "FAIL"
    assert results["static_characteristic"]["max_abs_heading_error_deg"] > 0.34
    html = (tmp_path / "record" / "report.html").read_text()
    assert "FAIL" in html and "0.34" in html


COARSE = ["--param", "passes=1", "--param", "outer_step_deg=120", "--param", "middle_step_deg=60",
          "--param", "inner_step_deg=120"]


def test_an_error_free_unit_has_no_static_error(tmp_path):
    _, results = campaign(tmp_path, "static_characteristic", "--sim-unit", str(ROOT / "fixtures/units/sim-ideal.toml"),
                          *COARSE, "--param", "dwell_s=60")
    for position in results["static_characteristic"]["positions"]:
        for key in ("heading_error_deg", "pitch_error_deg", "roll_error_deg"):
            assert abs(position[key]) < 0.01, (position, key)


def test_realign_mode_errors_follow_the_error_equations(tmp_path):
    unit_file = tmp_path / "constant.toml"
    unit_file.write_text('[unit]\nserial = "CONST-1"\n[gyro]\nbias_dph = [0.03, -0.04, 0.02]\n'
                         'scale_factor_ppm = [100.0, -80.0, 50.0]\n[accel]\nbias_ug = [80.0, -60.0, 50.0]\n'
                         'scale_factor_ppm = [60.0, 40.0, -50.0]\n')
    _, results = campaign(tmp_path, "static_characteristic", "--sim-unit", str(unit_file), *COARSE,
                          "--param", "mode=realign", "--param", "dwell_s=0")
    definition = load_unit(unit_file)
    latitude, gravity = STATION.site.latitude, STATION.site.gravity
    for position in results["static_characteristic"]["positions"]:
        angles = np.radians([position["outer_deg"], position["middle_deg"], position["inner_deg"]])
        attitude = Rotation.from_euler("ZYX", angles)
        heading, pitch, _ = attitude.as_euler("ZYX")
        drift, bias = ee.effective_errors(definition.gyro, definition.accel, attitude, latitude, gravity)
        predicted = ee.initial_alignment(heading, pitch, drift, bias, latitude, gravity)
        for key, value in (("heading_error_deg", predicted.heading), ("pitch_error_deg", predicted.pitch),
                           ("roll_error_deg", predicted.roll)):
            expected = math.degrees(value)
            assert abs(position[key] - expected) < 0.05 * abs(expected) + 0.003, (position, key, expected)
