"""Control charts of a check-standard unit: limits from its baseline, the alarm at the campaign that leaves them."""

import math
import subprocess
import sys
from pathlib import Path

import pytest

from bench.history import Entry, History
from bench.history.chart_plot import plot
from bench.history.control_chart import D2, EWMA, SHEWHART, chart, station_alarms, station_chart
from bench.station.model import ControlChartConfig

ROOT = Path(__file__).parents[2]
# a check standard's sigma_heading over 10 baseline campaigns: mean 0.05, mean moving range 0.004
BASELINE = [0.050, 0.054, 0.050, 0.054, 0.050, 0.054, 0.050, 0.054, 0.050, 0.054]


def series(values):
    return [(f"202612{1 + i // 24:02d}T{i % 24:02d}0000Z", f"r/{i}", v) for i, v in enumerate(values)]


def test_shewhart_limits_come_from_the_baseline_and_the_alarm_is_at_the_first_campaign_outside():
    center, sigma = 0.052, 0.004 / D2  # limits 0.052 +- 0.010638
    drifting = BASELINE + [0.055, 0.058, 0.060, 0.0625, 0.0628, 0.0640]
    drawn = chart(series(drifting), method=SHEWHART, baseline=10)
    assert math.isclose(drawn.center, center) and math.isclose(drawn.sigma, sigma)
    assert math.isclose(drawn.points[0].upper, center + 3 * sigma)
    assert [i for i, p in enumerate(drawn.points) if p.out] == [14, 15]  # 0.0628 > 0.062638; 0.0625 is not
    assert drawn.first_alarm.record_path == "r/14" and "outside" in drawn.first_alarm.reason
    assert drawn.summary().startswith("OUT OF CONTROL")


def test_a_jump_within_the_limits_is_caught_by_the_moving_range():
    drawn = chart(series(BASELINE + [0.0425, 0.0615]), method=SHEWHART, baseline=10)  # range 0.019 > 3.267 * 0.004
    assert [i for i, p in enumerate(drawn.points) if p.out] == [11] and "moving range" in drawn.points[11].reason


def test_ewma_sees_a_small_sustained_shift_that_the_individuals_chart_does_not():
    shifted = BASELINE + [0.058] * 8  # +1.7 sigma: inside the individuals limits
    assert chart(series(shifted), method=SHEWHART, baseline=10).alarms == []
    drawn = chart(series(shifted), method=EWMA, baseline=10, lam=0.2, width=3.0)
    z, first = drawn.center, None
    for i, value in enumerate(shifted, 1):  # the EWMA and its limits, step by step
        z = 0.2 * value + 0.8 * z
        half = 3 * drawn.sigma * math.sqrt(0.2 / 1.8 * (1 - 0.8 ** (2 * i)))
        assert math.isclose(drawn.points[i - 1].statistic, z)
        if first is None and abs(z - drawn.center) > half:
            first = i - 1
    assert first is not None and drawn.first_alarm is drawn.points[first] and 10 < first < 18


def test_no_limits_and_no_alarm_until_the_baseline_is_complete():
    drawn = chart(series(BASELINE[:5] + [1.0]), baseline=10)
    assert not drawn.established and drawn.alarms == [] and "not yet established" in drawn.summary()


def test_charts_from_the_history_per_station_as_png_svg_and_on_the_cli(database, tmp_path):
    history = History(database, queue_dir=tmp_path / "q")
    values = BASELINE + [0.055, 0.0628]
    for station, offset in (("sim", 0.0), ("kpa5", 0.5)):  # another station's campaigns are another chart
        for started, record, value in series(values):
            history.finish(Entry(f"{station}/{record}", "CHECK-1", "run_to_run", started, started, "PASS",
                                 {"sigma_heading_deg": value + offset}, station, "SG", "h"))
    history.finish(Entry("sim/other", "OTHER-7", "run_to_run", "20261201T000001Z", "", "PASS",
                         {"sigma_heading_deg": 9.0}, "sim", "SG", "h"))
    drawn = station_chart(history, station="sim", unit="CHECK-1", figure="sigma_heading_deg")
    assert len(drawn.points) == 12 and math.isclose(drawn.center, 0.052) and drawn.points[-1].out
    alarms = station_alarms(history, station="sim", config=ControlChartConfig(("CHECK-1",), SHEWHART))
    assert [(c.unit, c.figure) for c in alarms] == [("CHECK-1", "sigma_heading_deg")]
    for name in ("chart.png", "chart.svg"):
        plot(drawn, tmp_path / name)
    assert (tmp_path / "chart.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "chart.svg").read_bytes()[:2000]
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "history", "--history", database, "--chart",
                           "sigma_heading_deg", "--unit", "CHECK-1", "--station", "sim", "--plot",
                           str(tmp_path / "cli.svg")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 1, done.stderr  # the latest campaign is out of control
    assert done.stdout.splitlines()[-1].startswith("OUT OF CONTROL: CHECK-1 on sim")
    assert (tmp_path / "cli.svg").is_file()
    assert " 12  " in done.stdout and "OUT" in done.stdout.splitlines()[11]


def test_plot_refuses_other_formats(tmp_path):
    with pytest.raises(ValueError, match=r"\.png or \.svg"):
        plot(chart(series(BASELINE)), tmp_path / "chart.pdf")
