"""The calibration procedure through the simulated station: CAN table, serial unit, the record, the report."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from bench.station import load_station

ROOT = Path(__file__).parents[2]
EXIT = {"PASS": 0, "FAIL": 1}
"""The exit code of a finished campaign, by its verdict."""
TRUE_TABLE = {"azimuth_offset_deg": 0.08, "level_pitch_arcmin": 4.0, "level_roll_arcmin": -3.0}

CONSTANT_UNIT = """
[unit]
serial = "CONST-CAL-1"
[gyro]
bias_dph = [0.25, -0.30, 0.20]
scale_factor_ppm = [400.0, -300.0, 350.0]
misalignment_mrad = [[0.0, 0.8, -0.5], [-0.6, 0.0, 0.7], [0.5, -0.9, 0.0]]
g_sensitivity_dph_per_g = [[0.01, 0.003, 0.0], [0.0, -0.02, 0.0], [0.004, 0.0, 0.015]]
[accel]
bias_ug = [600.0, -500.0, 400.0]
scale_factor_ppm = [500.0, -400.0, 300.0]
misalignment_mrad = [[0.0, 0.6, 0.4], [-0.5, 0.0, 0.5], [0.3, -0.6, 0.0]]
"""
"""Noise-free, no turn-on repeatability: the errors are constants the calibration must find exactly."""


def station_with_table_errors(tmp_path: Path) -> Path:
    """sim-kpa5 (table installed within its certificate, believed perfect), truth 0.08 deg off north, exact encoders."""
    lines = []
    for line in (ROOT / "fixtures" / "stations" / "sim-kpa5.toml").read_text().splitlines():
        key = line.split("=")[0].strip()
        if line.startswith(("mount_misalignment_arcsec", "position_noise_arcsec")):
            line = f"{key} = {'[0.0, 0.0, 0.0]' if key.startswith('mount') else 0.0}"
        lines.append(line)
    text = "\n".join(lines) + "\n"
    truth_start = text.index("[simulation]")
    simulation = text[truth_start:]
    for key, value in TRUE_TABLE.items():
        simulation = "\n".join(f"{key} = {value}" if line.startswith(key) else line for line in simulation.splitlines())
    path = tmp_path / "station.toml"
    path.write_text(text[:truth_start] + simulation + "\n")
    return path


def complete_lines(path: Path) -> list[dict]:
    """The results log's entries (a line torn by the kill stays in the file, skipped)."""
    entries = []
    for line in path.read_bytes().splitlines():
        try:
            entries.append(json.loads(line))
        except ValueError:
            pass
    return entries


def bench_run(tmp_path: Path, name: str, procedure: str, *options: str) -> tuple[int, dict, Path]:
    out = tmp_path / name
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", procedure, "--out", str(out),
                           "--history", str(tmp_path / "history.sqlite"), *options],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)
    results = json.loads((out / "results.json").read_text())
    assert done.returncode == EXIT[results["verdict"]], done.stderr
    return done.returncode, results, out


