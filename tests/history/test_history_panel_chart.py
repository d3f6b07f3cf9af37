"""The GUI's history panel: the selected campaign's unit charted on its station (pyqtgraph), the alarm named
above the table and on the chart, the chart exported as PNG and SVG."""

from __future__ import annotations

import pytest

from bench.history import Entry, History

pytest.importorskip("pytestqt")

BASELINE = [0.050, 0.054] * 5


def _fill(history: History, unit: str, station: str, values: list[float]) -> None:
    for i, value in enumerate(values):
        started = f"20261201T{i:02d}00{len(station):02d}Z"
        history.finish(Entry(f"/{station}/{unit}/{i}", unit, "run_to_run", started, started, "PASS",
                             {"sigma_heading_deg": value}, station, "SG", "h"))


@pytest.fixture
def panel(qtbot, tmp_path):
    from bench.gui.history_panel import HistoryPanel

    database = tmp_path / "history.sqlite"
    history = History(database, queue_dir=tmp_path / "q")
    _fill(history, "CHECK-1", "sim", BASELINE + [0.055, 0.075])  # out of control at its latest campaign
    _fill(history, "CHECK-1", "kpa5", BASELINE + [0.053])  # the same unit in control on another station
    widget = HistoryPanel(database)
    qtbot.addWidget(widget)
    widget.show()
    return widget


def _select(panel, station: str, index: int) -> None:
    row = next(r for r, e in enumerate(panel.entries) if e.record_path == f"/{station}/CHECK-1/{index}")
    panel.table.selectRow(row)


def test_the_alarm_is_above_the_table_and_the_selected_units_chart_shows_it(panel):
    assert panel.alarms.isVisibleTo(panel)
    assert panel.alarms.text().startswith("OUT OF CONTROL: CHECK-1 on sim, sigma_heading_deg")
    assert "kpa5" not in panel.alarms.text()
    _select(panel, "sim", 3)
    view = panel.chart_view
    assert view.figure_box.currentText() == "sigma_heading_deg" and len(view.chart.points) == 12
    assert view.alarm.text().startswith("OUT OF CONTROL") and "b00020" in view.alarm.styleSheet()
    curves = view.plot.getPlotItem().listDataItems()
    names = [c.name() for c in curves]
    assert {"sigma_heading_deg", "EWMA", "limits", "out of control"} <= set(names)
    out = curves[names.index("out of control")].getData()
    assert list(out[0]) == [12]  # the latest campaign, circled
    _select(panel, "kpa5", 0)
    assert view.alarm.text().startswith("in control") and view.alarm.styleSheet() == ""
    assert "out of control" not in [c.name() for c in view.plot.getPlotItem().listDataItems()]


def test_the_method_can_be_switched_and_the_chart_exported(panel, tmp_path):
    _select(panel, "sim", 0)
    view = panel.chart_view
    view.method_box.setCurrentText("shewhart")
    assert view.chart.method == "shewhart" and "EWMA" not in [c.name() for c in view.plot.getPlotItem().listDataItems()]
    for name, magic in (("chart.png", b"\x89PNG"), ("chart.svg", b"<svg")):
        view.save_path = lambda name=name: str(tmp_path / name)
        written = view.export()
        assert written == tmp_path / name and magic in written.read_bytes()[:2000]
    view.save_path = lambda: ""  # the operator cancels the dialog
    assert view.export() is None


def test_the_windows_station_check_standards_head_the_alarms(qtbot, tmp_path):
    import dataclasses

    from bench.gui.history_panel import HistoryPanel
    from bench.station import DEFAULT_STATION, load_station
    from bench.station.model import ControlChartConfig

    database = tmp_path / "history.sqlite"
    history = History(database, queue_dir=tmp_path / "q")
    _fill(history, "CHECK-1", "sim", BASELINE + [0.055, 0.075])
    _fill(history, "OTHER-2", "sim", BASELINE + [0.090])
    station = dataclasses.replace(load_station(DEFAULT_STATION), control_chart=ControlChartConfig(("CHECK-1",)))
    widget = HistoryPanel(database, station)
    qtbot.addWidget(widget)
    lines = widget.alarms.text().splitlines()
    assert lines[0].startswith("CHECK STANDARD of station sim: OUT OF CONTROL: CHECK-1 on sim")
    assert len(lines) == 2 and lines[1].startswith("OUT OF CONTROL: OTHER-2 on sim")  # not CHECK-1 twice
