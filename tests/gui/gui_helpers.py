"""What the GUI tests share: filling the procedure form, screenshots, the record's own files."""

import json
from pathlib import Path

from bench.engine.events import State

SERIAL = "SIM-PAPER-0001"
"""The reference unit of the embedded simulated station."""
CAMPAIGN_S = 60_000
"""Longest a short simulated campaign may take from the GUI, ms (it takes a few seconds)."""


def screenshot(widget, artifacts: Path, name: str) -> Path:
    path = artifacts / f"{name}.png"
    assert widget.grab().save(str(path)), f"could not save {path}"
    return path


def fill(window, procedure: str = "run_to_run", serial: str = SERIAL, **values) -> None:
    panel = window.procedure
    panel.picker.setCurrentText(procedure)
    for name, value in values.items():
        panel.form.set_value(name, value)
    panel.serial.setText(serial)


def states(record: Path) -> list[str]:
    """The engine states in the record's own event log."""
    lines = [json.loads(line) for line in (record / "events.jsonl").read_text().splitlines()]
    return [e["state"] for e in lines if e["type"] == "StateChanged"]


def engine_state(window) -> State | None:
    """The engine's state as the campaign's process last reported it."""
    return window.controller.state