def test_a_noise_free_unit_and_the_table_installation_are_recovered(tmp_path):
    unit = tmp_path / "unit.toml"
    unit.write_text(CONSTANT_UNIT)
    station = station_with_table_errors(tmp_path)
    code, results, record = bench_run(tmp_path, "cal", "calibration", "--station", str(station), "--sim-unit", str(unit),
                                      "--param", "static_s=10")
    truth = tomllib.loads(CONSTANT_UNIT)
    calibration, table = results["calibration"], results["table"]
    for sensor, bias_key in (("gyro", "bias_dph"), ("accel", "bias_ug")):
        expected = {f"{sensor}_{bias_key}": truth[sensor][bias_key],
                    f"{sensor}_scale_factor_ppm": truth[sensor]["scale_factor_ppm"],
                    f"{sensor}_misalignment_mrad": truth[sensor]["misalignment_mrad"]}
        floors = {"bias_dph": 0.001, "bias_ug": 2.0, "scale_factor_ppm": 5.0, "misalignment_mrad": 0.01}
        for key, value in expected.items():
            floor = next(f for suffix, f in floors.items() if key.endswith(suffix))
            np.testing.assert_allclose(calibration[key], value, rtol=0.02, atol=floor, err_msg=key)
    np.testing.assert_allclose(calibration["gyro_g_sensitivity_dph_per_g"], truth["gyro"]["g_sensitivity_dph_per_g"],
                               rtol=0.02, atol=0.001)
    assert abs(table["azimuth_offset_deg"] - TRUE_TABLE["azimuth_offset_deg"]) < 0.01
    np.testing.assert_allclose(np.array(table["level_error_deg"]) * 60.0,
                               [TRUE_TABLE["level_pitch_arcmin"], TRUE_TABLE["level_roll_arcmin"]], atol=0.05)
    # the errors are large, nothing was written: the unit is out of calibration
    assert code == 1 and calibration["verdict"] == "FAIL" and calibration["written"] is False
    assert calibration["coefficients_before"]["gyro"]["bias_deg_h"] == [0.0, 0.0, 0.0]
    measured = load_station(record / "station-measured.toml")  # a station file the bench takes as it is
    assert abs(math.degrees(measured.installation.azimuth_offset) - 0.08) < 0.01
    assert abs(math.degrees(measured.installation.level_pitch) * 60.0 - 4.0) < 0.05
    assert measured.turntable == load_station(station).turntable  # nothing else changed
    html = (record / "report.html").read_text()
    assert "Calibration of the instrument errors" in html and "Table installation measured" in html


def test_the_degraded_unit_fails_acceptance_until_calibrated_then_passes(tmp_path):
    """The issue's proof: one unit (its memory kept between campaigns), before and after `write=true`."""
    degraded = ["--sim-unit", str(ROOT / "fixtures" / "units" / "sim-degraded.toml")]
    code, before, _ = bench_run(tmp_path, "before", "acceptance", *degraded, "--param", "static.passes=1",
                                "--param", "run_to_run.runs=4")
    assert code == 1 and before["static_characteristic"]["verdict"] == "FAIL"

    code, calibrated, record = bench_run(tmp_path, "calibration", "calibration", *degraded, "--param", "write=true",
                                         "--param", "static_s=60")
    section = calibrated["calibration"]
    assert code == 0 and section["written"] is True and section["verdict"] == "PASS"
    after = section["coefficients_after"]
    assert after["version"] == section["coefficients_before"]["version"] + 1
    np.testing.assert_allclose(after["gyro"]["bias_deg_h"], [0.25, -0.30, 0.20], atol=0.015)  # + turn-on draw
    np.testing.assert_allclose(after["accel"]["scale_ppm"], [500.0, -400.0, 300.0], atol=5.0)
    residual = section["verification"]
    assert max(map(abs, residual["gyro_bias_dph"])) < 0.02 and max(map(abs, residual["accel_bias_ug"])) < 5.0
    assert "residual errors after the write" in (record / "report.html").read_text()
    # the verification judges what it re-estimated: an off-diagonal misalignment (with its u), never the diagonal
    # that is zero by construction (a residual of 0 ± 0 with a risk of 0)
    misalignment = next(m for m in calibrated["measurements"] if m["name"] == "residual max |accel misalignment|")
    assert misalignment["uncertainty"] > 0 and misalignment["value"] > 0 and 0 < misalignment["risk"]
    assert not any(m["name"].startswith("residual max |gyro") and "scale" in m["name"] for m in calibrated["measurements"])

    code, accepted, _ = bench_run(tmp_path, "after", "acceptance", *degraded)
    assert accepted["unit_serial"] == before["unit_serial"]
    assert accepted["static_characteristic"]["max_abs_heading_error_deg"] < 0.34
    assert code == 0 and accepted["verdict"] == "PASS"
    assert math.isclose(accepted["latitude_deg"], 51.53)


