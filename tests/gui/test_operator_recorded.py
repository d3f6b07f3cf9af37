"""The GUI's operator field: who runs the campaign goes into the record's snapshot; the banner states each
measurement's own decision rule."""

import json

from PyQt6.QtCore import Qt

from gui_helpers import CAMPAIGN_S, fill


def test_the_operator_typed_in_the_form_is_recorded_and_the_banner_names_each_rule(make_window, qtbot):
    window = make_window()
    panel = window.procedure
    fill(window, runs=2, average_s=5)
    panel.operator.setText("  O. Perator ")
    with qtbot.waitSignal(window.controller.finished, timeout=CAMPAIGN_S) as finished:
        qtbot.mouseClick(panel.start_button, Qt.MouseButton.LeftButton)
    outcome = finished.args[0]
    assert json.loads((outcome.directory / "snapshot.json").read_text())["operator"] == "O. Perator"
    qtbot.waitUntil(lambda: panel.verdict is not None, timeout=5000)
    rules = [m["rule"] for m in json.loads((outcome.directory / "results.json").read_text())["measurements"]
             if m["verdict"] in ("PASS", "FAIL")]
    assert rules and all(f"Decision rule: {rule}." in panel.rule.text() for rule in rules)
