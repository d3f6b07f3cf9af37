"""``procedures/rate_of_turn.py`` through the whole bench on the simulated station: sim-paper passes its
default limits, sim-degraded fails, and the report says which measurement failed and why."""

import math
from pathlib import Path

import numpy as np

from bench.station import DEFAULT_STATION, load_station
from bench.turntable.trajectory import RateProfile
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
        assert turn["horizontal_accel_m_s2"] == 0.0  # the default station's unit sits at the centre of rotation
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


def test_a_unit_off_the_centre_is_reported_the_centripetal_acceleration_of_the_turn(tmp_path):
    lever_arm = 0.5  # m forward of the outer axis, on a level table: all of it horizontal
    station = tmp_path / "station.toml"
    mounted = f"[mount]\nlever_arm_m = [{lever_arm}, 0, 0]\n"
    station.write_text(DEFAULT_STATION.read_text().replace("[mount]\n", mounted, 1))
    code, results, html = dynamic_campaign(tmp_path, "rate_of_turn", "sim-paper", [*SHORT, "--station", str(station)])
    assert code == 0
    # the closed form: centripetal Ω² r in the steady turn, tangential α r in the ramps: |a| = r √(α² + Ω⁴)
    rate, accel = math.radians(20.0), math.radians(20.0)
    jerk = load_station(station).axes[0].max_jerk
    profile = RateProfile(((rate, 10.0),), accel, jerk)
    t = np.arange(0.0, profile.duration, 1e-3)
    omega = profile.rate(t)
    peak = lever_arm * float(np.max(np.hypot(np.gradient(omega, t), omega ** 2)))  # 0.172 m/s², at a ramp's end
    assert peak > 2.0 * lever_arm * rate ** 2  # the ramps' 1.9 s carry the peak, not the steady turn's 0.061 m/s²
    for turn in results["rate_of_turn"]["turns"]:  # found 1 % below: the filter's 1.4 s shave the ramps' corner
        assert abs(turn["horizontal_accel_m_s2"] / peak - 1.0) < 0.03, turn["rate_deg_s"]
    assert "Horizontal acceleration" in html and "m/s²" in html
