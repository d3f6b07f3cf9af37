"""Reading a station file into a :class:`Station`, refusing anything unclear.

Relative paths inside a station file (``[station] lab``, ``[simulation] unit``, a drive's ``eds``) are
resolved against the repository root, so every shipped station can name ``fixtures/...`` the same way and a
copy of a station file (a study's seed, a served station's client file) names the same files.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bench.checked_toml import Table, load_toml
from bench.physics.earth import STANDARD_GRAVITY
from bench.unit_interface.config import unit_link
from bench.station.unit_text import unit_text
from bench.station.model import (
    ABORT_OPTIONS, AXIS_NAMES, CHART_METHODS, EWMA, FAULT_KINDS, QUICK_STOP_DECEL_FACTOR, AxisConfig, CanConfig,
    ControlChartConfig, Installation, Mount, ScheduledFault, Simulation, Site, Station, TurntableConfig,
    interpolation_time_objects,
)

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_STATION = REPO_ROOT / "fixtures" / "stations" / "sim.toml"
"""The embedded default: an ideal simulated table."""

ARCSEC = math.radians(1.0 / 3600.0)
ARCMIN = math.radians(1.0 / 60.0)
INT32_SPAN = 2**31
HOMING_METHODS = (*range(1, 15), *range(17, 31), 33, 34, 35, 37)
"""The homing methods CiA 402 defines (15, 16, 31, 32 are reserved; 36 is not standard)."""

# How a certificate states a figure -> divisor that turns it into a standard uncertainty.
_STATEMENTS = ("bound", "standard", "expanded")


def load_station(path: str | Path) -> Station:
    """Parse and validate ``path``; every error names the file, the key and what was expected."""
    root = load_toml(path)
    header = root.table("station")
    name = header.str("name", Path(path).stem)
    header.str("description", "")
    lab = Path(header.str("lab")) if header.has("lab") else None  # read by bench.lab.lab_of, which checks it
    lab = lab if lab is None or lab.is_absolute() else REPO_ROOT / lab
    history = header.str("history", "")
    simulated = root.has("simulation")
    can = _can(root.table("can", required=True), simulated)
    turntable = _turntable(root.table("turntable", required=True))
    site = _site(root.table("site", required=True))
    installation = _installation(root.table("installation"))
    mount = _mount(root.table("mount"))
    unit = unit_link(root.table("unit"), root.table("power"), simulated)
    simulation = _simulation(root.table("simulation")) if simulated else None
    control_chart = _control_chart(root.table("control_chart"))
    root.close()
    return Station(name, Path(path), can, turntable, site, installation, mount, unit, simulation, lab, history,
                   control_chart)


def _can(table: Table, simulated: bool) -> CanConfig:
    interface = table.str("interface")
    if interface == "udp_multicast":
        raise table.error("interface", "a bus that stays on this machine or its CAN adapter "
                          "(udp_multicast can leave the host)", interface)
    if simulated and interface != "virtual":
        raise table.error("interface", "'virtual' for a simulated station", interface)
    channel = table.str("channel")
    bitrate = table.int("bitrate", 1_000_000, minimum=10_000, maximum=1_000_000)
    options_table = table.table("options")
    options: dict[str, object] = {}
    for key, value in options_table.data.items():
        if isinstance(value, bool):
            options[key] = options_table.bool(key)
        elif isinstance(value, int):
            options[key] = options_table.int(key)
        elif isinstance(value, float):
            options[key] = options_table.float(key)
        else:
            options[key] = options_table.str(key)
    return CanConfig(interface, channel, bitrate, options)


def _turntable(table: Table) -> TurntableConfig:
    sync_period = table.float("sync_period_ms", 10.0, minimum=1.0, maximum=100.0) / 1000.0
    heartbeat = table.float("heartbeat_period_ms", 100.0, minimum=10.0, maximum=5000.0) / 1000.0
    if heartbeat < 2.0 * sync_period:
        raise table.error("heartbeat_period_ms", "at least two SYNC periods", heartbeat * 1000.0)
    silence = table.float("silence_timeout_s", 2.0, minimum=0.1)
    sdo_timeout = table.float("sdo_timeout_ms", 1000.0, minimum=10.0, maximum=10000.0) / 1000.0
    axes = {name: _axis(table.table(name, required=True), name) for name in AXIS_NAMES}
    ids = [axis.node_id for axis in axes.values()]
    if len(set(ids)) != len(ids):
        raise table.error("inner.node_id", "three different node ids", ids)
    master_id = table.int("master_node_id", 127, minimum=1, maximum=127)
    if master_id in ids:
        raise table.error("master_node_id", f"a node id no drive uses (drives: {ids})", master_id)
    master_heartbeat = table.float("master_heartbeat_ms", 100.0, minimum=10.0, maximum=5000.0) / 1000.0
    supervision = table.float("drive_supervision_ms", 1000.0, minimum=0.0, maximum=65535.0) / 1000.0
    if 0 < supervision < 3.0 * master_heartbeat:
        raise table.error("drive_supervision_ms", "0 (off) or at least three master heartbeat periods",
                          supervision * 1000.0)
    abort = table.str("abort_connection", "quick_stop", choices=tuple(ABORT_OPTIONS))
    required = table.str("drive_supervision_mode", "required", choices=("required", "if_supported"))
    stamps = table.str("time_stamps", "drive", choices=("drive", "reception"))
    interpolation = _interpolation_period(table, sync_period)
    return TurntableConfig(sync_period, heartbeat, silence, sdo_timeout, axes, master_id, master_heartbeat,
                           supervision, ABORT_OPTIONS[abort], required == "required", stamps == "drive",
                           interpolation)


def _interpolation_period(table: Table, sync_period: float) -> float:
    """``interpolation_period_ms`` (default: the SYNC period), s: one the drives' 0x60C2 can hold and no shorter
    than a SYNC period (the master tops the buffers up once a sample). A SYNC period 0x60C2 cannot hold is no
    error here (a station may never run a trajectory): a trajectory is refused then, naming the key."""
    if not table.has("interpolation_period_ms"):
        return sync_period
    period = table.float("interpolation_period_ms", minimum=sync_period * 1000.0, maximum=255.0) / 1000.0
    if interpolation_time_objects(period) is None:
        raise table.error("interpolation_period_ms", "whole 0.1 ms up to 25.5 ms, or whole ms up to 255 ms "
                          "(what 0x60C2 holds)", period * 1000.0)
    return period


def _axis(table: Table, name: str) -> AxisConfig:
    node_id = table.int("node_id", minimum=1, maximum=127)
    counts = table.int("counts_per_rev", minimum=360, maximum=2**30)
    continuous = table.bool("continuous", False)
    travel: tuple[float, float] | None = None
    if continuous:
        if table.has("travel_deg"):
            raise table.error("travel_deg", "no travel limits on a continuous-rotation axis")
    else:
        low, high = table.vector("travel_deg", 2)
        span_deg = INT32_SPAN / counts * 360.0
        if not -span_deg < low < high < span_deg:
            raise table.error("travel_deg", f"[min, max] with min < max inside ±{span_deg:.6g} "
                              "(the INT32 position range)", [low, high])
        travel = (math.radians(low), math.radians(high))
    max_rate = math.radians(_drive_value(table, "max_rate_deg_s", counts / 360.0, "0x6081 profile velocity"))
    if max_rate / (2.0 * math.pi) * counts >= INT32_SPAN:
        raise table.error("max_rate_deg_s", "a rate whose counts/s fit in INT32", math.degrees(max_rate))
    max_accel = math.radians(_drive_value(table, "max_accel_deg_s2", QUICK_STOP_DECEL_FACTOR * counts / 360.0,
                                          f"0x6085 quick stop deceleration ({QUICK_STOP_DECEL_FACTOR:g}x it)"))
    max_jerk = None
    if table.has("max_jerk_deg_s3"):
        max_jerk = math.radians(_drive_value(table, "max_jerk_deg_s3", counts / 360.0, "0x60A4 profile jerk"))
    window = _drive_value(table, "position_window_arcsec", counts / 1296000.0, "0x6067 position window") * ARCSEC
    settle = table.float("settle_time_s", minimum=0.0, maximum=60.0)
    fe_window = math.radians(_drive_value(table, "following_error_window_deg", counts / 360.0,
                                          "0x6065 following error window"))
    fe_timeout = table.float("following_error_timeout_ms", 50.0, minimum=1.0, maximum=65535.0) / 1000.0
    homing_method = table.int("homing_method", 35)
    if homing_method not in HOMING_METHODS:
        raise table.error("homing_method", "a CiA 402 homing method: 1-14 (limit/home switch and index), "
                          "17-30 (switches alone), 33 or 34 (index pulse), 35 or 37 (current position)",
                          homing_method)
    homing_rate = math.radians(table.float("homing_rate_deg_s", 5.0, minimum=0.0, exclusive_minimum=True))
    if homing_rate > max_rate:
        raise table.error("homing_rate_deg_s", f"at most max_rate_deg_s ({math.degrees(max_rate)})",
                          math.degrees(homing_rate))
    home_offset = table.int("home_offset_counts", minimum=-INT32_SPAN, maximum=INT32_SPAN - 1) \
        if table.has("home_offset_counts") else None
    mapping = table.str("pdo_mapping", "write", choices=("write", "static"))
    eds = None
    if table.has("eds"):
        eds = Path(table.str("eds"))
        eds = eds if eds.is_absolute() else REPO_ROOT / eds
        if not eds.is_file():
            raise table.error("eds", "an EDS or DCF file of the drive", str(eds))
    positioning = table.str("positioning", "auto", choices=("auto", "modulo", "relative"))
    if positioning == "modulo" and not continuous:
        raise table.error("positioning", '"auto" or "relative" on a limited axis (modulo is for continuous '
                          "rotation)", positioning)
    fifo = table.int("interpolation_fifo", minimum=1, maximum=2**32 - 1) if table.has("interpolation_fifo") else None
    stated = {key: _unit(table, f"{key}_unit", key, counts) for key in ("position", "velocity", "acceleration")}
    return AxisConfig(name, node_id, counts, continuous, travel, max_rate, max_accel, max_jerk, window, settle,
                      fe_window, fe_timeout, homing_method, homing_rate, home_offset, mapping, eds, positioning, fifo,
                      stated["position"], stated["velocity"], stated["acceleration"])


def _unit(table: Table, key: str, quantity: str, counts_per_rev: int) -> str | None:
    """A drive unit the station states (checked to be one the master can convert), None if it states none."""
    if not table.has(key):
        return None
    text = table.str(key)
    try:
        unit_text(text, counts_per_rev, quantity)
    except ValueError as exc:
        raise table.error(key, str(exc), text) from None
    return text


PHYSICAL_LIMITS = {
    "max_rate_deg_s": (10_000.0, "beyond any turntable's motor: a slip of units"),
    "max_accel_deg_s2": (36_000.0, "100 rev/s^2, beyond any turntable carrying a unit: a slip of units"),
    "max_jerk_deg_s3": (3.6e6, "the largest acceleration in 10 ms: a slip of units"),
    "position_window_arcsec": (3600.0, "a degree: no position a calibration needs is that loose"),
    "following_error_window_deg": (180.0, "half a revolution"),
}
"""Largest value, in the station file's unit, of each key the master writes to a drive, and why."""

