"""A programmable power supply over SCPI through pyvisa (pyvisa-py backend: no vendor VISA needed).

The command strings are station keys (supplies differ): ``select_command`` (channel), ``off_command``,
``on_command``. After each command the supply is asked ``*OPC?`` (the command is done) and
``SYST:ERR?`` (it was understood): a supply that answers with an error, or not within
``timeout_s``, is a :class:`PowerError` naming the command, not a silent success.
"""

from __future__ import annotations

import time

import pyvisa

from bench.power.base import PowerCycle, PowerError, SwitchedOff, wall
from bench.unit_interface.config import PowerConfig


class ScpiSupply:
    name = "scpi"

    def __init__(self, config: PowerConfig, *, backend: str = "@py") -> None:
        self.config = config
        try:
            self._rm = pyvisa.ResourceManager(backend)
            self._inst = self._rm.open_resource(config.resource, read_termination="\n", write_termination="\n",
                                                timeout=round(config.timeout_s * 1000))
            self.identity = self._inst.query("*IDN?").strip()
        except (pyvisa.Error, OSError, ValueError) as exc:
            raise PowerError(f"the power supply {config.resource!r} did not answer *IDN?: {exc}") from None

    @property
    def description(self) -> str:
        """What a report names: the instrument, where it is and which output feeds the unit."""
        return f"SCPI supply {self.identity} at {self.config.resource}, channel {self.config.channel}"

    def send(self, command: str) -> None:
        """One command, confirmed by *OPC? and an empty error queue."""
        try:
            self._inst.write(command)
            done = self._inst.query("*OPC?").strip()
            error = self._inst.query("SYST:ERR?").strip()
        except (pyvisa.Error, OSError) as exc:
            raise PowerError(f"the power supply {self.config.resource!r} failed on {command!r}: {exc}") from None
        if done not in ("1", "+1"):
            raise PowerError(f"the power supply answered *OPC? with {done!r} after {command!r}")
        code = error.split(",", 1)[0].strip()
        if code not in ("0", "+0"):
            raise PowerError(f"the power supply refused {command!r}: {error}")

    def _switch(self, command: str) -> None:
        c = self.config
        if c.select_command:
            self.send(c.select_command.format(channel=c.channel))
        self.send(command.format(channel=c.channel))

    def cycle(self, switched_off: SwitchedOff = lambda earliest_on: None) -> PowerCycle:
        self._switch(self.config.off_command)
        off_at = wall()
        switched_off(off_at + self.config.off_s)
        time.sleep(self.config.off_s)
        self._switch(self.config.on_command)
        return PowerCycle(self.name, off_at, wall())

    def close(self) -> None:
        try:
            self._inst.close()
            self._rm.close()
        except (pyvisa.Error, OSError):
            pass
