"""``procedures/rate_of_turn.py`` through the whole bench on the simulated station: sim-paper passes its
default limits, sim-degraded fails, and the report says which measurement failed and why."""

from pathlib import Path

from dynamic_campaign import dynamic_campaign

SHORT = ["--param", "rates_deg_s=20", "--param", "before_s=10", "--param", "after_s=20"]


def campaign(tmp_path: Path, unit: str) -> tuple[int, dict, str]:
    return dynamic_campaign(tmp_path, "rate_of_turn", unit, SHORT)


def test_sim_paper_passes_the_default_limits_in_both_directions(tmp_path):
    code, results, html = campaign(tmp_path, "sim-paper")
    assert code == 0 and results["verdict"] == "PASS"
    section = results["rate_of_turn"]
    assert [t["rate_deg_s"] for t in section["turns"]] == [20.0, -20.0]
    first, second = section["turns"]
    # the table's and the unit's clocks differ by one constant offset: both turns find the same one
    spread = abs(first["clock_offset_s"] - second["clock_offset_s"])
    assert spread < 3.0 * (first["u_clock_offset_s"] ** 2 + second["u_clock_offset_s"] ** 2) ** 0.5 + 1e-3
    clock = section["clock"]  # and the campaign's fit over both finds no drift (sim-paper's clock keeps time)
    assert abs(clock["drift_ppm"]) < 3.0 * clock["u_drift_ppm"] + 1.0 and len(clock["records"]) == 2
    for turn in section["turns"]:
        assert abs(turn["latency_s"]) < 3.0 * turn["u_latency_s"] + 0.005  # the model outputs without delay
        assert max(map(abs, turn["series"]["reference_rate_deg_s"])) > 19.9  # the turn is in the record
    judged = {m["name"]: m for m in results["measurements"] if m["verdict"] != "INFO"}
    assert len(judged) == 4 and all(m["verdict"] == "PASS" for m in judged.values())
    limit = judged["heading error after the turn at +20 deg/s"]["high"]
    assert abs(limit - 0.75 / 0.6225) < 0.01  # ISO 22090-1's 0.75 deg x sec(51.53 deg)
    assert "Rate of turn (heading in motion)" in html and "<svg" in html and "fitted over the campaign" in html


def test_sim_degraded_fails_and_the_report_names_the_failing_measurement_and_its_cause(tmp_path):
    code, results, html = campaign(tmp_path, "sim-degraded")
    assert code == 1 and results["verdict"] == "FAIL"
    failed = [m["name"] for m in results["measurements"] if m["verdict"] == "FAIL"]
    assert failed and all("heading error" in name for name in failed)
    assert results["rate_of_turn"]["failures"]
    assert "FAIL:</strong>" in html and failed[0] in html
    assert "already at rest before the turn" in html  # the static error, not the turn, is the cause here