UNSIGNED32_MAX = 2**32 - 1


def _drive_value(table: Table, key: str, counts_per_unit: float, lands_in: str) -> float:
    """A positive value the master writes to a drive, bounded by physics (:data:`PHYSICAL_LIMITS`) and, in encoder
    counts (``counts_per_unit`` of the key's unit), by UNSIGNED32, the data type of the object it lands in: refused
    here, naming the key, instead of overflowing an SDO write after the first frames."""
    value = table.float(key, minimum=0.0, exclusive_minimum=True)
    if not value * counts_per_unit <= UNSIGNED32_MAX:
        largest = UNSIGNED32_MAX / counts_per_unit
        raise table.error(key, f"at most {largest:.6g}: in counts it lands in {lands_in}, an UNSIGNED32", value)
    limit, why = PHYSICAL_LIMITS[key]
    if value > limit:
        raise table.error(key, f"at most {limit:g} ({why})", value)
    return value


def _site(table: Table) -> Site:
    latitude = math.radians(table.float("latitude_deg", minimum=-90.0, maximum=90.0))
    gravity = table.float("gravity_m_s2", STANDARD_GRAVITY, minimum=9.7, maximum=9.9)
    return Site(latitude, gravity)


def _installation(table: Table) -> Installation:
    statement = table.str("uncertainty_statement", "bound", choices=_STATEMENTS)
    k = table.float("coverage_factor", 2.0, minimum=1.0, maximum=4.0)
    if statement != "expanded" and table.has("coverage_factor"):
        raise table.error("coverage_factor", "no coverage factor unless uncertainty_statement = 'expanded'")
    divisor = {"bound": math.sqrt(3.0), "standard": 1.0, "expanded": k}[statement]
    return Installation(
        *_installation_angles(table),
        u_azimuth=math.radians(table.float("azimuth_uncertainty_deg", 0.0, minimum=0.0)) / divisor,
        u_level=table.float("level_uncertainty_arcmin", 0.0, minimum=0.0) * ARCMIN / divisor,
        u_axis=table.float("axis_accuracy_arcsec", 0.0, minimum=0.0) * ARCSEC / divisor,
        certificate=table.str("certificate", ""),
        certificate_due=table.str("certificate_due", ""),
    )


