"""``procedures/ship_motion.py`` on the simulated station: sim-paper settles in motion and passes its defaults,
with its clock's drift recovered over the campaign; sim-degraded fails; a unit that does not settle fails its
settling time, and the report says which and why."""

import json
from pathlib import Path

import pytest
from dynamic_campaign import dynamic_campaign, with_clock_drift

from bench.reports.render import render_report

SHORT = ["--param", "motion_s=60", "--param", "interval_s=10", "--param", "settling_limit_s=40"]


def campaign(tmp_path: Path, unit: str | Path, *params: str) -> tuple[int, dict, str]:
    return dynamic_campaign(tmp_path, "ship_motion", unit, [*SHORT, *params])


def test_sim_paper_settles_in_motion_passes_and_its_clock_drift_is_recovered(tmp_path):
    code, results, html = campaign(tmp_path, with_clock_drift(tmp_path, "sim-paper", 20.0))
    assert code == 0 and results["verdict"] == "PASS"
    section = results["ship_motion"]
    north, intercardinal = section["motions"]
    assert (north["heading_deg"], intercardinal["heading_deg"]) == (0.0, 45.0)
    for motion in (north, intercardinal):
        # its error moves by far less than the 0.7 deg band in motion: settled at the third reading
        assert motion["settling_s"] == pytest.approx(30.0) and len(motion["readings_deg"]) == 6
        assert max(motion["readings_deg"]) - min(motion["readings_deg"]) < 0.7
        # the reference follows the table: the unit's pitch and roll agree with it in motion (5 deg amplitudes)
        assert motion["pitch_peak_deg"] < 0.1 and motion["roll_peak_deg"] < 0.1
        assert max(map(abs, motion["series"]["reference_rate_deg_s"])) > 0.5  # the yaw is in the record
    # 20 ppm over the ~2 min between the motions: 2.4 ms, found from the two records' offsets
    clock = section["clock"]
    assert clock["drift_ppm"] == pytest.approx(20.0, abs=2.0 * clock["u_drift_ppm"]) and clock["u_drift_ppm"] < 5.0
    assert intercardinal["clock_offset_s"] - north["clock_offset_s"] == pytest.approx(
        20e-6 * (intercardinal["clock_epoch_s"] - north["clock_epoch_s"]), abs=0.5e-3)
    assert all(r["u_timing_deg"] < 0.01 for r in clock["records"])
    drift = next(m for m in results["measurements"] if m["name"] == "clock drift, unit against table")
    assert drift["value"] == clock["drift_ppm"] and drift["uncertainty"] == clock["u_drift_ppm"]
    assert "Ship motion (Scorsby table)" in html and "<svg" in html and "Settled after" in html and "ppm" in html


def test_sim_degraded_fails_and_the_report_says_why(tmp_path):
    code, results, html = campaign(tmp_path, "sim-degraded")
    assert code == 1 and results["verdict"] == "FAIL"
    failed = [m["name"] for m in results["measurements"] if m["verdict"] == "FAIL"]
    assert failed and failed[0] in html and "FAIL:</strong>" in html
    assert "already at rest before the motion" in html or "the motion took the error" in html
    # a record made before the campaign's clock fit (no ``clock``) still renders, and says it has none
    record = tmp_path / "sim-degraded"
    del results["ship_motion"]["clock"]
    (record / "results.json").write_text(json.dumps(results))
    render_report(record)
    again = (record / "report.html").read_text()
    assert "No clock relation fitted over the campaign" in again and failed[0] in again


def test_a_unit_that_never_settles_in_motion_fails_its_settling_time_with_the_reason(tmp_path):
    code, results, html = campaign(tmp_path, "sim-paper", "--param", "band_deg=0")  # no readings can agree
    assert code == 1 and results["verdict"] == "FAIL"
    for motion in results["ship_motion"]["motions"]:
        assert motion["settling_s"] is None and motion["mean_deg"] is None and motion["peak_deg"] is None
    settling = [m for m in results["measurements"] if m["name"].startswith("settling time in motion")]
    assert [m["verdict"] for m in settling] == ["FAIL", "FAIL"] and all(m["value"] > 40.0 for m in settling)
    assert not any(m["name"].startswith(("mean heading error", "peak |heading")) for m in results["measurements"])
    assert "did not settle in motion within the record" in html and "no dynamic error was judged" in html
