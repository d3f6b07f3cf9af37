"""CiA 402 drives as their vendors ship them: a canopen ``LocalNode`` loaded from the vendor's published EDS
(``fixtures/drives/``), nothing added, so an SDO for any object the EDS lacks is aborted as by the real drive;
the vendor's units (stated nowhere in these files: their manuals' internal units) and default PDO mapping.

The motion (profile position, profile velocity, homing, quick stop, the consumer heartbeat) is the standard's,
as ``standard_drive.StandardDrive`` steps it on the drive's own clock; nothing comes from our simulated drive.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass, field
from pathlib import Path

import can
import canopen
from canopen.objectdictionary import ODArray, ODRecord
from canopen.objectdictionary.datatypes import INTEGER_TYPES

from bench.station import REPO_ROOT

from standard_drive import StandardDrive
from turntable_helpers import edited_station, master_table

DRIVES = REPO_ROOT / "fixtures" / "drives"


@dataclass(frozen=True)
class Vendor:
    """A vendor's drive: its EDS, the station keys its manual gives, its units as user units per count."""

    eds: Path
    keys: str = ""
    """Station lines for each axis (units the EDS does not state, the mapping)."""
    scales: tuple[float, float, float] = (1.0, 1.0, 1.0)
    static: bool = False
    turntable: str = ""
    """Lines for [turntable] (what the drive lacks that the station must allow)."""
    options: dict = field(default_factory=dict)
    replace: dict = field(default_factory=dict)
    """Station lines replaced for this drive (its encoder, a window and rates its units can hold)."""
    rate_deg_s: float = 20.0
    """A rate its velocity unit commands exactly."""


TECHNOSOFT = Vendor(
    DRIVES / "technosoft_isd860.eds",
    # Technosoft internal units: velocity in increments per slow-loop period (1 ms) x 2^16, acceleration in
    # increments per period^2 x 2^16; the EDS states neither
    'velocity_unit = "0.0152587890625 increments/s"\nacceleration_unit = "15.2587890625 increments/s^2"\n',
    (1.0, 65.536, 0.065536), turntable='drive_supervision_mode = "if_supported"\n')
ROS_INDUSTRIAL = Vendor(DRIVES / "cia402_slave.eds", 'pdo_mapping = "static"\nvelocity_unit = "increments/s"\n',
                        static=True, turntable='drive_supervision_mode = "if_supported"\n')
FAULHABER = Vendor(
    DRIVES / "faulhaber_mcdc3006.eds",
    # its manual: velocity in rpm, acceleration in 1/s^2 (the EDS states neither); 2048 increments per revolution
    # (0x608F, read-only), so a coarser window, a homing rate of whole rpm and an acceleration of whole 1/s^2
    'velocity_unit = "rpm"\nacceleration_unit = "rev/s^2"\n', (1.0, 60.0 / 2048, 1.0 / 2048),
    turntable='drive_supervision_mode = "if_supported"\n',
    replace={"counts_per_rev = 8388608": "counts_per_rev = 2048", "position_window_arcsec = 2.0": "position_window_arcsec = 900.0",
             "homing_rate_deg_s = 10.0": "homing_rate_deg_s = 6.0", "max_accel_deg_s2 = 120.0": "max_accel_deg_s2 = 720.0",
             "following_error_window_deg = 0.05": "following_error_window_deg = 1.0"},
    rate_deg_s=30.0)
SCHUNK = Vendor(DRIVES / "schunk.eds", 'velocity_unit = "increments/s"\n',
                turntable='drive_supervision_mode = "if_supported"\n')


def powered_up(eds: Path, node_id: int) -> canopen.ObjectDictionary:
    """The EDS's dictionary as a powered drive holds it: an object the file leaves without a default value holds 0
    (a real drive has a value in every object it has; the EDS only lists what it has)."""
    od = canopen.import_od(str(eds), node_id)
    for obj in od.values():
        for var in (obj.values() if isinstance(obj, (ODRecord, ODArray)) else [obj]):
            if var.default is None and var.data_type in INTEGER_TYPES:
                var.default = 0
    return od


def vendor_station(tmp_path: Path, vendor: Vendor, keys: str | None = None, turntable: str | None = None,
                   replace: dict[str, str] | None = None):
    """The shipped simulated station's axes on ``vendor``'s drives (a hardware station: [simulation] dropped)."""
    lines = f'eds = "{vendor.eds}"\n' + (vendor.keys if keys is None else keys)
    edits = {f"node_id = {k}\n": f"node_id = {k}\n{lines}" for k in (1, 2, 3)}
    edits["heartbeat_period_ms = 100"] = "heartbeat_period_ms = 1000"  # LocalNode heartbeats slip on a loaded host
    edits["[turntable]\n"] = "[turntable]\n" + (vendor.turntable if turntable is None else turntable)
    return edited_station(tmp_path, replace={**edits, **vendor.replace, **(replace or {})})


def open_vendor_bench(tmp_path: Path, vendor: Vendor, station=None, start: bool = True, **drive_options):
    """Three of ``vendor``'s drives and the bench's master on a fresh virtual bus."""
    station = station or vendor_station(tmp_path, vendor)
    bus_kwargs = {"interface": "virtual", "channel": f"vendor-{uuid.uuid4().hex[:8]}", "ignore_config": True}
    network = canopen.Network(can.Bus(**bus_kwargs))
    network.NOTIFIER_CYCLE = 0.05
    drives = {axis.name: StandardDrive(network, axis.node_id, od=powered_up(vendor.eds, axis.node_id),
                                       static_pdo=vendor.static, scales=vendor.scales, velocity_stated=False,
                                       optional=(), **{**vendor.options, **drive_options})
              for axis in station.axes}
    network.connect()
    table = master_table(station, tmp_path, network, bus_kwargs, start)
    return table, drives, network
