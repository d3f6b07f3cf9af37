"""What makes a station file the same station for a resume: its meaning, not its name or its text.

A resume on a station whose installation, site, mount, drives, bus or simulation differ from the snapshot's
would join measurements of two stations into one result (an azimuth offset changed by 2° in a same-named file
once passed, and failed the campaign on the one position measured after it). Every field the station loader
produces is compared, except those that say where things are rather than what is measured: the file's own
path, the history and lab it reports to, the control-chart settings, the unit's port name and the CAN
interface's extra options (a port re-plugged, a served station restarted), and the simulation's pace.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import tempfile
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from bench.station import Station, load_station

NOT_MEANING = ("source", "history", "lab", "control_chart", "unit.port", "can.options", "simulation.speed")
"""Station fields (dotted) that do not change what the station measures."""


def started_station(text: str) -> Station:
    """The station a snapshot's text describes, read without writing into the record."""
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / "station.toml"
        copy.write_text(text)
        return load_station(copy)


def station_meaning(station: Station) -> dict[str, Any]:
    """Every measured field of ``station``, flattened to dotted names with JSON values (a file a field names,
    e.g. a drive's EDS, by its path and the digest of its bytes)."""
    flat: dict[str, Any] = {}
    _flatten(station, "", flat)
    return {k: v for k, v in flat.items() if not any(k == x or k.startswith(x + ".") for x in NOT_MEANING)}


def station_digest(station: Station) -> str:
    """SHA-256 of the station's meaning (recorded in the snapshot)."""
    return hashlib.sha256(json.dumps(station_meaning(station), sort_keys=True).encode()).hexdigest()


def station_differences(started: Station, given: Station) -> list[str]:
    """The fields in which ``given`` differs from the station a campaign started with, each named by its key in
    the station file where one matches (``installation.azimuth_offset_deg``), else by the loader's name."""
    a, b = station_meaning(started), station_meaning(given)
    fields = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
    keys = _file_keys(started) | _file_keys(given)
    return list(dict.fromkeys(_file_key(field, keys) for field in fields))


def _flatten(value: Any, prefix: str, out: dict[str, Any]) -> None:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            _flatten(getattr(value, f.name), f"{prefix}{f.name}.", out)
    elif isinstance(value, dict):
        for key, item in value.items():
            _flatten(item, f"{prefix}{key}.", out)
    else:
        out[prefix[:-1]] = _plain(value)


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, enum.Enum):
        return _plain(value.value)
    if isinstance(value, Path):
        return f"{value} sha256:{hashlib.sha256(value.read_bytes()).hexdigest()}" if value.is_file() else str(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def _file_keys(station: Station) -> set[str]:
    """The dotted keys of the station's file (empty when it cannot be read again)."""
    try:
        root = tomllib.loads(Path(station.source).read_text())
    except (OSError, ValueError):
        return set()
    keys: set[str] = set()

    def walk(table: dict[str, Any], prefix: str) -> None:
        for key, item in table.items():
            if isinstance(item, dict):
                walk(item, f"{prefix}{key}.")
            else:
                keys.add(f"{prefix}{key}")
    walk(root, "")
    return keys


def _file_key(field: str, keys: set[str]) -> str:
    """The file's key for a loader field: the same table (a top-level field is in ``[station]``), and a name that
    begins with the field's (the file states the unit: ``azimuth_offset`` is ``azimuth_offset_deg``)."""
    parts = field.split(".")
    table, name = parts[:-1] or ["station"], parts[-1]
    for same in (lambda k: k.split(".")[:-1] == table, lambda k: k.split(".")[0] == table[0]):
        matches = sorted(k for k in keys if same(k) and k.split(".")[-1].startswith(name))
        if len(matches) == 1:
            return matches[0]
    return field if len(parts) > 1 else f"station.{field}"
