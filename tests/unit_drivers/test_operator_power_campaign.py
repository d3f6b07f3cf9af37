"""run-to-run on the NMEA-only unit with the operator switching its power: the prompts answered through the
CLI's stdin, and through the GUI's dialog relayed from the campaign's child process; the time off recorded."""

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import pytest  # noqa: E402

ROOT = Path(__file__).parents[2]
RUNS = ["runs=2", "average_s=10"]
OPERATOR_DELAY_S = 0.3
"""The operator's hand: longer than the station's off_s (0.2 s), so no confirmation is asked again."""
PROMPT_END = b"[Enter = done, n = abort]"


@pytest.fixture
def operator_station(tmp_path, monkeypatch) -> Path:
    """sim-nmea.toml with the operator as the unit's power source."""
    monkeypatch.setenv("BENCH_SIM_NVM", str(tmp_path / "nvm"))
    text = (ROOT / "fixtures" / "stations" / "sim-nmea.toml").read_text()
    text = text.replace('source = "scpi"', 'source = "operator"').replace(
        'unit = "fixtures/units/', f'unit = "{ROOT}/fixtures/units/')
    path = tmp_path / "sim-nmea-operator.toml"
    path.write_text(text)
    return path


def recorded_power_cycles(record: Path) -> list[str]:
    events = [json.loads(line) for line in (record / "events.jsonl").read_text().splitlines()]
    return [e["text"] for e in events if str(e.get("text", "")).startswith("power cycle (operator)")]


def off_seconds(text: str) -> float:
    return float(text.split("was off ")[1].split(" s")[0])


def test_run_to_run_with_the_operator_confirming_at_the_cli_prompt(operator_station, tmp_path):
    record = tmp_path / "record"
    process = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "run", "run_to_run", "--station",
                                str(operator_station), *sum((["--param", p] for p in RUNS), []), "--out", str(record),
                                "--history", str(tmp_path / "history.sqlite")],
                               cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    shown = bytearray()

    def read() -> None:
        while chunk := os.read(process.stdout.fileno(), 4096):
            shown.extend(chunk)

    threading.Thread(target=read, daemon=True).start()
    answered, deadline = 0, time.monotonic() + 300
    while process.poll() is None and time.monotonic() < deadline:
        if shown.count(PROMPT_END) > answered:
            time.sleep(OPERATOR_DELAY_S)      # switch, then press Enter
            process.stdin.write(b"\n")
            process.stdin.flush()
            answered += 1
        time.sleep(0.02)
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=30) in (0, 1), stderr   # finished (PASS or FAIL), not unfinished
    text = shown.decode()
    assert answered == 4 and text.count("Switch the unit OFF") == 2 and text.count("switch the unit ON") == 2
    snapshot = json.loads((record / "snapshot.json").read_text())
    assert snapshot["protocol"] == "nmea" and snapshot["power_source"] == "operator"
    cycles = recorded_power_cycles(record)
    assert len(cycles) == 2 and all(off_seconds(c) >= 0.2 for c in cycles)
    results = json.loads((record / "results.json").read_text())
    assert results["run_to_run"]["n_runs"] == 2


def test_run_to_run_with_the_operator_confirming_in_the_gui_dialog(operator_station, tmp_path, qtbot):
    from PyQt6.QtCore import QTimer
    from PyQt6.QtWidgets import QApplication, QMessageBox

    from bench.gui.campaign import CampaignController
    from bench.gui.campaign_process import CampaignRequest
    from bench.gui.live_feed import LiveFeed
    from bench.gui.power_dialog import TITLE

    asked: list[str] = []

    def operator() -> None:
        """The operator at the window: Ok in the power dialog once the switch is thrown."""
        box = next((w for w in QApplication.topLevelWidgets() if isinstance(w, QMessageBox) and w.isVisible()
                    and w.windowTitle() == TITLE), None)
        if box is not None and box.text() not in asked[-1:]:
            asked.append(box.text())
            QTimer.singleShot(round(OPERATOR_DELAY_S * 1000), box.button(QMessageBox.StandardButton.Ok).click)

    hand = QTimer()
    hand.timeout.connect(operator)
    hand.start(50)
    controller = CampaignController(LiveFeed())
    record = tmp_path / "record"
    try:
        with qtbot.waitSignal(controller.finished, timeout=300_000):
            controller.start(CampaignRequest("run_to_run", operator_station, "SIM-NMEA-0001", RUNS, out=record,
                                             history=tmp_path / "history.sqlite", render_report=False))
    finally:
        hand.stop()
        controller.shutdown()
    assert controller.outcome.exit_code in (0, 1), controller.outcome.detail
    assert [t.split(" ")[0] for t in asked] == ["Switch", "Keep", "Switch", "Keep"]
    cycles = recorded_power_cycles(record)
    assert len(cycles) == 2 and all(off_seconds(c) >= 0.2 for c in cycles)
