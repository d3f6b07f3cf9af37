"""Campaigns from the GUI with the real engine on the simulated station (in the campaign's child process):
verdict, pause, stop, abort, the child dying, the window closed during a campaign."""

import json
import logging

from PyQt6.QtCore import Qt

from bench.engine.events import State
from bench.gui.campaign import RENDERER_LOGGERS
from bench.gui.log_pane import QtLogHandler
from bench.history import History
from bench.turntable.cia402 import PowerState
from bench.turntable.table import STOPPED_RATE
from gui_helpers import CAMPAIGN_S, SERIAL, engine_state, fill, screenshot, states


def click(qtbot, button) -> None:
    assert button.isEnabled(), button.text()
    qtbot.mouseClick(button, Qt.MouseButton.LeftButton)


def test_a_short_campaign_runs_to_the_end_and_shows_the_verdict_of_results_json(make_window, qtbot, artifacts):
    window = make_window()
    panel = window.procedure
    fill(window, runs=2, average_s=5)
    screenshot(window, artifacts, "1-ready")
    with qtbot.waitSignal(window.controller.finished, timeout=CAMPAIGN_S) as finished:
        click(qtbot, panel.start_button)
    outcome = finished.args[0]
    qtbot.waitUntil(lambda: panel.verdict is not None, timeout=5000)
    results = json.loads((outcome.directory / "results.json").read_text())
    assert panel.verdict == results["verdict"] == results["run_to_run"]["verdict"]
    assert panel.banner.text().startswith(results["verdict"])
    assert "Decision rule" in panel.rule.text() and panel.record_path.text() == f"record: {outcome.directory}"
    assert not panel.report_button.isEnabled()              # no report rendered in these tests (yet)
    lamps = [panel.measurements.item(i).text() for i in range(panel.measurements.count())]
    section = results["run_to_run"]
    assert len(lamps) == 2
    assert lamps[0].startswith("PASS" if section["sigma_heading_deg"] <= section["limit_sigma_deg"] else "FAIL")
    assert f"{section['sigma_heading_deg']:.4g}" in lamps[0]
    steps = [panel.steps.item(i).text() for i in range(panel.steps.count())]
    assert steps == ["✔ position the table", "✔ run 1", "✔ run 2", "✔ statistics"]  # the plan, step by step
    assert panel.progress.value() == panel.progress.maximum() == 4
    assert panel.state.text() == "finished"
    assert results["unit_serial"] == SERIAL and outcome.directory.parent == window.settings.records
    history = window.history
    assert [(e.record_path, e.verdict) for e in history.entries] == [(str(outcome.directory), results["verdict"])]
    assert window.feed.messages > 0 and window.live.readouts["stage"].text() == "operational"
    assert not panel.abort_button.isEnabled() and panel.state.property("kind") == "finished"
    assert not panel.remaining.isVisible()                  # no "about 0 s left" after the end
    qtbot.waitUntil(lambda: window.connection.is_open and panel.start_button.isEnabled(),
                    timeout=30_000)   # the station reopened by the window
    assert panel.start_button.isEnabled() and panel.state.text() == "finished"
    screenshot(window, artifacts, "2-finished")
    window.tabs.setCurrentWidget(window.history)
    screenshot(window, artifacts, "3-history")

    # open the record's report from the history: there is none yet, so regenerate it
    opened = []
    history.opener = opened.append
    history.table.selectRow(0)
    history.open_report()
    assert not opened and "Regenerate" in window.log.toPlainText()
    handler = QtLogHandler(window.log, quiet=RENDERER_LOGGERS)     # Python logging into the pane, as bench gui
    logging.getLogger().addHandler(handler)
    try:
        with qtbot.waitSignal(history.report_ready, timeout=60_000) as ready:
            click(qtbot, history.regenerate_button)
    finally:
        logging.getLogger().removeHandler(handler)
    assert ready.args[0] == str(outcome.directory / "report.pdf")
    assert "weasyprint" not in window.log.toPlainText() and "Anchor defined" not in window.log.toPlainText()
    assert (outcome.directory / "report.pdf").stat().st_size > 0
    history.open_report()
    assert opened == [outcome.directory / "report.pdf"]
    panel.opener = opened.append                            # and by the verdict, now that it exists (16.6)
    qtbot.waitUntil(panel.report_button.isEnabled, timeout=5000)
    click(qtbot, panel.report_button)
    assert opened[-1] == outcome.directory / "report.pdf"