def test_a_killed_calibration_resumes_and_estimates_what_a_run_through_does(tmp_path):
    unit = tmp_path / "unit.toml"
    unit.write_text(CONSTANT_UNIT)
    options = ["--sim-unit", str(unit), "--param", "headings=2", "--param", "static_s=5",
               "--history", str(tmp_path / "h.sqlite")]
    _, through, _ = bench_run(tmp_path, "through", "calibration", *options[:-2])
    resumed = tmp_path / "resumed"
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", "calibration", "--out", str(resumed),
                                *options], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if (resumed / "results.jsonl").exists() and len((resumed / "results.jsonl").read_text().splitlines()) >= 5:
            break
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "calibration", "--resume", str(resumed),
                           "--history", str(tmp_path / "h.sqlite")], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    verdict = json.loads((resumed / "results.json").read_text())["verdict"]
    assert done.returncode == EXIT[verdict], done.stderr
    keys = [entry["key"] for entry in complete_lines(resumed / "results.jsonl")]
    assert len(keys) == len(set(keys)) == 12 + 8  # every window once, nothing measured twice
    again = json.loads((resumed / "results.json").read_text())["calibration"]
    # the same within the recovery bounds: the table's encoder noise (0.3 arcsec) differs between the runs
    for key, bound in (("gyro_bias_dph", 0.001), ("gyro_scale_factor_ppm", 5.0), ("accel_bias_ug", 2.0),
                       ("accel_misalignment_mrad", 0.01)):
        np.testing.assert_allclose(again[key], through["calibration"][key], rtol=0, atol=bound, err_msg=key)


def white_noise_unit_text() -> str:
    """The paper's unit with only its white noise: the same constant errors in every window and run."""
    lines = [line for line in (ROOT / "fixtures" / "units" / "sim-paper.toml").read_text().splitlines()
             if not line.startswith(("bias_repeatability", "bias_instability"))]
    return "\n".join(lines).replace('serial = "SIM-PAPER-0001"', 'serial = "SIM-WHITE-0001"') + "\n"


def test_the_procedure_on_many_seeds_is_unbiased_and_efficient(tmp_path):
    """Through the station on 6 seeds: estimates within 3 u of the truth, u as the unit's noise implies."""
    from bench.analysis.calibration import fit, model
    from bench.analysis.calibration.windows import Window
    from bench.sim.unit.definition import load_unit

    unit_file = tmp_path / "white.toml"
    unit_file.write_text(white_noise_unit_text())
    unit = load_unit(unit_file)
    base = (ROOT / "fixtures" / "stations" / "sim.toml").read_text().replace("position_noise_arcsec = 0.3",
                                                                            "position_noise_arcsec = 0.0")
    truth = np.concatenate([unit.gyro.bias, (unit.gyro.gain - np.eye(3)).ravel(), unit.gyro.g_sensitivity.ravel(),
                            unit.accel.bias, (unit.accel.gain - np.eye(3)).ravel(), np.zeros(3)])
    z, ratios = [], []
    for seed in range(1, 7):
        station_file = tmp_path / f"station-{seed}.toml"
        station_file.write_text(base.replace("seed = 1", f"seed = {seed}"))
        _, results, record = bench_run(tmp_path, f"seed-{seed}", "calibration", "--station", str(station_file),
                                       "--sim-unit", str(unit_file), "--param", "static_s=30")
        windows = [Window.from_dict(json.loads(line)["window"])
                   for line in (record / "results.jsonl").read_text().splitlines()]
        station = load_station(station_file)
        geometry = model.Geometry(station.site, np.zeros(3), station.mount.body_to_platform())
        estimate = fit.estimate(windows, geometry)  # the record alone gives the estimate back
        np.testing.assert_allclose(estimate.value("gyro.bias") / (math.pi / 180 / 3600),
                                   results["calibration"]["gyro_bias_dph"], rtol=1e-9, atol=1e-12)
        sigma = np.array([np.concatenate([unit.gyro.white_noise, unit.accel.white_noise]) / math.sqrt(w.duration)
                          for w in windows]).ravel()
        jacobian = model.jacobian(truth, windows, geometry) / sigma[:, None]
        implied = np.sqrt(np.diag(np.linalg.inv(jacobian.T @ jacobian)))
        z.append((estimate.theta - truth) / estimate.sigma)
        ratios.append(estimate.sigma / implied)
    z, ratios = np.array(z), np.array(ratios)
    assert np.mean(np.abs(z) > 3.0) < 0.02 and np.abs(z).max() < 4.5, np.abs(z).max()
    assert 0.6 < math.sqrt(np.mean(z ** 2)) < 1.4
    assert np.all((ratios > 1 / 1.5) & (ratios < 1.5)), (ratios.min(), ratios.max())
