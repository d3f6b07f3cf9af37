"""Issue 28's readouts and history as the operator reads them: "–" where the unit has no valid value, the table's
outer angle the same in [0, 360) on every tab, the stretches that are no measurement shaded, the history's
selection kept across a refresh (by record, not row) with Resume following it, charts named with their unit; the
report renderer's font warnings in the record's report.log, not the operator's log."""

import dataclasses
import logging
import math

import numpy as np
from PyQt6.QtWidgets import QApplication

from bench.gui.campaign import RENDERER_LOGGERS, report_log
from bench.gui.control_chart_view import figure_label
from bench.gui.log_pane import QtLogHandler
from bench.history import Entry, History
from bench.sgunit.messages import Stage
from gui_helpers import SERIAL


def attitude(t: float, stage: Stage, heading: float = 0.0, moving: float = 0.0, error: float = 0.01) -> list[float]:
    return [t, heading, 0.5, -0.25, int(stage), 0, error, moving]


def test_the_heading_reads_a_dash_until_the_unit_has_one(make_window):
    window = make_window(connect=False)
    live = window.live
    window.feed.extend(np.array([attitude(1.0, Stage.COARSE_ALIGNMENT, heading=0.0)]), np.empty((0, 7)))
    live.tick()
    assert live.readouts["heading"].text() == "–"                  # not "0.000" during coarse alignment
    assert live.readouts["pitch"].text() == "+0.500" and live.readouts["stage"].text() == "coarse alignment"
    window.feed.extend(np.array([attitude(2.0, Stage.STANDBY)]), np.empty((0, 7)))
    live.tick()
    assert [live.readouts[k].text() for k in ("heading", "pitch", "roll")] == ["–", "–", "–"]
    window.feed.extend(np.array([attitude(3.0, Stage.FINE_ALIGNMENT, heading=359.9996)]), np.empty((0, 7)))
    live.tick()
    assert live.readouts["heading"].text() == "0.000"               # in [0, 360) as rounded, never "360.000"


def test_the_real_unit_in_coarse_alignment_shows_no_heading(make_window, qtbot):
    window = make_window()                                       # the idle simulated station at 1x, just powered up
    live = window.live
    qtbot.waitUntil(lambda: live.readouts["stage"].text() == "coarse alignment", timeout=30_000)
    assert window.feed.latest.stage == Stage.COARSE_ALIGNMENT and live.readouts["heading"].text() == "–"
    assert live.readouts["pitch"].text() != "–"


def test_the_outer_angle_reads_the_same_on_both_tabs(make_window, qtbot):
    window = make_window()
    real = window.current_station()
    for degrees in (359.99995, 359.9996, 0.0, 0.00004, 180.25, 359.5):
        axes = {name: dataclasses.replace(axis, angle=math.radians(degrees) if name == "outer" else axis.angle)
                for name, axis in real.reading.axes.items()}
        view = dataclasses.replace(real, reading=dataclasses.replace(real.reading, axes=axes))
        window.live.station = window.station.source = lambda view=view: view
        window.live._show_table()
        window.station.refresh()
        live, station = window.live.readouts["table-outer"].text(), window.station.axis_labels["outer"]["angle"].text()
        assert live == station, degrees
        assert 0.0 <= float(live) < 360.0, degrees             # never "360.000"
    assert live == "359.500"


def test_alignment_and_motion_are_shaded_on_the_heading_error_plot(make_window):
    window = make_window(connect=False)
    live = window.live
    rows = ([attitude(t, Stage.FINE_ALIGNMENT, error=0.8) for t in np.arange(0.0, 10.0, 0.5)]
            + [attitude(t, Stage.OPERATIONAL) for t in np.arange(10.0, 20.0, 0.5)]
            + [attitude(t, Stage.OPERATIONAL, moving=1.0, error=0.6) for t in np.arange(20.0, 25.0, 0.5)]
            + [attitude(t, Stage.OPERATIONAL) for t in np.arange(25.0, 30.0, 0.5)])
    window.feed.extend(np.array(rows[:30]), np.empty((0, 7)))  # in two ticks: a stretch goes on across them
    live.tick()
    window.feed.extend(np.array(rows[30:]), np.empty((0, 7)))
    live.tick()
    assert [(kind, start, end) for kind, start, end, _ in live.phases] == [("alignment", 0.0, 9.5),
                                                                           ("motion", 20.0, 24.5)]
    regions = [p[3].getRegion() for p in live.phases]
    assert regions == [(0.0, 9.5), (20.0, 24.5)]
    assert all(p[3] in live.error_plot.getPlotItem().items for p in live.phases)
    live.clear()
    assert live.phases == [] and not [i for i in live.error_plot.getPlotItem().items if hasattr(i, "getRegion")]


