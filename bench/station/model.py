"""Typed, validated contents of a station file (radians and seconds inside)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from bench.physics.earth import Site
from bench.unit_interface.config import UnitConfig, UnitLink

AXIS_NAMES = ("outer", "middle", "inner")
"""Gimbal order: outer = heading (about z), middle = pitch (about y), inner = roll (about x)."""

ABORT_OPTIONS = {"fault": 1, "disable_voltage": 2, "quick_stop": 3}
"""CiA 402 abort connection option codes (0x6007) by the station key's name."""

QUICK_STOP_DECEL_FACTOR = 2.0
"""Quick-stop deceleration as a multiple of the axis's maximum acceleration (0x6085, written at connect)."""

FAULT_KINDS = ("emcy", "drive_fault", "heartbeat_loss", "following_error", "limit_switch",
               "sdo_timeout", "sdo_abort", "reboot")


@dataclass(frozen=True)
class CanConfig:
    """python-can arguments, passed explicitly so no ~/.canrc can redirect the bench."""

    interface: str
    channel: str
    bitrate: int
    options: dict[str, object] = field(default_factory=dict)

    def bus_kwargs(self) -> dict[str, object]:
        return {"interface": self.interface, "channel": self.channel, "bitrate": self.bitrate,
                "ignore_config": True, **self.options}


@dataclass(frozen=True)
class AxisConfig:
    """One CiA 402 axis: its node, its encoder and the soft limits the master enforces."""

    name: str
    node_id: int
    counts_per_rev: int
    continuous: bool
    travel: tuple[float, float] | None
    """(min, max) rad for a limited axis; None for continuous rotation."""
    max_rate: float
    max_accel: float
    max_jerk: float | None
    """rad/s^3 the drive's profile is jerk-limited to; None: no jerk limit configured."""
    position_window: float
    settle_time: float
    following_error_window: float
    following_error_timeout: float
    homing_method: int
    homing_rate: float
    home_offset: int | None = None
    """0x607C written at connect, counts; None: the drive's stored home offset is read and honoured."""
    pdo_mapping: str = "write"
    """"write": the bench writes its PDO mapping; "static": the drive's own mapping is read and verified."""
    eds: Path | None = None
    """The drive's EDS/DCF: with a static mapping, the mapping the drive must show."""
    positioning: str = "auto"
    """"modulo": the drive's modulo positioning (0x60F2, 0x607B); "relative": linear, targets relative to
    the actual position; "auto": modulo on a continuous axis whose drive has both objects, else relative."""
    interpolation_fifo: int | None = None
    """Set-points the drive's interpolated-position FIFO holds, from its manual, for a drive that does not state it
    in 0x60C4:1 (one that does is held to the smaller of the two); None: as the drive states."""
    position_unit: str | None = None
    """The drive's position unit for a drive that states it nowhere (``bench.station.unit_text``)."""
    velocity_unit: str | None = None
    """The drive's velocity unit ("rpm", "increments/s" ...) for a drive that states it nowhere: never guessed."""
    acceleration_unit: str | None = None
    """The drive's acceleration unit; None: as the drive states, else its velocity unit per second."""

    @property
    def rad_per_count(self) -> float:
        return 2.0 * np.pi / self.counts_per_rev


def interpolation_time_objects(period: float) -> tuple[int, int] | None:
    """CiA 402 0x60C2 (value, index) for an interpolation period of ``period`` s: the value an UNSIGNED8 times
    10^index s, in milliseconds where they hold it; None if no index does (a station file is refused for that)."""
    for index in (-3, -4, -2):
        value = period / 10.0 ** index
        if abs(value - round(value)) < 1e-6 and 1 <= round(value) <= 255:
            return round(value), index
    return None


@dataclass(frozen=True)
class TurntableConfig:
    sync_period: float
    """SYNC period, s: the station's time step and the drives' TPDO cycle."""
    heartbeat_period: float
    """Producer heartbeat period written to every drive, s."""
    silence_timeout: float
    """Wall-clock watchdog: no completed SYNC cycle for this long means the bus is dead, s."""
    sdo_timeout: float
    """Wall time an SDO response may take (a protocol time-out, like the drive's own), s."""
    axes: dict[str, AxisConfig]
    master_node_id: int = 127
    """Node id of the bench's own heartbeat (COB-ID 0x700 + id), which the drives consume."""
    master_heartbeat: float = 0.1
    """Period of the master's heartbeat, s."""
    drive_supervision: float = 1.0
    """Consumer heartbeat time written to every drive (0x1016), s; 0 turns drive-side supervision off."""
    abort_connection: int = 3
    """0x6007: what a drive does when the master's heartbeat stops (3 quick stop)."""
    supervision_required: bool = True
    """Refuse a drive without 0x1016/0x6007 (else run it unsupervised and say so)."""
    drive_time_stamps: bool = True
    """Map a drive's 0x1013 time stamp where it has one and take station time from it (checked to run)."""
    interpolation_period: float = 0.01
    """Interpolated position mode's period (0x60C2), s: the spacing of a trajectory's set-points, which the
    drives join by straight lines; at least one SYNC period."""


