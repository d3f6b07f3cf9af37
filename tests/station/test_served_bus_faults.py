"""Bus faults of a station served by ``bench sim serve``, seen from a bench reaching it as hardware: the station gone
mid-rate (no stop claimed that the bus did not carry)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import can
import pytest

from bench.station import load_station

from test_served_station import turning_in_log

ROOT = Path(__file__).resolve().parents[2]
BENCH = [sys.executable, "-m", "bench.cli.main"]


def serve(tmp_path: Path) -> tuple[subprocess.Popen, Path]:
    client = tmp_path / "served.toml"
    unit = ROOT / "fixtures" / "units" / "sim-ideal.toml"
    process = subprocess.Popen([*BENCH, "sim", "serve", "--sim-unit", str(unit),
                                "--write-station", str(client), "--memory", str(tmp_path / "nvm.json"),
                                "--seconds", "600"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    json.loads(process.stdout.readline())
    return process, client


def rate_until_turning(client: Path, log: Path) -> subprocess.Popen:
    rate = subprocess.Popen([*BENCH, "table", "rate", "--station", str(client), "--axis", "outer", "--rate", "20",
                             "--duration", "60", "--can-log", str(log)], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and turning_in_log(log) < 20.0 * 0.999:
        time.sleep(0.2)
    assert turning_in_log(log) == pytest.approx(20.0, rel=1e-2)
    return rate


def test_a_station_gone_mid_rate_claims_no_quick_stop(tmp_path):
    station, client = serve(tmp_path)
    log = tmp_path / "rate.asc"
    rate = None
    try:
        rate = rate_until_turning(client, log)
        os.kill(station.pid, signal.SIGKILL)
        station.wait()
        _, err = rate.communicate(timeout=60)
    finally:
        for process in (station, rate):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()
    assert rate.returncode != 0, err
    assert "Traceback" not in err, err
    assert "bus gone: the stop could not be confirmed" in err, err
    assert "confirmed at rest" not in err and "every axis was quick-stopped" not in err, err


def test_a_killed_bench_leaves_no_stale_emergency_for_the_next(tmp_path):
    station, client = serve(tmp_path)
    rate = None
    try:
        rate = rate_until_turning(client, tmp_path / "rate.asc")
        rate.kill()
        rate.wait()
        time.sleep(1.5)  # past the drives' consumer heartbeat time (1 s): they stopped and raised EMCY 0x8130
        done = subprocess.run([*BENCH, "table", "move", "--station", str(client), "--outer", "10", "--can-log",
                               str(tmp_path / "move.asc")], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
    finally:
        for process in (station, rate):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()


def sdo_reader(client: Path, done: threading.Event) -> threading.Thread:
    """A second client on the bus reading the outer drive's statusword over SDO every 0.25 s until ``done``."""
    def read() -> None:
        with can.Bus(**load_station(client).can.bus_kwargs()) as bus:
            while not done.wait(0.25):
                bus.send(can.Message(arbitration_id=0x601, data=[0x40, 0x41, 0x60, 0, 0, 0, 0, 0],
                                     is_extended_id=False))
    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    return thread


def test_a_stalled_bench_is_stopped_by_its_drives_and_names_itself(tmp_path):
    station, client = serve(tmp_path)
    rate = None
    done = threading.Event()
    try:
        rate = rate_until_turning(client, tmp_path / "rate.asc")
        reader = sdo_reader(client, done)
        os.kill(rate.pid, signal.SIGSTOP)
        stopped = time.monotonic()
        supervision = 1.0  # [turntable] drive_supervision_ms, the default
        time.sleep(supervision + 1.0)
        axes = json.loads(subprocess.run(
            [*BENCH, "table", "status", "--station", str(client), "--json", "--can-log", str(tmp_path / "status.asc")],
            cwd=ROOT, capture_output=True, text=True, timeout=60, check=True).stdout)["axes"]
        assert time.monotonic() - stopped < 30.0  # a hang guard: the status itself took a while
        assert axes["outer"]["state"] != "OPERATION_ENABLED"
        assert abs(axes["outer"]["rate_deg_s"]) < 1e-3
        done.set()
        reader.join(timeout=10)
        os.kill(rate.pid, signal.SIGCONT)
        _, err = rate.communicate(timeout=60)
        assert rate.returncode != 0, err
        assert "the bench stalled" in err, err
        assert "check power and cable" not in err, err
    finally:
        done.set()
        for process in (station, rate):
            if process is not None and process.poll() is None:
                os.kill(process.pid, signal.SIGCONT)
                process.kill()
                process.wait()


def test_a_second_master_is_refused_and_the_table_does_not_move(tmp_path):
    station, client = serve(tmp_path)
    rate = None
    try:
        first_log = tmp_path / "rate.asc"
        rate = rate_until_turning(client, first_log)
        second_log = tmp_path / "move.asc"
        second = subprocess.run([*BENCH, "table", "move", "--station", str(client), "--outer", "90", "--can-log",
                                 str(second_log)], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert second.returncode == 2, second.stderr
        assert "another master is on the CAN bus" in second.stderr and "SYNC (0x080)" in second.stderr, second.stderr
        assert " Tx " not in (second_log.read_text() if second_log.exists() else "")  # it sent nothing
        time.sleep(0.5)
        assert rate.poll() is None  # the first master runs on, unfaulted
        assert turning_in_log(first_log) == pytest.approx(20.0, rel=1e-2)
    finally:
        for process in (station, rate):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()


def test_another_masters_command_to_the_drives_is_a_fault_named_as_such(tmp_path):
    station, client = serve(tmp_path)
    rate = None
    try:
        rate = rate_until_turning(client, tmp_path / "rate.asc")
        with can.Bus(**load_station(client).can.bus_kwargs()) as bus:  # an SDO write: 0x6040 controlword = 0x000F
            bus.send(can.Message(arbitration_id=0x601, data=[0x2B, 0x40, 0x60, 0, 0x0F, 0, 0, 0], is_extended_id=False))
            time.sleep(0.5)
        _, err = rate.communicate(timeout=60)
        assert rate.returncode != 0, err
        assert "another master on the bus commands the drives: SDO write requests to node 1 x1" in err, err
    finally:
        for process in (station, rate):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()
