"""The control-chart section read back from results.json: the charts as written, bad input named by key."""

from __future__ import annotations

import math

import pytest

from bench.checked_toml import ConfigError, Table
from bench.history.control_chart import EWMA, chart, from_json, to_json
from bench.reports.sections.control_chart import SECTION

VALUES = [0.050, 0.054] * 5 + [0.060, 0.070]


def _series():
    return [(f"20261201T{i:02d}0000Z", f"/r/{i}", v) for i, v in enumerate(VALUES)]


def _section(charts):
    return {"station": "sim", "unit": "CHECK-1", "method": EWMA, "baseline": 10, "alarm": True,
            "charts": [to_json(c) for c in charts]}


def test_a_chart_survives_results_json_and_is_drawn():
    drawn = chart(_series(), method=EWMA, station="sim", unit="CHECK-1", figure="sigma_heading_deg")
    assert drawn.points[-1].out
    back = from_json(to_json(drawn), station="sim", unit="CHECK-1")
    assert back == drawn
    loaded = SECTION.load(Table(_section([drawn]), "results.json", "control_chart"))
    figures = SECTION.figures(loaded)
    assert list(figures) == ["chart0"] and figures["chart0"].startswith("<svg")


def test_limits_not_yet_established_are_null_not_nan():
    young = chart(_series()[:3], figure="f")
    data = to_json(young)
    assert data["center"] is None and all(p["lower"] is None for p in data["points"])
    assert math.isnan(from_json(data, station="", unit="").center)


def test_bad_input_names_the_file_and_key():
    good = _section([chart(_series(), method=EWMA, figure="f")])
    bad = {**good, "charts": [{**good["charts"][0], "points": [*good["charts"][0]["points"][:-1], {"value": "x"}]}]}
    with pytest.raises(ConfigError, match=r"results\.json: control_chart\.charts\[0\]\.points\[11\]"):
        SECTION.load(Table(bad, "results.json", "control_chart"))
    with pytest.raises(ConfigError, match=r"control_chart\.charts"):
        SECTION.load(Table({**good, "charts": []}, "results.json", "control_chart"))
