"""The next campaign's report on a station shows its unit's control charts there, with the out-of-control alarm.

A history holds ten baseline campaigns of SIM-PAPER-0001 on the station `sim` whose run-to-run spread sits
at 5 deg with a moving range of 0.002 deg: whatever a real campaign measures (a few hundredths of a degree) is
far outside those limits, so the campaign that follows is out of control, and its results.json and report say
so. A unit with no earlier campaign gets no section (nothing to chart)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bench.campaign.runner import run_campaign
from bench.history import Entry, History
from bench.reports import render_report
from bench.sim.station import NVM_DIRECTORY_ENV
from bench.station import REPO_ROOT

STATION = REPO_ROOT / "fixtures" / "stations" / "sim.toml"
SHORT = ["runs=2", "average_s=5", "settle_s=0"]


def _baseline(history: History) -> None:
    for i in range(10):
        started = f"20261201T{i:02d}0000Z"
        history.finish(Entry(f"/old/{i}", "SIM-PAPER-0001", "run_to_run", started, started, "PASS",
                             {"spread_heading_deg": 5.0 + 0.002 * (i % 2), "sigma_heading_deg": 0.05 + 0.001 * (i % 2)},
                             "sim", "SG", "h"))


@pytest.fixture
def campaign(tmp_path, monkeypatch):
    monkeypatch.setenv(NVM_DIRECTORY_ENV, str(tmp_path / "nvm"))

    def run(history: Path, name: str, station: Path = STATION):
        outcome = run_campaign("run_to_run", station, assignments=SHORT, out=tmp_path / name, history=history)
        assert outcome.results is not None, outcome.detail
        return outcome
    return run


def test_the_next_campaign_on_the_station_reports_its_chart_and_the_alarm(tmp_path, campaign):
    history = tmp_path / "history.sqlite"
    _baseline(History(history))
    outcome = campaign(history, "next")
    section = json.loads((outcome.directory / "results.json").read_text())["control_chart"]
    assert section["station"] == "sim" and section["unit"] == "SIM-PAPER-0001" and section["alarm"] is True
    charts = {c["figure"]: c for c in section["charts"]}
    spread = charts["spread_heading_deg"]
    assert len(spread["points"]) == 11 and spread["points"][-1]["record"] == str(outcome.directory)
    assert spread["points"][-1]["out"] and not any(p["out"] for p in spread["points"][:10])
    assert spread["summary"].startswith("OUT OF CONTROL: SIM-PAPER-0001 on sim, spread_heading_deg (ewma)")
    html_path, pdf = render_report(outcome.directory)
    html = html_path.read_text()
    part = html[html.index("Control charts: this unit and the station"):]
    assert "OUT OF CONTROL" in part and part.count("<svg") >= len(charts)
    assert pdf.is_file() and pdf.stat().st_size > 0


def test_a_unit_without_earlier_campaigns_on_the_station_gets_no_chart(tmp_path, campaign):
    outcome = campaign(tmp_path / "history.sqlite", "first")
    assert "control_chart" not in json.loads((outcome.directory / "results.json").read_text())
    assert "Control charts: this unit" not in render_report(outcome.directory)[0].read_text()


def test_a_campaign_of_any_unit_on_a_station_whose_check_standard_is_out_of_control_warns_and_reports_it(
        tmp_path, campaign):
    """The station names CHECK-1 its check standard; CHECK-1's latest campaign there left its limits. The next
    campaign on the station, of another unit with no history, warns before it starts and its report says so."""
    history = History(tmp_path / "history.sqlite")
    for i, value in enumerate([0.050, 0.054] * 5 + [0.090]):
        started = f"20261202T{i:02d}0000Z"
        history.finish(Entry(f"/check/{i}", "CHECK-1", "run_to_run", started, started, "PASS",
                             {"sigma_heading_deg": value}, "sim", "SG", "h"))
    station = tmp_path / "station.toml"
    station.write_text(STATION.read_text() + '\n[control_chart]\ncheck_standards = ["CHECK-1"]\nmethod = "shewhart"\n')
    outcome = campaign(tmp_path / "history.sqlite", "unit", station)
    assert "check standard OUT OF CONTROL: CHECK-1 on sim, sigma_heading_deg (shewhart)" in outcome.warning
    section = json.loads((outcome.directory / "results.json").read_text())["control_chart"]
    assert section["alarm"] is True and section["charts"] == [] and section["check_standard"] is False
    [standard] = section["check_standards"]
    assert standard["unit"] == "CHECK-1" and [c["figure"] for c in standard["charts"]] == ["sigma_heading_deg"]
    assert standard["charts"][0]["points"][-1]["out"] and standard["charts"][0]["method"] == "shewhart"
    html = render_report(outcome.directory)[0].read_text()
    part = html[html.index("Control charts: this unit and the station"):]
    assert "a check standard of station sim is out of control" in part and "CHECK-1" in part
    assert part.count("<svg") == 1  # CHECK-1's chart, the one out of control