@dataclass(frozen=True)
class Installation:
    """Table base -> NED: azimuth of the table's zero from true north and two level errors."""

    azimuth_offset: float
    level_pitch: float
    level_roll: float
    u_azimuth: float
    """Standard uncertainties (k = 1), already converted from the certificate's statement."""
    u_level: float
    u_axis: float
    certificate: str = ""
    certificate_due: str = ""

    @property
    def euler(self) -> np.ndarray:
        """(azimuth offset, level pitch, level roll), rad: the ZYX Euler angles of base_to_ned."""
        return np.array([self.azimuth_offset, self.level_pitch, self.level_roll])

    def base_to_ned(self) -> Rotation:
        return Rotation.from_euler("ZYX", self.euler)


@dataclass(frozen=True)
class Mount:
    """Unit body -> inner platform: a nominal orientation and a small measured misalignment."""

    nominal: np.ndarray
    """ZYX Euler angles (rad) of the nominal body->platform rotation."""
    misalignment: np.ndarray
    """Small rotation vector (rad, platform axes) applied after the nominal mount."""
    u_misalignment: float
    lever_arm: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """The unit's accelerometers' reference point from the table's centre of rotation (where the three axes
    cross), m, inner platform axes: off the centre the table's motion gives the unit accelerations."""

    def body_to_platform(self) -> Rotation:
        return Rotation.from_rotvec(self.misalignment) * Rotation.from_euler("ZYX", self.nominal)


@dataclass(frozen=True)
class ScheduledFault:
    axis: str
    kind: str
    at: float
    """Station time of injection, s."""


@dataclass(frozen=True)
class Simulation:
    """What is true about a simulated station (the bench does not know it)."""

    unit: Path | None
    speed: float
    """Simulated seconds per wall second; 0 runs as fast as both sides go."""
    seed: int
    installation: Installation
    mount_misalignment: np.ndarray
    position_noise: float
    """Standard deviation of the encoder reading noise, rad."""
    servo_bandwidth: float
    """Servo loop natural frequency, Hz (sets the following error and settling)."""
    fault: ScheduledFault | None

    def true_mount(self, mount: Mount) -> Rotation:
        return Rotation.from_rotvec(self.mount_misalignment) * Rotation.from_euler("ZYX", mount.nominal)


SHEWHART, EWMA = "shewhart", "ewma"
CHART_METHODS = (SHEWHART, EWMA)
"""How a station's check-standard charts are drawn (:mod:`bench.history.control_chart` draws them)."""


@dataclass(frozen=True)
class ControlChartConfig:
    """``[control_chart]``: the check-standard units that watch this station (ISO/IEC 17025 7.7.1 intermediate
    checks) and how their charts are drawn. Every campaign on the station reports their state."""

    check_standards: tuple[str, ...] = ()
    """Serial numbers of the station's check-standard units."""
    method: str = EWMA
    """How their charts are drawn: one of :data:`CHART_METHODS`."""
    baseline: int = 10
    """Campaigns of a check standard that set its limits (phase I)."""


@dataclass(frozen=True)
class Station:
    name: str
    source: Path
    can: CanConfig
    turntable: TurntableConfig
    site: Site
    installation: Installation
    mount: Mount
    unit: UnitConfig
    simulation: Simulation | None
    lab: Path | None = None
    """The lab file ``[station] lab`` names (resolved, not yet read: :func:`bench.lab.lab_of`)."""
    history: str = ""
    """``[station] history``: the history database URL of this station ("" the lab's, else the default)."""
    control_chart: ControlChartConfig = field(default_factory=ControlChartConfig)

    @property
    def axes(self) -> list[AxisConfig]:
        return [self.turntable.axes[name] for name in AXIS_NAMES]
