"""The procedure form refuses bad values; bad input reads as a message; the idle station: jog, homing, live data."""

import math
import subprocess
import sys

import pytest
from PyQt6.QtCore import Qt

from bench.parameters import Parameter, Parameters
from bench.gui.form import ParameterForm
from bench.station import REPO_ROOT
from gui_helpers import fill, screenshot


def test_the_form_refuses_out_of_range_values_and_nothing_starts(make_window, qtbot, artifacts):
    window = make_window()
    panel = window.procedure
    started = []
    panel.start_requested.connect(lambda *args: started.append(args))
    fill(window, runs=1)
    qtbot.mouseClick(panel.start_button, Qt.MouseButton.LeftButton)
    assert panel.message.text() == "parameter: runs: expected an integer in [2, 500], got '1'"
    assert panel.form.fields["runs"].styleSheet()  # the field itself is marked
    screenshot(window, artifacts, "6-refused")
    fill(window, runs=3, average_s="ten")
    assert not panel.request_start() and "average_s" in panel.message.text() and "a number" in panel.message.text()
    fill(window, average_s=5, serial="")
    assert not panel.request_start() and "serial number" in panel.message.text()
    assert started == [] and not window.controller.running
    assert not window.settings.records.exists()                 # no record was begun


def test_a_form_is_built_from_the_declared_parameters(qtbot):
    parameters = Parameters(Parameter("passes", int, 3, minimum=1, maximum=20),
                            Parameter("mode", str, "tracking", choices=("tracking", "realign")),
                            Parameter("dwell_s", float, 600.0, unit="s", minimum=0.0, doc="output settling"),
                            Parameter("write", bool, False))
    form = ParameterForm(parameters)
    qtbot.addWidget(form)
    assert form.texts() == {"passes": "3", "mode": "tracking", "dwell_s": "600", "write": "false"}
    assert "output settling" in form.fields["dwell_s"].toolTip() and ">= 0 s" in form.fields["dwell_s"].toolTip()
    form.set_value("mode", "realign")
    form.set_value("write", True)
    form.set_value("dwell_s", "0")
    assert form.validate() == {"passes": 3, "mode": "realign", "dwell_s": 0.0, "write": True}
    assert form.assignments() == ["mode=realign", "dwell_s=0", "write=true"]
    form.set_value("passes", "21")
    assert form.validate() is None and "passes" in form.error.text() and "[1, 20]" in form.error.text()


def test_a_bad_station_file_is_a_message_in_the_window_not_a_traceback(make_window, qtbot, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((REPO_ROOT / "fixtures/stations/sim.toml").read_text().replace("node_id = 2", "node_id = 999"))
    window = make_window(station=bad)
    window.connect_station()
    qtbot.waitUntil(lambda: "ERROR" in window.log.toPlainText(), timeout=10_000)
    text = window.log.toPlainText()
    assert str(bad) in text and "node_id" in text and "Traceback" not in text
    assert not window.connection.is_open


def test_bench_gui_refuses_a_bad_station_file_before_any_window():
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "gui", "--station", "no/such/station.toml"],
                          cwd=REPO_ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "station.toml" in done.stderr and "Traceback" not in done.stderr


def test_the_idle_station_jogs_within_the_soft_limits_homes_and_streams_live_data(make_window, qtbot, artifacts):
    window = make_window(connect=True)
    station = window.station
    qtbot.waitUntil(lambda: window.connection.is_open, timeout=30_000)
    qtbot.waitUntil(lambda: window.live.raw.count > 20 and station.axis_labels["middle"]["state"].text() != "–",
                    timeout=10_000)
    assert station.axis_labels["middle"]["state"].text() == "operation enabled"
    assert station.unit_labels["identity"].text().startswith("SIM-PAPER-0001")
    assert "virtual" in station.bus.text() and "no fault" in station.bus.text()
    questions = []
    station.confirm = lambda text: questions.append(text) or True
    station.jog_steps["middle"].setValue(5.0)
    qtbot.mouseClick(station.findChild(type(station.home_button), "jog-middle-plus"), Qt.MouseButton.LeftButton)
    assert questions == ["Move the middle axis by +5 deg, to 5.000 deg? Is the table clear (nobody and nothing "
                         "within its reach) and the unit mounted?"]
    journal = window.journal.entries()                           # every confirmation is recorded (issue 16.11)
    assert [(e["question"], e["answer"]) for e in journal] == [(questions[0], "yes")]
    middle = window.connection.table.axes["middle"]
    qtbot.waitUntil(lambda: "middle moved by +5 deg" in window.log.toPlainText(), timeout=20_000)
    assert math.degrees(middle.angle()) == pytest.approx(5.0, abs=0.01)
    qtbot.waitUntil(lambda: abs(float(station.axis_labels["middle"]["angle"].text()) - 5.0) < 0.01, timeout=5000)
    window.tabs.setCurrentWidget(window.station_scroll)
    screenshot(window, artifacts, "7-station")

    station.jog_steps["middle"].setValue(100.0)                  # 5 + 100 > 95 deg of travel
    assert not station.jog("middle", 100.0)
    assert len(questions) == 1                                  # refused before asking
    assert "travel [-95, 95] deg" in window.log.toPlainText()

    station.confirm = lambda text: False                         # the operator says no: nothing moves
    assert not station.jog("outer", 10.0)

    station.confirm = lambda text: True
    assert station.home()
    qtbot.waitUntil(lambda: "homed:" in window.log.toPlainText(), timeout=30_000)
    assert abs(middle.angle()) < 1e-4                           # homing on the present position: it is zero now
    window.tabs.setCurrentWidget(window.live)
    qtbot.waitUntil(lambda: window.live.readouts["stage"].text() != "–", timeout=10_000)
    screenshot(window, artifacts, "8-live-idle")
