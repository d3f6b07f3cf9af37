"""``procedures/tumbling.py`` on the simulated station: the unit through pitch ±90 deg at 10 deg/s with no fault,
the error map in the report; sim-paper passes its default limit, sim-degraded fails and the report says why."""

from pathlib import Path

from dynamic_campaign import dynamic_campaign


def campaign(tmp_path: Path, unit: str) -> tuple[int, dict, str]:
    return dynamic_campaign(tmp_path, "tumbling", unit, ["--param", "sweeps=1"])


def test_sim_paper_tumbles_through_pitch_90_and_passes(tmp_path):
    code, results, html = campaign(tmp_path, "sim-paper")
    assert code == 0 and results["verdict"] == "PASS"
    section = results["tumbling"]
    visited = [edge for edge, row in zip(section["pitch_edges_deg"], section["maps"]["heading"]) if any(row)]
    assert visited[0] == -90.0 and visited[-1] == 75.0  # both the lowest and the highest pitch bins were reached
    # the heading error in motion stays at the unit's static level: no jump through the singular attitudes
    worst = abs(section["maxima"]["heading"]["error_deg"])
    assert worst < abs(section["error_before_deg"]) + 0.2
    assert section["horizontal_accel_m_s2"] == 0.0  # the default station's unit sits at the centre of rotation
    assert "Tumbling (every attitude)" in html and "<svg" in html


def test_sim_degraded_fails_and_the_report_says_where_and_why(tmp_path):
    code, results, html = campaign(tmp_path, "sim-degraded")
    assert code == 1 and results["verdict"] == "FAIL"
    assert results["tumbling"]["failures"] and "FAIL:</strong>" in html
    assert "at rest before the tumble" in html
