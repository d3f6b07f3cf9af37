"""Issue 16's GUI items as an operator meets them: readouts that fit, a time axis people read, table angles,
traces kept, the connected state, a CAN interface that cannot open, history times, the report by the verdict,
confirmations recorded, no orphan record, resuming an unfinished record from the window."""

import json
import math

import numpy as np
import pytest
from PyQt6.QtCore import Qt
from PyQt6.QtWidgets import QApplication

from bench.gui import live_panel
from bench.gui.live_panel import LONGEST_STAGE, clock_text
from bench.history import Entry, History
from bench.station import REPO_ROOT
from gui_helpers import CAMPAIGN_S, SERIAL, fill, screenshot, states

LAB_STATION = REPO_ROOT / "fixtures" / "stations" / "socketcan-lab.toml"


def click(qtbot, button) -> None:
    assert button.isEnabled(), button.text()
    qtbot.mouseClick(button, Qt.MouseButton.LeftButton)


def clipped(label) -> bool:
    """A label's text wider than the room it has (what the operator saw as "oarse alignmen")."""
    return label.fontMetrics().horizontalAdvance(label.text()) > label.contentsRect().width()


def test_every_readout_fits_its_widget_at_the_default_size(make_window, artifacts):
    window = make_window()
    live = window.live
    widest = {"heading": "359.999", "pitch": "-89.999", "roll": "-179.999", "stage": LONGEST_STAGE,
              "table-outer": "-359.999", "table-middle": "-90.000", "table-inner": "-359.999"}
    for key, text in widest.items():
        live.readouts[key].setText(text)
    QApplication.processEvents()
    assert [key for key, label in live.readouts.items() if clipped(label)] == []
    # the x, y, z key is in the title above each raw plot, in the traces' colours: nothing sits on the traces
    for plot in (live.gyro_plot, live.accel_plot):
        item = plot.getPlotItem()
        assert item.legend is None
        title = item.titleLabel
        assert all(f"color:{colour}'>━ {name}" in title.text for name, colour in zip("xyz", live_panel.AXIS_COLOURS))
        box = title.mapRectToScene(title.boundingRect())
        view = item.vb.mapRectToScene(item.vb.boundingRect())
        assert box.bottom() <= view.top() + 1, (box, view)
        assert item.getAxis("left").labelText and item.getAxis("left").autoSIPrefixScale == 1.0
    window.tabs.setCurrentWidget(live)
    screenshot(window, artifacts, "10-widest-readouts")


def test_the_time_axis_reads_as_a_clock_with_no_si_prefix(make_window, qtbot):
    assert [clock_text(t) for t in (9.4, 75.0, 599.6, 3600.0, 9533.9)] == ["0:09", "1:15", "10:00", "1:00:00",
                                                                             "2:38:54"]
    assert clock_text(62.25, spacing=0.5) == "1:02.3"
    window = make_window()
    live = window.live
    t = np.linspace(9500.0, 9600.0, 200)
    window.feed.extend(np.empty((0, 8)), np.column_stack([t] + [np.zeros_like(t)] * 6))
    live.tick()
    live.gyro_plot.getPlotItem().vb.autoRange()
    QApplication.processEvents()
    axis = live.gyro_plot.getAxis("bottom")
    assert axis.autoSIPrefixScale == 1.0 and "ks" not in axis.labelString()
    ticks = [text for level in axis.tickValues(9500.0, 9600.0, axis.width()) for text in
             axis.tickStrings(level[1], 1.0, level[0])]
    assert ticks and all(text.startswith("2:3") or text.startswith("2:4") for text in ticks)


def test_the_traces_stay_until_the_operator_clears_them_and_the_table_angles_show(make_window, qtbot):
    window = make_window(connect=True)
    live = window.live
    qtbot.waitUntil(lambda: live.raw.count > 50 and live.readouts["table-middle"].text() != "–", timeout=30_000)
    assert float(live.readouts["table-middle"].text()) == pytest.approx(0.0, abs=0.01)
    window.connection.close()                                    # as before a campaign, or after one
    qtbot.waitUntil(lambda: not window.connection.is_open, timeout=10_000)
    window.connect_station()
    qtbot.waitUntil(lambda: window.connection.is_open, timeout=30_000)
    assert live.raw.count > 50                                   # not wiped when the station reopened
    click(qtbot, live.clear_button)
    assert live.raw.count == 0 and live.errors.count == 0


