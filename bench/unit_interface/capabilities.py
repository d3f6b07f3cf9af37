"""What a unit driver can do, and the refusal of a procedure that needs what the unit lacks.

A procedure declares ``REQUIRES`` (a set of capability names); the campaign runner calls
:func:`require` with the driver's ``capabilities`` before anything moves, so an NMEA-only unit is
refused calibration with a message naming the missing capability and the procedure that would do.
"""

from __future__ import annotations

from collections.abc import Iterable

from bench.checked_toml import ConfigError


class Capability:
    """The names (plain strings, so a procedure script needs no import)."""

    IDENTITY_FROM_UNIT = "identity_from_unit"
    """Serial, model, firmware are read from the unit (else taken from the station file)."""
    RESTART_COMMAND = "restart_command"
    """The unit restarts on a command (else: power cycle by a supply or the operator)."""
    POWER_CYCLE = "power_cycle"
    """The unit can be power-cycled: by command, by a programmable supply or by the operator."""
    RAW_DATA = "raw_data"
    """Gyro and accelerometer increments (calibration, noise)."""
    CALIBRATION = "calibration"
    """Coefficients read, written and stored."""
    ATTITUDE = "attitude"
    """Heading with pitch and roll (error inversion from attitude)."""
    ATTITUDE_RATE = "attitude_rate"
    """The attitude output rate is set by command (dynamic tests at the sample rate)."""
    ALIGNMENT_COMMAND = "alignment_command"
    """A new alignment on command, without a power cycle."""

    ALL = frozenset({IDENTITY_FROM_UNIT, RESTART_COMMAND, POWER_CYCLE, RAW_DATA, CALIBRATION, ATTITUDE,
                     ATTITUDE_RATE, ALIGNMENT_COMMAND})


ALTERNATIVES = {
    Capability.RAW_DATA: "static_characteristic or run_to_run (attitude output only), error inversion from attitude",
    Capability.CALIBRATION: "static_characteristic, then error inversion from attitude (the coefficients cannot be "
                            "written to this unit)",
    Capability.POWER_CYCLE: "static_characteristic (one power-on); configure a [power] source for run_to_run",
    Capability.RESTART_COMMAND: "run_to_run with a [power] source (SCPI supply or operator)",
    Capability.ATTITUDE: "static_characteristic on heading alone",
    Capability.ATTITUDE_RATE: "tests at the unit's own output rate",
    Capability.IDENTITY_FROM_UNIT: "any procedure, with the identity from the station file",
    Capability.ALIGNMENT_COMMAND: "a power cycle before each alignment",
}
"""What would do instead of a procedure that needs the capability (named in the refusal)."""


class MissingCapability(ConfigError):
    """A procedure (or a command) needs what the unit's driver cannot do."""

    def __init__(self, procedure: str, missing: Iterable[str], driver: str) -> None:
        self.missing = sorted(missing)
        self.procedure = procedure
        instead = "; ".join(f"without {name}: {ALTERNATIVES.get(name, 'none known')}" for name in self.missing)
        super().__init__(f"procedure {procedure}", "unit capabilities",
                         f"a unit with {', '.join(self.missing)} (the {driver} driver has none of it); "
                         f"would do instead: {instead}")


def require(capabilities: Iterable[str], needed: Iterable[str], procedure: str, driver: str = "unit's") -> None:
    """Raise :class:`MissingCapability` naming every capability in ``needed`` that ``capabilities`` lacks."""
    unknown = set(needed) - Capability.ALL
    if unknown:
        raise ConfigError(f"procedure {procedure}", "REQUIRES", f"capability names from {sorted(Capability.ALL)}",
                          sorted(unknown))
    missing = set(needed) - set(capabilities)
    if missing:
        raise MissingCapability(procedure, missing, driver)