def test_pause_holds_at_a_step_boundary_and_resume_goes_on_to_the_end(make_window, qtbot, artifacts):
    window = make_window()
    panel = window.procedure
    fill(window, runs=4, average_s=5)
    click(qtbot, panel.start_button)
    # once a step has begun: a pause asked for before the first step holds before it, with no step to show
    qtbot.waitUntil(lambda: engine_state(window) is State.RUNNING and panel.pause_button.isEnabled()
                    and panel.steps.count() >= 1, timeout=CAMPAIGN_S)
    click(qtbot, panel.pause_button)
    qtbot.waitUntil(lambda: engine_state(window) is State.PAUSED, timeout=CAMPAIGN_S)
    qtbot.waitUntil(lambda: panel.state.text() == "paused", timeout=5000)
    assert panel.resume_button.isEnabled() and not panel.pause_button.isEnabled()
    assert panel.state.property("kind") == "paused" and not panel.remaining.isVisible()   # no time left shown
    assert panel.operator.isReadOnly() and panel.serial.isReadOnly()    # what cannot change during a campaign
    assert all(f.isReadOnly() if hasattr(f, "isReadOnly") else not f.isEnabled() for f in panel.form.fields.values())
    assert panel.stop_button.isEnabled() and panel.abort_button.isEnabled()
    steps = [panel.steps.item(i).text() for i in range(panel.steps.count())]
    assert steps and all(text.startswith("✔") for text in steps)  # paused between steps, none half done
    screenshot(window, artifacts, "4-paused")
    with qtbot.waitSignal(window.controller.finished, timeout=CAMPAIGN_S) as finished:
        click(qtbot, panel.resume_button)
    outcome = finished.args[0]
    results = json.loads((outcome.directory / "results.json").read_text())
    qtbot.waitUntil(lambda: panel.verdict == results["verdict"], timeout=5000)
    assert results["run_to_run"]["n_runs"] == 4
    assert states(outcome.directory) == ["running", "pausing", "paused", "running", "finished"]


def test_abort_quick_stops_the_table_and_keeps_the_record(make_window, qtbot, artifacts):
    window = make_window()
    panel = window.procedure
    fill(window, runs=6, average_s=5)
    click(qtbot, panel.start_button)
    qtbot.waitUntil(lambda: panel.steps.count() >= 2 and panel.abort_button.isEnabled(), timeout=CAMPAIGN_S)
    with qtbot.waitSignal(window.controller.finished, timeout=CAMPAIGN_S) as finished:
        click(qtbot, panel.abort_button)
    outcome = finished.args[0]
    qtbot.waitUntil(lambda: panel.verdict == "UNFINISHED", timeout=5000)
    assert outcome.results is None and panel.banner.text() == "UNFINISHED"
    assert "aborted by the operator" in panel.rule.text()
    assert (outcome.directory / "snapshot.json").exists() and not (outcome.directory / "results.json").exists()
    assert json.loads((outcome.directory / "snapshot.json").read_text())["unit"]["serial_number"] == SERIAL
    assert states(outcome.directory)[-2:] == ["aborting", "failed"]
    axes = window.controller.view.reading.axes  # the child's table as its drives last reported (now closed)
    for name, axis in axes.items():
        assert axis.state == PowerState.SWITCH_ON_DISABLED.name, name  # where a CiA 402 quick stop ends
        assert abs(axis.rate) < STOPPED_RATE
    assert [e.verdict for e in window.history.entries] == ["UNFINISHED"]
    assert any(panel.steps.item(i).text().startswith("✖") for i in range(panel.steps.count()))
    screenshot(window, artifacts, "5-aborted")

    # the table stays stopped: the window does not reopen the station (which would enable the drives)
    station = window.station
    assert panel.state.property("kind") == "quick-stopped" and "aborted by the operator" in panel.state.text()
    qtbot.wait(1500)                                   # longer than a reopening of the idle station takes
    assert not window.connection.is_open and window.held == "aborted by the operator"
    station.refresh()
    for name in axes:
        assert station.axis_labels[name]["state"].text() == "quick-stopped — switch on disabled", name
        assert station.axis_labels[name]["fault"].text() == "aborted by the operator", name
    assert not panel.start_button.isEnabled() and not station.connect_button.isEnabled()
    window.tabs.setCurrentWidget(window.station_scroll)
    assert station.enable_button.isVisible() and "quick-stopped" in station.link.text()
    screenshot(window, artifacts, "5-quick-stopped-station")
    # enabling needs the operator's confirmation: refused, nothing opens
    station.confirm = lambda text: False
    click(qtbot, station.enable_button)
    qtbot.wait(500)
    assert not window.connection.is_open and window.held is not None
    questions = []
    station.confirm = lambda text: questions.append(text) or True
    click(qtbot, station.enable_button)
    assert "ENABLE THE DRIVES" in questions[0]
    qtbot.waitUntil(lambda: window.connection.is_open and panel.start_button.isEnabled(),
                    timeout=30_000)
    assert window.held is None and panel.start_button.isEnabled() and not station.enable_button.isVisible()
    journal = [(e["question"], e["answer"]) for e in window.journal.entries() if "ENABLE" in e["question"]]
    assert [answer for _, answer in journal] == ["no", "yes"]
    qtbot.waitUntil(lambda: window.connection.table.read().axes["outer"].state == PowerState.OPERATION_ENABLED.name,
                    timeout=10_000)


