"""``procedures/settling.py`` on the simulated station: sim-paper passes ISO 22090-1's limits (scaled by sec φ),
sim-degraded fails its settle point error, and the report says which and why."""

from pathlib import Path

from dynamic_campaign import dynamic_campaign

SHORT = ["--param", "settle_readings=3", "--param", "interval_s=10", "--param", "settle_interval_s=10"]


def campaign(tmp_path: Path, unit: str) -> tuple[int, dict, str]:
    return dynamic_campaign(tmp_path, "settling", unit, SHORT)


def test_sim_paper_settles_within_the_limits_at_four_headings(tmp_path):
    code, results, html = campaign(tmp_path, "sim-paper")
    assert code == 0 and results["verdict"] == "PASS"
    rows = results["settling"]["rows"]
    assert sorted({r["heading_deg"] for r in rows}) == [0.0, 90.0, 180.0, 270.0] and len(rows) == 8
    # settled after its alignment (the unit's own stages), three readings 10 s apart: later than the alignment
    assert all(r["settling_time_s"] > 600.0 for r in rows)
    assert "Settling and settle point (ISO 22090-1)" in html


def test_sim_degraded_fails_its_settle_point_error_and_the_report_says_why(tmp_path):
    code, results, html = campaign(tmp_path, "sim-degraded")
    assert code == 1
    failed = [m["name"] for m in results["measurements"] if m["verdict"] == "FAIL"]
    assert any(name.startswith("settle point error") for name in failed)
    assert "FAIL:</strong>" in html and ("heading-dependent error" in html or "moved by up to" in html)
