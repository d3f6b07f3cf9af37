"""What a front end says when a station's CAN interface cannot open: the bus, the channel, the likely
cause and what to try, instead of a bare ``[Errno 97] Address family not supported by protocol``."""

from __future__ import annotations

import errno

from bench.errors import error_text
from bench.station import Station

CAN_FAILURE = "cannot open CAN interface"
"""How every such message begins (a front end recognises it)."""

_CAUSES = {
    errno.EAFNOSUPPORT: "no SocketCAN in this kernel (load it: modprobe can can_raw; a container may not offer it)",
    errno.ENODEV: "no such CAN interface (wrong channel in the station file, or the adapter is not plugged in)",
    errno.ENETDOWN: "the interface is down (ip link set {channel} up type can bitrate {bitrate})",
    errno.EPERM: "not permitted (run as a user allowed to open raw CAN sockets)",
    errno.EACCES: "not permitted (run as a user allowed to open raw CAN sockets)",
    errno.ECONNREFUSED: "nothing listens there (is `bench sim serve` running?)",
}


def can_open_failure(station: Station, exc: BaseException) -> str:
    """One sentence: which bus and channel could not open, why (as far as the error tells), the raw error."""
    code = getattr(exc, "errno", None) or getattr(exc.__cause__, "errno", None) or 0  # the OS error under a CanError
    cause = _CAUSES.get(code, "")
    if not cause and isinstance(exc, (ImportError, ModuleNotFoundError)):
        cause = "the interface's driver library is not installed"
    cause = cause.format(channel=station.can.channel, bitrate=station.can.bitrate)
    return (f"{CAN_FAILURE} {station.can.interface!r} channel {station.can.channel!r} "
            f"({station.source}): {cause + '; ' if cause else ''}{error_text(exc)}")
