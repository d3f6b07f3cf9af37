"""``bench sim serve``: a simulated station in its own process, reached as hardware is.

The table's CAN bus is bridged to 127.0.0.1 by a socketcand server, the unit is served on a
pseudo-terminal (or ``socket://127.0.0.1:PORT``), and a client station file is written that
names both without a ``[simulation]`` section, so the CLI and the GUI open it exactly as they
open a real station. It runs in real time: a client driving "hardware" paces its SYNC on the
wall clock.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from bench.sim.can_bridge import SocketcandBridge
from bench.sim.station import SimulatedStation
from bench.sim.unit.definition import UnitDefinition
from bench.station import Station

SOCKETCAND_BUS = "vcan0"


class ServedStation:
    """A :class:`SimulatedStation` with its CAN bus on a socketcand bridge."""

    def __init__(self, station: Station, unit: UnitDefinition | None = None, *, unit_transport: str = "pty",
                 unit_port: int = 0, can_port: int = 0, memory: Path | None = None) -> None:
        self.station = station
        self.simulation = SimulatedStation(station, unit, memory=memory, transport=unit_transport,
                                           port=unit_port, speed=1.0)
        # a client on the wall clock (no SYNC counter byte): the table stays within 5 SYNC periods of its
        # samples, so gaps between samples (and heartbeats) in station time stay small on a loaded host
        self.simulation.table.held_to_samples = True
        self.simulation.table.sample_lead = 5 * station.turntable.sync_period
        self.simulation.table.trajectory_sample_lead = self.simulation.table.sample_lead
        try:
            self.bridge = SocketcandBridge(self.simulation.channel, can_port, bus_name=SOCKETCAND_BUS)
        except Exception:
            self.simulation.close()
            raise

    def client_station(self) -> dict[str, Any]:
        """The station file a client uses: the simulated one, minus ``[simulation]``, on the bridge."""
        with Path(self.station.source).open("rb") as handle:
            data = tomllib.load(handle)
        data.pop("simulation", None)
        data["can"] = {"interface": "socketcand", "channel": SOCKETCAND_BUS,
                       "bitrate": data.get("can", {}).get("bitrate", 1_000_000),
                       "options": {"host": "127.0.0.1", "port": self.bridge.port}}
        data.setdefault("unit", {})["port"] = self.simulation.unit_url
        if self.simulation.served.supply is not None:  # the simulated SCPI supply, reached as an instrument
            data.setdefault("power", {})["resource"] = self.simulation.served.supply.resource
        header = data.setdefault("station", {})
        header["name"] = f"{header.get('name', 'sim')}-served"
        header["description"] = f"served by `bench sim serve` from {self.station.source}"
        return data

    def write_client_station(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(to_toml(self.client_station()))

    def close(self) -> None:
        self.bridge.close()
        self.simulation.close()


def to_toml(data: dict[str, Any]) -> str:
    """TOML text of a station's plain data (tables, strings, numbers, booleans, lists)."""
    lines: list[str] = []
    _table(lines, data, [])
    return "\n".join(lines).strip() + "\n"


def _table(lines: list[str], data: dict[str, Any], path: list[str]) -> None:
    scalars = {k: v for k, v in data.items() if not isinstance(v, dict)}
    if path and scalars:
        lines.append(f"\n[{'.'.join(path)}]")
    for key, value in scalars.items():
        lines.append(f"{key} = {_value(value)}")
    for key, value in data.items():
        if isinstance(value, dict):
            _table(lines, value, [*path, key])


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")