def _installation_angles(table: Table) -> tuple[float, float, float]:
    """Azimuth offset and the two level errors (rad), read the same way in [installation] (what the lab
    measured) and in [simulation] (the truth a simulated table hides)."""
    return (math.radians(table.float("azimuth_offset_deg", 0.0, minimum=-180.0, maximum=180.0)),
            table.float("level_pitch_arcmin", 0.0, minimum=-600.0, maximum=600.0) * ARCMIN,
            table.float("level_roll_arcmin", 0.0, minimum=-600.0, maximum=600.0) * ARCMIN)


MAX_LEVER_ARM_M = 5.0
"""Largest lever arm component a station file may give, m: a unit on a turntable's platform, or on an arm
long enough for ISO 22090-1's 0.22 m/s² at its 6-15 s periods (more is a typing error, centimetres for metres)."""


def _mount(table: Table) -> Mount:
    nominal = np.radians(table.vector("nominal_deg", 3, [0.0, 0.0, 0.0]))
    misalignment = table.vector("misalignment_arcsec", 3, [0.0, 0.0, 0.0]) * ARCSEC
    u_mis = table.float("misalignment_uncertainty_arcsec", 0.0, minimum=0.0) * ARCSEC
    lever_arm = table.vector("lever_arm_m", 3, [0.0, 0.0, 0.0])
    if np.any(np.abs(lever_arm) > MAX_LEVER_ARM_M):
        raise table.error("lever_arm_m", f"[x, y, z] in metres, each within ±{MAX_LEVER_ARM_M:g} m (inner platform "
                                         f"axes, from the table's centre of rotation)", lever_arm.tolist())
    return Mount(nominal, misalignment, u_mis, lever_arm)


