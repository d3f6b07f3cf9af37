"""A station served by ``bench sim serve`` and reached as hardware: clients coming and going, a bench
killed during a rate, and station time under a loaded host."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = [sys.executable, "-m", "bench.cli.main"]


@pytest.fixture
def served(tmp_path):
    client = tmp_path / "served.toml"
    serve = subprocess.Popen([*BENCH, "sim", "serve", "--sim-unit", str(ROOT / "fixtures" / "units" / "sim-ideal.toml"),
                              "--write-station", str(client), "--memory", str(tmp_path / "nvm.json"),
                              "--seconds", "600"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        json.loads(serve.stdout.readline())
        yield client
    finally:
        serve.terminate()
        serve.wait(timeout=20)


def bench(*argv, timeout=120):
    return subprocess.run([*BENCH, *map(str, argv)], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def status(client: Path, log: Path) -> dict:
    done = bench("table", "status", "--station", client, "--json", "--can-log", log)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)["axes"]


def test_the_served_station_survives_can_clients_coming_and_going(served, tmp_path):
    for k in range(10):
        assert status(served, tmp_path / f"status-{k}.asc")["outer"]["state"] == "SWITCH_ON_DISABLED"
        info = bench("unit", "info", "--station", served, "--json", timeout=60)
        assert info.returncode == 0, f"alternation {k}: {info.stderr}"
        assert json.loads(info.stdout)["identity"]["serial_number"] == "SIM-IDEAL"


def test_a_killed_bench_leaves_no_table_turning(served, tmp_path):
    log = tmp_path / "rate.asc"
    rate = subprocess.Popen([*BENCH, "table", "rate", "--station", str(served), "--axis", "outer", "--rate", "20",
                             "--duration", "60", "--can-log", str(log)], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and turning_in_log(log) < 20.0 * 0.999:
            time.sleep(0.2)
        assert turning_in_log(log) == pytest.approx(20.0, rel=1e-2)  # at rate, as the flushed log shows
    finally:
        os.kill(rate.pid, signal.SIGKILL)
        rate.wait()
        killed = time.monotonic()
    supervision = 1.0  # [turntable] drive_supervision_ms, the default
    time.sleep(max(0.0, killed + supervision + 0.5 - time.monotonic()))
    axes = status(served, tmp_path / "after.asc")
    assert axes["outer"]["state"] != "OPERATION_ENABLED"
    assert abs(axes["outer"]["rate_deg_s"]) < 1e-3


def turning_in_log(log: Path) -> float:
    """Outer axis velocity actual (first 4 bytes of TPDO 2 of node 1, counts/s) in the log's last one, deg/s."""
    if not log.exists():
        return 0.0
    frames = re.findall(r"^\s*[\d.]+\s+\d+\s+281\s+Rx\s+d\s+[48]\s+((?:[0-9A-F]{2} ?){4})", log.read_text(), re.M)
    if not frames:
        return 0.0
    value = int.from_bytes(bytes.fromhex(frames[-1].replace(" ", "")), "little", signed=True)
    return value * 360.0 / 2**23


def test_a_rate_on_a_served_station_is_right_beside_two_cpu_bound_processes(served, tmp_path):
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        done = bench("table", "rate", "--station", served, "--axis", "inner", "--rate", "20", "--duration", "3",
                     "--json", "--can-log", tmp_path / "rate.asc")
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["mean_rate_deg_s"] == pytest.approx(20.0, rel=1e-4)
