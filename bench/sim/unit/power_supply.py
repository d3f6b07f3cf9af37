"""A simulated programmable power supply: a real TCP server on 127.0.0.1 speaking SCPI, as a raw-socket
instrument does (pyvisa-py's ``TCPIP0::127.0.0.1::PORT::SOCKET`` resource reaches it like hardware).

It knows the common subset (IEEE 488.2 and SCPI-99 short and long forms): ``*IDN?``, ``*OPC?``,
``*RST``, ``*CLS``, ``SYSTem:ERRor?``, ``INSTrument:NSELect n`` / ``INSTrument[:SELect] OUTn``,
``OUTPut[:STATe] ON|OFF|1|0 [,(@n)]``, ``OUTPut[:STATe]?``, ``VOLTage v``, ``CURRent a``,
``MEASure:VOLTage?``. Anything else queues error -113 "Undefined header"; a bad value -224
"Illegal parameter value"; the queue is read with SYST:ERR? ('0,"No error"' when empty).
``on_output(channel, on)`` is the wire to the simulated unit's power input.
"""

from __future__ import annotations

import re
import socket
import threading
from collections.abc import Callable

IDENTITY = "BENCH-SIM,PSU-2,SIM0001,1.0"
_HEADERS = {
    "OUTPUT": re.compile(r"OUTP(UT)?(:STAT(E)?)?"),
    "NSEL": re.compile(r"INST(RUMENT)?:NSEL(ECT)?"),
    "SELECT": re.compile(r"INST(RUMENT)?(:SEL(ECT)?)?"),
    "ERROR": re.compile(r"SYST(EM)?:ERR(OR)?(:NEXT)?"),
    "VOLTAGE": re.compile(r"(SOUR(CE)?:)?VOLT(AGE)?(:LEV(EL)?)?(:IMM(EDIATE)?)?(:AMPL(ITUDE)?)?"),
    "CURRENT": re.compile(r"(SOUR(CE)?:)?CURR(ENT)?(:LEV(EL)?)?(:IMM(EDIATE)?)?(:AMPL(ITUDE)?)?"),
    "MEASURE": re.compile(r"MEAS(URE)?(:SCAL(AR)?)?:VOLT(AGE)?(:DC)?"),
}


class SimulatedScpiSupply:
    def __init__(self, on_output: Callable[[int, bool], None], *, channels: int = 2, port: int = 0) -> None:
        self.on_output = on_output
        self.channels = channels
        self.output = {n: True for n in range(1, channels + 1)}
        """Output state per channel: on at start (the unit is powered when the station comes up)."""
        self.voltage = {n: 24.0 for n in range(1, channels + 1)}
        self.current = {n: 1.0 for n in range(1, channels + 1)}
        self.selected = 1
        self.errors: list[str] = []
        self.log: list[str] = []
        """Every command line received (for tests and the record)."""
        self._listener = socket.create_server(("127.0.0.1", port))
        self._listener.settimeout(0.1)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="sim-scpi-supply", daemon=True)

    @property
    def resource(self) -> str:
        return f"TCPIP0::127.0.0.1::{self._listener.getsockname()[1]}::SOCKET"

    def start(self) -> str:
        self._thread.start()
        return self.resource

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._listener.close()

    def __enter__(self) -> SimulatedScpiSupply:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = self._listener.accept()
            except (TimeoutError, socket.timeout):
                continue
            except OSError:
                return
            with conn:
                conn.settimeout(0.1)
                self._session(conn)

    def _session(self, conn: socket.socket) -> None:
        buffer = b""
        while not self._stop.is_set():
            try:
                data = conn.recv(4096)
            except (TimeoutError, socket.timeout):
                continue
            except OSError:
                return
            if not data:
                return
            buffer += data
            while b"\n" in buffer:
                line, buffer = buffer.split(b"\n", 1)
                for command in line.decode("ascii", "replace").strip().split(";"):
                    reply = self.execute(command.strip())
                    if reply is not None:
                        try:
                            conn.sendall(reply.encode("ascii") + b"\n")
                        except OSError:
                            return

    def execute(self, command: str) -> str | None:
        """One SCPI command; the reply of a query, None for a command."""
        if not command:
            return None
        self.log.append(command)
        header, _, argument = command.partition(" ")
        header, argument = header.upper(), argument.strip()
        query = header.endswith("?")
        header = header.rstrip("?")
        if header == "*IDN" and query:
            return IDENTITY
        if header == "*OPC" and query:
            return "1"
        if header in ("*RST", "*CLS") and not query:
            if header == "*RST":
                for n in self.output:
                    self._switch(n, False)
            self.errors.clear()
            return None
        kind = next((name for name, pattern in _HEADERS.items() if pattern.fullmatch(header)), None)
        if kind == "ERROR" and query:
            return self.errors.pop(0) if self.errors else '0,"No error"'
        if kind == "OUTPUT":
            return self._output_command(argument, query)
        if kind == "NSEL" and not query:
            return self._select(argument)
        if kind == "SELECT" and not query and argument.upper().startswith("OUT"):
            return self._select(argument[3:])
        if kind in ("VOLTAGE", "CURRENT"):
            table = self.voltage if kind == "VOLTAGE" else self.current
            if query:
                return f"{table[self.selected]:.3f}"
            try:
                table[self.selected] = float(argument)
            except ValueError:
                self.errors.append('-224,"Illegal parameter value"')
            return None
        if kind == "MEASURE" and query:
            return f"{self.voltage[self.selected] if self.output[self.selected] else 0.0:.3f}"
        self.errors.append('-113,"Undefined header"')
        return "" if query else None

    def _select(self, argument: str) -> None:
        try:
            channel = int(argument)
        except ValueError:
            channel = 0
        if channel in self.output:
            self.selected = channel
        else:
            self.errors.append('-224,"Illegal parameter value"')

    def _output_command(self, argument: str, query: bool) -> str | None:
        state, _, channels = argument.partition(",")
        targets = [self.selected]
        if channels.strip():
            match = re.fullmatch(r"\(@(\d+)\)", channels.strip())
            if match is None or int(match[1]) not in self.output:
                self.errors.append('-224,"Illegal parameter value"')
                return "" if query else None
            targets = [int(match[1])]
        if query:
            return "1" if self.output[targets[0]] else "0"
        value = {"ON": True, "1": True, "OFF": False, "0": False}.get(state.strip().upper())
        if value is None:
            self.errors.append('-224,"Illegal parameter value"')
            return None
        for channel in targets:
            self._switch(channel, value)
        return None

    def _switch(self, channel: int, on: bool) -> None:
        if self.output[channel] != on:
            self.output[channel] = on
            self.on_output(channel, on)
