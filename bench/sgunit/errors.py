"""Errors of the unit link, each with a message an operator can act on."""

from __future__ import annotations

from bench.errors import BenchError
from bench.sgunit.messages import NakReason


class UnitError(BenchError, RuntimeError):
    """Anything that went wrong talking to the SG unit."""


class UnitDisconnected(UnitError):
    """The port went away (cable pulled, unit powered off, pty closed)."""


class UnitRecordingFailed(UnitError):
    """The unit's raw bytes could not be written (a full disk): the campaign stops, the cause the disk's."""


class UnitSilent(UnitError):
    """The port is open but the unit stopped sending."""


class UnitTimeout(UnitError):
    """A command got neither ACK nor NAK in time."""


class UnitRefused(UnitError):
    """The unit answered a command with NAK."""

    def __init__(self, command: str, reason: int) -> None:
        self.reason = reason
        name = NakReason(reason).name if reason in NakReason._value2member_map_ else f"code {reason}"
        super().__init__(f"unit refused {command}: {name}")
