"""Every fault kind in every phase of a campaign ends the same way: every axis quick-stopped (read from
the CAN log), the first cause named, exit 2, and a resume that finishes with every result once and the
results file's earlier bytes unchanged.

Faults are injected in-process at a chosen moment of a chosen phase: table faults into the simulated
drives (they reach the bench as a standard drive sends them: EMCY, statusword, heartbeat, boot-up, SDO
silence), unit faults into the simulated unit's serial server (silence, a pulled cable, its thread
dying), Ctrl-C as a SIGINT to this process. SIGINT and SIGKILL of the CLI are in test_interruptions.py.
"""

from __future__ import annotations

import json
import math
import os
import signal
import threading
import time
from pathlib import Path

import can
import pytest

from bench.campaign.runner import EXIT_PASS, EXIT_UNFINISHED, run_campaign
from bench.engine.events import StepStarted
from bench.records.record import RESULTS
from bench.sim import station as sim_station
from bench.turntable.cia402 import CW_QUICK_STOP

ROOT = Path(__file__).parents[2]
PROCEDURE = str(Path(__file__).parent / "procedures" / "phases.py")
PHASES = ("move", "rate", "settle", "alignment", "window")
NODES = (1, 2, 3)

TABLE_FAULTS = {  # kind -> what the named cause must say
    "emcy": "EMCY 0x4310", "drive_fault": "drive in FAULT", "heartbeat_loss": "heartbeat lost",
    "following_error": "ollowing error", "limit_switch": ("EMCY 0x8612", "FAULT"), "reboot": "rebooted",
    "sdo_timeout": "SDO time-out"}
SILENT = ("sent no valid frame", "no unit time stamps",  # the reader's silence, or the data clock's watchdog,
          "did not answer")  # or a command unanswered (the session catches up with the unit after a table command)
UNIT_FAULTS = {"unit_silence": SILENT, "unit_disconnect": ("went away",), "unit_thread_dies": SILENT}


class Injector:
    """Injects ``kind`` once the campaign is well inside ``phase`` (the table turning in a move or a rate,
    the simulated unit two seconds of its own time into a wait, an alignment or a window)."""

    def __init__(self, kind: str, phase: str) -> None:
        self.kind, self.phase = kind, phase
        self.stations: list = []
        self.table = self.unit = None
        self.injected = threading.Event()

    def on_open(self, table, unit) -> None:  # noqa: ANN001
        self.table, self.unit = table, unit

    def __call__(self, event) -> None:  # noqa: ANN001 - an engine subscriber
        if isinstance(event, StepStarted) and event.name == self.phase and not self.injected.is_set():
            threading.Thread(target=self._when_inside, daemon=True).start()

    def _when_inside(self) -> None:
        start = self.unit.clock.now() or 0.0
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            if self.phase in ("move", "rate"):
                inside = abs(self.table.axes["outer" if self.phase == "move" else "inner"].rate()) > math.radians(5)
            else:  # on the unit's own time line: it may run seconds of unit time ahead of what the bench has read
                core = self.stations[-1].core
                inside = core.unit.motion_samples / core.sample_rate_hz > start + 2.0
            if inside:
                break
            time.sleep(0.001)
        self.inject()

    def inject(self) -> None:
        station = self.stations[-1]
        if self.kind == "unit_silence":
            station.server.pause()
        elif self.kind == "unit_disconnect":
            station.server.vanish()
        elif self.kind == "unit_thread_dies":
            def broken():  # noqa: ANN202
                raise RuntimeError("injected: the simulated unit's computer crashed")
            station.core.advance = broken
        elif self.kind == "sigint":
            os.kill(os.getpid(), signal.SIGINT)
        else:
            station.table.inject("inner", self.kind)
        self.injected.set()


@pytest.fixture
def injector(monkeypatch, request):
    kind, phase = request.param
    injector = Injector(kind, phase)
    original = sim_station.SimulatedStation.__init__

    def init(self, *args, **kwargs):  # noqa: ANN001, ANN202 - keep each simulated station for the injector
        original(self, *args, **kwargs)
        injector.stations.append(self)

    monkeypatch.setattr(sim_station.SimulatedStation, "__init__", init)
    return injector


def quick_stopped_nodes(can_log: Path) -> set[int]:
    """The nodes that were sent the quick-stop controlword (RPDO 1, first two bytes)."""
    stopped = set()
    for message in can.LogReader(str(can_log)):
        node = message.arbitration_id - 0x200
        if node in NODES and len(message.data) >= 2 and int.from_bytes(message.data[:2], "little") == CW_QUICK_STOP:
            stopped.add(node)
    return stopped


def keys(record: Path) -> list[str]:
    return [json.loads(line)["key"] for line in (record / RESULTS).read_text().splitlines() if line.strip()]


CASES = [(kind, phase) for kind in [*TABLE_FAULTS, *UNIT_FAULTS, "sigint"] for phase in PHASES]


@pytest.mark.slow
@pytest.mark.parametrize("injector", CASES, indirect=True, ids=[f"{k}-{p}" for k, p in CASES])
def test_a_fault_in_any_phase_stops_the_table_names_its_cause_and_resumes(injector, tmp_path):
    record, history = tmp_path / "record", tmp_path / "history.sqlite"
    outcome = run_campaign(PROCEDURE, None, out=record, history=history, subscribers=[injector],
                           on_open=injector.on_open)
    assert injector.injected.is_set()
    assert outcome.exit_code == EXIT_UNFINISHED and outcome.results is None
    expected = {**{k: v if isinstance(v, tuple) else (v,) for k, v in TABLE_FAULTS.items()}, **UNIT_FAULTS,
                "sigint": ("aborted by the operator (Ctrl-C)",)}[injector.kind]
    assert any(text in outcome.detail for text in expected), outcome.detail
    source = "table" if injector.kind in TABLE_FAULTS else "unit" if injector.kind in UNIT_FAULTS else "operator"
    faults = [json.loads(line) for line in (record / "faults.jsonl").read_text().splitlines()]
    assert len(faults) == 1 and faults[0]["source"] == source and faults[0]["cause"] == outcome.detail
    assert quick_stopped_nodes(record / "can.asc") == set(NODES)
    assert not (record / "results.json").exists()
    done = keys(record)
    assert done == list(PHASES[:len(done)])
    if injector.phase != "move":  # a move has no window: a fault it did not see (a latent SDO time-out,
        assert injector.phase not in done  # a silent unit) is caught by the next phase's checks
    finished = {e["name"]: e["wall_time"] for e in map(json.loads, (record / "events.jsonl").read_text().splitlines())
                if e["type"] == "StepFinished"}
    assert all(finished[key] <= faults[0]["wall_time"] for key in done)  # nothing recorded after the fault
    before = (record / RESULTS).read_bytes()

    resumed = run_campaign(PROCEDURE, None, resume=record, history=history)
    assert resumed.exit_code == EXIT_PASS, resumed.detail
    assert keys(record) == list(PHASES)
    assert (record / RESULTS).read_bytes().startswith(before)
