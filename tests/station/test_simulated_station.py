"""The whole simulated station: the unit on the table, read through the real CAN and serial drivers."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench.gyrocompass.output import AlignmentStage
from bench.sgunit.messages import Attitude
from bench.sim.station import SimulatedStation
from bench.sim.unit.definition import load_unit
from bench.sim.unit.static_run import alignment_seconds, simulate
from bench.station import load_station
from tests.sim.serial_unit import attitudes_between, mean_heading_deg

ROOT = Path(__file__).parents[2]
STATION = load_station(ROOT / "fixtures" / "stations" / "sim.toml")
PAPER = load_unit(ROOT / "fixtures" / "units" / "sim-paper.toml")
IDEAL = load_unit(ROOT / "fixtures" / "units" / "sim-ideal.toml")


def test_unit_on_the_table_at_rest_agrees_with_the_model_alone(tmp_path):
    rng = np.random.default_rng(12)
    heading, pitch, roll = rng.uniform(0, 360), rng.uniform(-60, 60), rng.uniform(-150, 150)
    with SimulatedStation(STATION, PAPER) as station:
        unit = station.open_unit()
        table = station.open_turntable(tmp_path / "can.asc")
        try:
            table.move_to(outer=math.radians(heading), middle=math.radians(pitch), inner=math.radians(roll))
            before = unit.clock.now()  # the newest unit time the bench has seen: the unit is there or later
            unit.restart()  # the second power-on of this seeded unit
            restart = unit.clock.now()
            end = restart + alignment_seconds(PAPER) + 60.0
            window = [m for m in attitudes_between(unit, end - 60.0, end) if m.stage == AlignmentStage.OPERATIONAL]
            simulated = station.core.unit  # the reference: when did the simulated unit power on?
            powered_on = (simulated.motion_samples - simulated.samples) * simulated.dt
        finally:
            table.close()
            unit.close()
    assert before <= powered_on <= restart  # it took effect after the command was sent, before its ACK came
    window = [m for m in window if m.time_s > powered_on + alignment_seconds(PAPER)]
    end = window[-1].time_s
    direct = simulate(PAPER, *np.radians([heading, pitch, roll]), STATION.site.latitude,
                      duration=end - powered_on, average=end - window[0].time_s + 0.1, seed=STATION.simulation.seed,
                      gravity=STATION.site.gravity, power_on=1)
    assert len(window) >= 500
    assert abs(mean_heading_deg(window) - direct.heading_deg) < 0.001
    assert abs(np.mean([m.pitch_deg for m in window]) - direct.pitch_deg) < 0.001


def test_heading_follows_the_turning_table(tmp_path):
    with SimulatedStation(STATION, IDEAL) as station:
        unit = station.open_unit()
        table = station.open_turntable(tmp_path / "can.asc")
        try:
            aligned = alignment_seconds(IDEAL) + 5.0
            unit.clock.wait_until(aligned)
            with unit.subscribe([Attitude]) as subscription:
                table.run_rate("outer", math.radians(10.0))
                # 12 s on the station's time line: the bench's view of unit time may lag the station's by
                # seconds of unit time on a loaded machine (a backlog in the serial reader), then catch up
                unit.clock.wait_until(station.table.clock.now + 12.0)
                table.stop()
                truth_end = station.table.clock.now
                messages = []
                while True:
                    message = subscription.get(timeout=5.0)
                    if message.time_s > truth_end - 0.2:
                        break
                    messages.append(message)
            truths = station.table.body_to_ned(np.array([m.time_s for m in messages]))
        finally:
            table.close()
            unit.close()
    true_headings = truths.as_euler("ZYX", degrees=True)[:, 0] % 360.0
    errors = [(m.heading_deg - h + 180.0) % 360.0 - 180.0 for m, h in zip(messages, true_headings)]
    turned = (true_headings[-1] - true_headings[0]) % 360.0
    assert turned > 90.0                      # the table really turned, by about 10 deg/s x 12 s
    assert max(abs(e) for e in errors) < 0.05  # and the unit's heading followed it


def test_bench_sim_serve_is_reached_as_hardware(tmp_path):
    client = tmp_path / "served.toml"
    serve = subprocess.Popen([sys.executable, "-m", "bench.cli.main", "sim", "serve", "--sim-unit",
                              str(ROOT / "fixtures" / "units" / "sim-ideal.toml"), "--write-station", str(client),
                              "--seconds", "60"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        info = json.loads(serve.stdout.readline())
        assert info["can"]["interface"] == "socketcand" and info["can"]["options"]["host"] == "127.0.0.1"
        assert "simulation" not in client.read_text()
        unit = subprocess.run([sys.executable, "-m", "bench.cli.main", "unit", "info", "--station", str(client),
                               "--json"], cwd=ROOT, capture_output=True, text=True, timeout=60)
        assert unit.returncode == 0, unit.stderr
        assert json.loads(unit.stdout)["identity"]["serial_number"] == "SIM-IDEAL"
        table = subprocess.run([sys.executable, "-m", "bench.cli.main", "table", "move", "--station", str(client),
                                "--inner", "5", "--json", "--can-log", str(tmp_path / "can.asc")],
                               cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert table.returncode == 0, table.stderr
        assert json.loads(table.stdout)["inner_deg"] == pytest.approx(5.0, abs=1e-3)
    finally:
        serve.terminate()
        serve.wait(timeout=20)
