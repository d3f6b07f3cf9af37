"""What every unit driver offers a procedure, whatever the protocol: the abstract base of the unit drivers.

As python-can's ``BusABC`` is what every interface implements, :class:`UnitDriverABC` is what the
binary SG driver and the NMEA-only driver implement; :func:`bench.unit_drivers.registry.open_unit` returns one.
A driver that cannot do something raises :class:`bench.unit_interface.capabilities.MissingCapability`, and says
beforehand in ``capabilities`` what it can do.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable
from typing import Any


class UnitDriverABC(ABC):
    """One unit on one serial line, open between ``open()`` and ``shutdown()``."""

    protocol: str
    """The station file's ``[unit] protocol`` this driver speaks."""
    capabilities: frozenset[str]
    """What it can do (:class:`bench.unit_interface.capabilities.Capability` names)."""
    power: Any = None
    """The power source that switches the unit (None: it restarts on command, or not at all)."""

    # -- the line (bench.sgunit.link.SerialLink implements these) ------------------------------
    @abstractmethod
    def open(self) -> Any:
        """Open the port and start reading; returns the driver."""

    @abstractmethod
    def shutdown(self) -> None:
        """Close the port and whatever the driver owns (a power source)."""

    @abstractmethod
    def check(self) -> None:
        """Raise the line's fault, if it has one."""

    @abstractmethod
    def subscribe(self, types: Iterable[type] | None = None, maxsize: int = 100_000) -> Any:
        """A queue of the unit's messages of ``types`` from now on (a context manager)."""

    @abstractmethod
    def add_listener(self, callback: Callable[[Any], None]) -> None:
        """``callback(message)`` on the reader thread for every message."""

    @abstractmethod
    def add_fault_listener(self, callback: Callable[[Any], None]) -> None:
        """``callback(error)`` once, when the line fails."""

    # -- the unit ------------------------------------------------------------------------
    @abstractmethod
    def identity(self) -> Any:
        """Serial number, model, firmware (:class:`bench.sgunit.messages.Identity`)."""

    @abstractmethod
    def ensure_streaming(self, wait_s: float = 1.0) -> None:
        """Have the unit send its output (a unit that sends nothing by default is told to)."""

    @abstractmethod
    def catch_up(self) -> float:
        """The unit time of the newest output read, once the reader has caught up with the line."""

    @abstractmethod
    def set_output(self, attitude_rate_hz: int = 0, raw_rate_hz: int = 0, nmea_rate_hz: int = 0) -> None:
        """The output rates, in Hz (0: off)."""

    @abstractmethod
    def restart(self) -> None:
        """Restart the unit (by command or a power cycle); returns once its output is back."""

    @abstractmethod
    def start_alignment(self) -> None:
        """A new alignment without a restart."""

    @abstractmethod
    def read_calibration(self) -> Any:
        """The unit's coefficients (:class:`bench.sgunit.messages.Calibration`)."""

    @abstractmethod
    def write_calibration(self, calibration: Any) -> None:
        """Load coefficients into the unit's working memory."""

    @abstractmethod
    def store_calibration(self) -> None:
        """Keep the working coefficients over a power cycle."""