def test_the_raw_plots_say_when_no_raw_data_comes(make_window, qtbot, monkeypatch):
    monkeypatch.setattr(live_panel, "RAW_QUIET_S", 0.2)
    window = make_window(connect=False)                          # no idle station streaming raw data
    t = np.linspace(9500.0, 9600.0, 200)
    window.feed.extend(np.empty((0, 8)), np.column_stack([t] + [np.zeros_like(t)] * 6))   # old idle traces
    live = window.live
    row = np.array([[1.0, 10.0, 0.0, 0.0, 3, 0, 0.01, 0]])
    qtbot.waitUntil(lambda: (window.feed.extend(row, np.empty((0, 7))), live.raw_note != "")[1], timeout=5000)
    QApplication.processEvents()
    assert "none now" in live.no_raw.text() and "does not ask" in live.no_raw.text() and live.no_raw.isVisible()
    assert not live.gyro_plot.isVisible() and not live.accel_plot.isVisible()   # no idle traces on another time
    assert live.raw.count == 0


def test_the_window_shows_whether_it_is_connected(make_window, qtbot):
    window = make_window(connect=False)                          # bench gui --no-connect
    station, panel = window.station, window.procedure
    link = window.statusBar().findChild(type(station.link), "link-state")
    assert link is station.link and "not connected" in link.text()
    assert station.connect_button.isEnabled() and not station.disconnect_button.isEnabled()
    # a clear state, not a small grey line: the banner says it, and Start waits for the station
    assert panel.state.property("kind") == "blocked" and panel.state.text().startswith("not connected")
    fill(window, runs=2, average_s=5)
    assert not panel.start_button.isEnabled() and not panel.request_start()
    assert "press Connect" in panel.message.text() and not window.controller.running
    click(qtbot, station.connect_button)
    qtbot.waitUntil(lambda: link.text().startswith("● connected") and panel.start_button.isEnabled(), timeout=30_000)
    assert SERIAL in link.text() and panel.state.property("kind") == "idle"
    assert not station.connect_button.isEnabled() and station.disconnect_button.isEnabled()
    click(qtbot, station.disconnect_button)
    qtbot.waitUntil(lambda: "not connected" in link.text() and not panel.start_button.isEnabled(), timeout=10_000)
    assert panel.state.text().startswith("not connected")


def test_a_can_interface_that_cannot_open_is_named_and_start_is_disabled(make_window, qtbot, artifacts):
    window = make_window(station=LAB_STATION, connect=True)
    panel = window.procedure
    qtbot.waitUntil(lambda: panel.unavailable is not None, timeout=30_000)
    text = panel.unavailable
    assert "cannot open CAN interface 'socketcan' channel 'can0'" in text and "socketcan-lab.toml" in text
    assert any(cause in text for cause in ("no SocketCAN in this kernel", "no such CAN interface",
                                           "the interface is down", "not permitted"))
    assert "Errno" in text and text.count("[Errno") == 1
    assert not panel.start_button.isEnabled() and panel.state.text().startswith("station not available")
    assert window.station.link.text().startswith("✖ not connected: cannot open CAN")
    assert window.station.link_here.text() == f"✖ not connected: {text}"
    assert text in window.log.toPlainText()
    fill(window, runs=2, average_s=5)
    assert not panel.request_start() and "not available" in panel.message.text()
    QApplication.processEvents()
    assert panel.message.height() >= panel.message.heightForWidth(panel.message.width())   # all its lines show
    screenshot(window, artifacts, "11-can-unavailable")


def test_history_shows_local_readable_times_and_columns_that_fit(make_window, tmp_path):
    window = make_window()
    History(window.settings.history).add(Entry(str(tmp_path / "rec"), SERIAL, "acceptance", "20261215T152117Z",
                                               "20261215T153000Z", "PASS", {"max_abs_heading_error_deg": 0.30123,
                                                                            "sigma_heading_deg": 0.04812,
                                                                            "spread_heading_deg": 0.1512}))
    history = window.history
    history.refresh()
    window.tabs.setCurrentWidget(history)
    QApplication.processEvents()
    started = history.table.item(0, 0).text()
    assert started[:4] == "2026" and "T" not in started and "Z" not in started and len(started) == 19
    figures = history.table.item(0, 4).text()
    assert figures == "static max 0.301°  σ 0.0481°  spread 0.151°"
    metrics = history.table.fontMetrics()
    for column in range(history.table.columnCount() - 1):
        text = history.table.item(0, column).text()
        assert metrics.horizontalAdvance(text) < history.table.columnWidth(column), column