def _entry(tmp_path, name: str, started: str, verdict: str) -> Entry:
    return Entry(str(tmp_path / name), SERIAL, "run_to_run", started, started, verdict,
                 {"sigma_heading_deg": 0.05} if verdict != "UNFINISHED" else {}, station="sim")


def test_the_history_keeps_the_selection_across_a_refresh_and_resume_follows_it(make_window, tmp_path):
    window = make_window(connect=False)
    history = window.history
    store = History(window.settings.history)
    store.add(_entry(tmp_path, "a", "20261215T100000Z", "UNFINISHED"))
    store.add(_entry(tmp_path, "b", "20261215T110000Z", "PASS"))
    history.refresh()
    assert [e.record_path for e in history.entries] == [str(tmp_path / "b"), str(tmp_path / "a")]
    history.table.selectRow(1)
    assert history.selected().record_path == str(tmp_path / "a") and history.resume_button.isEnabled()
    store.add(_entry(tmp_path, "c", "20261215T120000Z", "FAIL"))   # a campaign ends: its row comes in on top
    history.refresh()
    assert history.selected().record_path == str(tmp_path / "a")   # the same record, now on row 2
    assert history.table.selectionModel().selectedRows()[0].row() == 2
    assert history.resume_button.isEnabled()
    history.table.selectRow(0)                                     # a finished one: Resume follows
    history.refresh()
    assert history.selected().record_path == str(tmp_path / "c") and not history.resume_button.isEnabled()


def test_the_control_chart_names_its_figure_and_unit_and_counts_campaigns_in_whole_numbers(make_window, tmp_path):
    assert figure_label("max_abs_heading_error_deg") == "static max (°)"
    assert figure_label("max_abs_gyro_bias_dph") == "gyro bias (°/h)"
    window = make_window(connect=False)
    store = History(window.settings.history)
    for i in range(5):
        store.add(Entry(str(tmp_path / f"r{i}"), SERIAL, "run_to_run", f"2026121{i}T100000Z", f"2026121{i}T110000Z",
                        "PASS", {"max_abs_heading_error_deg": 0.30 + 0.01 * i}, station="sim"))
    history = window.history
    history.refresh()
    history.table.selectRow(0)
    QApplication.processEvents()
    chart = history.chart_view
    chart.figure_box.setCurrentText("max_abs_heading_error_deg")
    QApplication.processEvents()
    left, bottom = chart.plot.getAxis("left"), chart.plot.getAxis("bottom")
    assert left.labelText == "static max (°)" and "x0.001" not in left.labelString()
    title = chart.plot.getPlotItem().titleLabel.text                 # the key above the plot, not on the points
    assert chart.plot.getPlotItem().legend is None and "EWMA" in title and "campaign" in title
    ticks = [v for _, values in bottom.tickValues(1.0, 5.0, 400) for v in values]
    assert ticks and all(float(v).is_integer() for v in ticks)
    assert all("." not in text for text in bottom.tickStrings(ticks, 1.0, 1.0))


def test_the_renderers_font_warnings_go_to_the_records_log_not_the_operators(make_window, tmp_path):
    window = make_window(connect=False)
    handler = QtLogHandler(window.log, quiet=RENDERER_LOGGERS)    # as bench gui installs it
    logging.getLogger().addHandler(handler)
    try:
        with report_log(tmp_path) as path:
            logging.getLogger("weasyprint").warning("Anchor defined twice: 'DejaVuSans-3'")
            logging.getLogger("fontTools.subset").warning("glyph names dropped")
            logging.getLogger("bench.reports").warning("a warning the operator must read")
        logging.getLogger("weasyprint").warning("after the render: in no record")
        QApplication.processEvents()
    finally:
        logging.getLogger().removeHandler(handler)
    pane = window.log.toPlainText()
    assert "Anchor" not in pane and "glyph" not in pane and "a warning the operator must read" in pane
    kept = path.read_text()
    assert "Anchor defined twice: 'DejaVuSans-3'" in kept and "glyph names dropped" in kept
    assert "after the render" not in kept and "operator must read" not in kept
