"""A table stopped by a fault, or closed, is reported as its drives end up, on a station its unit paces.

There the master's last sample may stand a whole unit block behind the table while nobody waits on it. A
campaign ends when the last of its threads (procedure, abort, supervisor) has its fault: each must see the
drives at rest, in the state a CiA 402 quick stop ends in; and a closed table's last reading is the shutdown.
"""

import math
import threading
from pathlib import Path

from bench.sim.station import SimulatedStation
from bench.sim.unit.definition import load_unit
from bench.station import load_station
from bench.turntable.cia402 import PowerState
from bench.turntable.errors import TurntableFault
from bench.turntable.table import STOPPED_RATE

ROOT = Path(__file__).parents[2]
STATION = load_station(ROOT / "fixtures" / "stations" / "sim.toml")
IDEAL = load_unit(ROOT / "fixtures" / "units" / "sim-ideal.toml")


def test_every_caller_of_a_latched_fault_sees_the_drives_stopped(tmp_path):
    seen: dict[str, list[tuple[str, float]]] = {}

    def raise_latched(name: str) -> None:
        fault = table.master.latched()
        assert isinstance(fault, TurntableFault)
        seen[name] = [(axis.state.name, abs(axis.rate())) for axis in table.axes.values()]

    with SimulatedStation(STATION, IDEAL) as station:
        unit = station.open_unit()
        table = station.open_turntable(tmp_path / "can.asc")
        try:
            table.run_rate("outer", math.radians(20.0))
            unit.clock.wait_until(unit.clock.now() + 20.0)  # nobody waits: the master samples lazily
            table.master.trip(None, "a test's fault")
            callers = [threading.Thread(target=raise_latched, args=(f"caller {k}",)) for k in range(3)]
            for caller in callers:
                caller.start()
            for caller in callers:
                caller.join(timeout=30.0)
        finally:
            table.close()
            unit.close()
    assert sorted(seen) == ["caller 0", "caller 1", "caller 2"]
    for name, axes in seen.items():
        for state, rate in axes:
            assert state == PowerState.SWITCH_ON_DISABLED.name, name
            assert rate < STOPPED_RATE, name


def test_a_caller_takes_the_wait_over_when_the_first_callers_wait_is_cut_short(tmp_path):
    """A second Ctrl-C lands in the main thread while it waits for the drives to stop after the first: that wait
    ends by KeyboardInterrupt. The procedure thread, waiting for it to end, must not wait for ever (it did: the
    campaign hung, its table quick-stopped, its process alive); it waits for the drives itself."""
    outcome: dict[str, object] = {}
    cut, done = threading.Event(), threading.Event()

    def interrupted() -> None:  # then lives on, as the main thread does (and keeps its thread id)
        try:
            table.master.latched()
        except KeyboardInterrupt:
            outcome["first"] = "interrupted"
        cut.set()
        done.wait(60.0)

    def waiter() -> None:
        outcome["fault"] = table.master.latched()
        outcome["axes"] = [(axis.state, abs(axis.rate())) for axis in table.axes.values()]

    with SimulatedStation(STATION, IDEAL) as station:
        unit = station.open_unit()
        table = station.open_turntable(tmp_path / "can.asc")
        master = table.master
        await_rest = master._await_rest
        calls = []

        def cut_short_once() -> None:  # the first caller's wait, where the second Ctrl-C's KeyboardInterrupt lands
            calls.append(threading.current_thread().name)
            if len(calls) == 1:
                raise KeyboardInterrupt
            await_rest()

        master._await_rest = cut_short_once
        try:
            table.run_rate("outer", math.radians(20.0))
            unit.clock.wait_until(unit.clock.now() + 20.0)
            master.trip(None, "aborted by the operator (Ctrl-C)")
            first = threading.Thread(target=interrupted, name="main")
            first.start()
            assert cut.wait(30.0)
            second = threading.Thread(target=waiter, name="procedure")
            second.start()
            second.join(timeout=30.0)
            alive = second.is_alive()
        finally:
            done.set()
            master.clear_fault()  # a waiter still looping (the old behaviour) lets go, so the station can close
            table.close()
            unit.close()
    assert not alive, "the second caller waited for ever for a wait that had been cut short"
    assert outcome["first"] == "interrupted" and calls == ["main", "procedure"]
    assert isinstance(outcome["fault"], TurntableFault)
    for state, rate in outcome["axes"]:
        assert state == PowerState.SWITCH_ON_DISABLED and rate < STOPPED_RATE


def test_a_closed_table_reads_disabled_from_the_drives_own_report(tmp_path):
    with SimulatedStation(STATION, IDEAL) as station:
        unit = station.open_unit()
        table = station.open_turntable(tmp_path / "can.asc")
        try:
            table.run_rate("outer", math.radians(5.0))
            table.stop()
            unit.clock.wait_until(unit.clock.now() + 20.0)  # nobody waits: the master samples lazily
            assert {axis.state for axis in table.axes.values()} == {PowerState.OPERATION_ENABLED}
        finally:
            table.close()
            unit.close()
    reading = table.read()  # what the drives reported before the bus went quiet
    assert {axis.state for axis in reading.axes.values()} == {PowerState.READY_TO_SWITCH_ON.name}
    assert reading.fault is None
