"""``procedures/ship_motion.py`` on the simulated station: sim-paper passes its defaults, sim-degraded fails,
and the report says which and why."""

from pathlib import Path

from dynamic_campaign import dynamic_campaign

SHORT = ["--param", "motion_s=60", "--param", "settle_s=20"]


def campaign(tmp_path: Path, unit: str) -> tuple[int, dict, str]:
    return dynamic_campaign(tmp_path, "ship_motion", unit, SHORT)


def test_sim_paper_passes_at_north_and_intercardinal(tmp_path):
    code, results, html = campaign(tmp_path, "sim-paper")
    assert code == 0 and results["verdict"] == "PASS"
    north, intercardinal = results["ship_motion"]["motions"]
    assert (north["heading_deg"], intercardinal["heading_deg"]) == (0.0, 45.0)
    for motion in (north, intercardinal):
        # the reference follows the table: the unit's pitch and roll agree with it in motion (5 deg amplitudes)
        assert motion["pitch_peak_deg"] < 0.1 and motion["roll_peak_deg"] < 0.1
        assert max(map(abs, motion["series"]["reference_rate_deg_s"])) > 0.5  # the yaw is in the record
    assert abs(north["clock_offset_s"] - intercardinal["clock_offset_s"]) < 2e-3  # one constant clock offset
    assert "Ship motion (Scorsby table)" in html and "<svg" in html


def test_sim_degraded_fails_and_the_report_says_why(tmp_path):
    code, results, html = campaign(tmp_path, "sim-degraded")
    assert code == 1 and results["verdict"] == "FAIL"
    failed = [m["name"] for m in results["measurements"] if m["verdict"] == "FAIL"]
    assert failed and failed[0] in html and "FAIL:</strong>" in html
    assert "already at rest before the motion" in html or "the motion took the error" in html