def test_a_refused_confirmation_starts_nothing_and_is_recorded(make_window, qtbot):
    window = make_window()
    questions = []
    window.station.confirm = lambda text: questions.append(text) or False
    fill(window, runs=2, average_s=5)
    click(qtbot, window.procedure.start_button)
    assert len(questions) == 1 and "mounted" in questions[0] and "table clear" in questions[0]
    assert "did not confirm" in window.procedure.message.text() and not window.controller.running
    assert [e["answer"] for e in window.journal.entries()] == ["no"]
    assert not window.settings.records.exists() or not list(window.settings.records.iterdir())


def test_a_wrong_serial_leaves_no_record_behind(make_window, qtbot):
    window = make_window(connect=False)              # the child's own check (the window's needs the identity)
    with qtbot.waitSignal(window.controller.failed, timeout=CAMPAIGN_S):
        assert window.start_campaign("run_to_run", ["runs=2", "average_s=5"], "SG-0042")
    assert list(window.settings.records.iterdir()) == []        # not even the serial and CAN logs
    assert window.held is None                                   # refused before the drives were the campaign's


def test_an_unfinished_record_is_resumed_from_the_window_and_confirmations_are_in_it(make_window, qtbot,
                                                                                        artifacts):
    window = make_window()
    panel = window.procedure
    fill(window, runs=3, average_s=5)
    click(qtbot, panel.start_button)
    qtbot.waitUntil(lambda: panel.steps.count() >= 2 and panel.stop_button.isEnabled(), timeout=CAMPAIGN_S)
    with qtbot.waitSignal(window.controller.finished, timeout=CAMPAIGN_S) as finished:
        click(qtbot, panel.stop_button)
    directory = finished.args[0].directory
    assert finished.args[0].results is None
    qtbot.waitUntil(lambda: panel.verdict == "UNFINISHED", timeout=5000)
    QApplication.processEvents()
    banner = panel.banner                                   # the verdict is one whole line, never squeezed
    assert not clipped(banner) and banner.height() >= banner.fontMetrics().height() + 16
    assert panel.rule_area.height() >= 4 * panel.rule.fontMetrics().lineSpacing()   # room for the rule, scrolling
    assert panel.rule.text().startswith("No verdict")
    assert panel.record_path.text() == f"record: {directory}" and panel.record_path.isReadOnly()
    history = window.history
    qtbot.waitUntil(lambda: not window.controller.running, timeout=10_000)
    history.refresh()
    history.table.selectRow(0)
    assert history.resume_button.isEnabled()
    window.tabs.setCurrentWidget(history)
    screenshot(window, artifacts, "12-unfinished-to-resume")
    with qtbot.waitSignal(window.controller.finished, timeout=CAMPAIGN_S) as finished:
        click(qtbot, history.resume_button)
    outcome = finished.args[0]
    assert outcome.directory == directory and outcome.results is not None    # finished in the same record
    results = json.loads((directory / "results.json").read_text())
    assert len(results["run_to_run"]["headings_deg"]) == 3
    assert states(directory).count("running") == 2
    events = [json.loads(line) for line in (directory / "events.jsonl").read_text().splitlines()]
    confirmed = [e["text"] for e in events if e["type"] == "LogLine" and e["text"].startswith("operator confirmed")]
    assert len(confirmed) == 2 and all("mounted" in text and "table clear" in text for text in confirmed)
    assert [e.verdict for e in window.history.entries] == [results["verdict"]]
    assert math.isfinite(results["run_to_run"]["sigma_heading_deg"])


def test_a_campaign_whose_bus_cannot_open_names_it_and_disables_start(make_window, qtbot):
    window = make_window(station=LAB_STATION, connect=False)     # not connected: the campaign finds out
    panel = window.procedure
    fill(window, runs=2, average_s=5)
    assert not panel.start_button.isEnabled()                     # Start needs a connection now; the child's own
    with qtbot.waitSignal(window.controller.failed, timeout=CAMPAIGN_S) as failed:   # check stays for a resume
        assert window.start_campaign("run_to_run", ["runs=2", "average_s=5"], SERIAL)
    assert failed.args[0].startswith("cannot open CAN interface 'socketcan' channel 'can0'")
    assert not panel.start_button.isEnabled() and panel.unavailable == failed.args[0]
    assert window.held is None                                    # nothing moved: nothing to hold
    assert not window.settings.records.exists() or list(window.settings.records.iterdir()) == []