def test_a_safe_stop_ends_after_the_step_without_a_quick_stop(make_window, qtbot):
    window = make_window()
    panel = window.procedure
    fill(window, runs=6, average_s=5)
    click(qtbot, panel.start_button)
    qtbot.waitUntil(lambda: panel.steps.count() >= 2 and panel.stop_button.isEnabled(), timeout=CAMPAIGN_S)
    abort_enabled, link = [], []
    window.controller.event.connect(lambda event: (abort_enabled.append(panel.abort_button.isEnabled()),
                                                   link.append(window.station.link.text())))
    with qtbot.waitSignal(window.controller.finished, timeout=CAMPAIGN_S) as finished:
        click(qtbot, panel.stop_button)
        qtbot.waitUntil(lambda: panel.state.property("kind") == "stopping", timeout=CAMPAIGN_S)
        assert panel.abort_button.isEnabled() and not panel.stop_button.isEnabled()   # ABORT during a safe stop
        assert "in use by the campaign" in window.station.link.text()
    outcome = finished.args[0]
    assert abort_enabled and all(abort_enabled)        # ABORT was there until the end, at every event after it
    assert outcome.results is None and outcome.detail == "stopped by the operator"
    assert states(outcome.directory)[-2:] == ["stopping", "failed"]
    assert panel.state.property("kind") == "safe-stopped" and "failed" not in panel.state.text()
    assert not panel.abort_button.isEnabled() and window.held is None          # no quick stop, nothing held
    qtbot.waitUntil(lambda: window.connection.is_open and panel.start_button.isEnabled(),
                    timeout=30_000)         # the window reopens the station
    recorded = [json.loads(line)["key"] for line in (outcome.directory / "results.jsonl").read_text().splitlines()]
    assert recorded and len(recorded) < 6          # the step in progress was finished and recorded, no more
    for name, axis in window.controller.view.reading.axes.items():
        assert axis.state == PowerState.READY_TO_SWITCH_ON.name, name  # no quick stop: disabled by the close


def test_a_campaign_on_another_unit_than_the_serial_entered_is_refused_with_a_message(make_window, qtbot):
    window = make_window()
    panel = window.procedure
    fill(window, runs=2, average_s=5, serial="SG-0042")
    asked = []
    window.station.confirm = lambda text: asked.append(text) or True
    click(qtbot, panel.start_button)                     # the connected window compares it before anything
    assert panel.message.text() == ("unit: serial_number: expected the serial number of the unit on the station "
                                    f"({SERIAL}), got 'SG-0042'")
    assert asked == [] and not window.controller.running and "Traceback" not in window.log.toPlainText()
    assert not window.settings.records.exists()          # no record was begun
    assert window.history.entries == [] and panel.start_button.isEnabled()


def test_a_campaign_process_that_dies_is_reported_with_its_exit_code_and_the_window_goes_on(make_window, qtbot):
    window = make_window()
    panel = window.procedure
    fill(window, runs=6, average_s=5)
    click(qtbot, panel.start_button)
    qtbot.waitUntil(lambda: panel.steps.count() >= 2, timeout=CAMPAIGN_S)
    with qtbot.waitSignal(window.controller.failed, timeout=CAMPAIGN_S) as failed:
        window.controller.process.kill()
    assert failed.args[0].startswith("the campaign process died (exit code -9)")
    assert str(window.settings.records) in failed.args[0] and panel.message.text() == failed.args[0]
    assert not window.controller.running and window.held == failed.args[0]   # drives in an unknown state: held
    assert not panel.start_button.isEnabled() and not window.connection.is_open
    click(qtbot, window.station.enable_button)                  # the operator's confirmed action goes on
    qtbot.waitUntil(lambda: window.connection.is_open and panel.start_button.isEnabled(),
                    timeout=30_000)
    record = next(window.settings.records.glob("*/snapshot.json")).parent   # what it recorded stays on disk
    assert states(record)[0] == "running" and not (record / "results.json").exists()


def test_closing_the_window_during_a_campaign_aborts_it_and_joins_its_process(make_window, qtbot):
    window = make_window()
    panel = window.procedure
    fill(window, runs=6, average_s=5)
    click(qtbot, panel.start_button)
    qtbot.waitUntil(lambda: panel.steps.count() >= 2, timeout=CAMPAIGN_S)
    process = window.controller.process
    window.close()
    assert not process.is_alive() and process.exitcode == 0
    record = next(window.settings.records.glob("*/snapshot.json")).parent
    assert states(record)[-2:] == ["aborting", "failed"]
    assert [e.verdict for e in History(window.settings.history).entries()] == ["UNFINISHED"]