def _control_chart(table: Table) -> ControlChartConfig:
    serials = table.strings("check_standards", [])
    if any(not serial.strip() for serial in serials) or len(set(serials)) != len(serials):
        raise table.error("check_standards", "distinct, non-empty unit serial numbers", serials)
    return ControlChartConfig(tuple(serials), table.str("method", EWMA, choices=CHART_METHODS),
                              table.int("baseline", 10, minimum=2))


def _simulation(table: Table) -> Simulation:
    unit = None
    if table.has("unit"):
        unit_text = table.str("unit")
        # Existence is checked by the unit simulator that reads it, which names that file.
        unit = Path(unit_text) if Path(unit_text).is_absolute() else REPO_ROOT / unit_text
    true_installation = Installation(*_installation_angles(table), u_azimuth=0.0, u_level=0.0, u_axis=0.0)
    fault_table = table.table("fault")
    fault = None
    if fault_table.data:
        fault = ScheduledFault(fault_table.str("axis", choices=AXIS_NAMES),
                               fault_table.str("kind", choices=FAULT_KINDS),
                               fault_table.float("at_s", minimum=0.0))
    return Simulation(
        unit=unit,
        speed=table.float("speed", 0.0, minimum=0.0, maximum=100.0),
        seed=table.int("seed", 0, minimum=0),
        installation=true_installation,
        mount_misalignment=table.vector("mount_misalignment_arcsec", 3, [0.0, 0.0, 0.0]) * ARCSEC,
        position_noise=table.float("position_noise_arcsec", 0.3, minimum=0.0, maximum=100.0) * ARCSEC,
        servo_bandwidth=table.float("servo_bandwidth_hz", 15.0, minimum=1.0, maximum=100.0),
        fault=fault,
    )
