"""The operator switches the unit's power: the bench asks, the operator confirms, the off time is recorded.

``ask(text)`` is a front end's: :func:`console_ask` for the CLI (a prompt on the terminal, Enter to
confirm, anything else beginning with ``n`` or ``a`` to abort), a dialog in the GUI. It returns
True once the operator has done what it says, False to decline (the campaign stops unfinished).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TextIO

from bench.power.base import PowerCycle, PowerError, SwitchedOff, wall
from bench.unit_interface.config import PowerConfig

OFF_TEXT = "Switch the unit OFF now, then confirm."
ON_TEXT = "Keep it off for at least {off_s:g} s, switch the unit ON, then confirm."

Ask = Callable[[str], bool]


class OperatorPower:
    """``switch(on)``, if given, is the switch the operator works (a simulated unit's power input): it is
    thrown at each confirmation, as the operator's hand would have thrown it just before."""

    name = "operator"

    def __init__(self, config: PowerConfig, ask: Ask, switch: Callable[[bool], None] | None = None) -> None:
        self.config = config
        self.ask = ask
        self.switch = switch or (lambda on: None)

    @property
    def description(self) -> str:
        return f"the operator, prompted (at least {self.config.off_s:g} s off)"

    def cycle(self, switched_off: SwitchedOff = lambda earliest_on: None) -> PowerCycle:
        """Off, at least ``off_s`` off (asked again if the operator was quicker), on; the off time recorded.
        The operator may switch on any time after confirming off: that is the earliest power-on told."""
        self._confirm(OFF_TEXT, False)
        off_at = wall()
        switched_off(off_at)
        while True:
            self._confirm(ON_TEXT.format(off_s=self.config.off_s), True)
            on_at = wall()
            if on_at - off_at >= self.config.off_s:
                return PowerCycle(self.name, off_at, on_at)
            self._confirm(f"The unit was off for {on_at - off_at:.1f} s only, less than {self.config.off_s:g} s: "
                          f"switch it OFF again, then confirm.", False)
            off_at = wall()
            switched_off(off_at)

    def _confirm(self, text: str, on: bool) -> None:
        if not self.ask(text):
            raise PowerError(f"the operator declined to switch the unit {'on' if on else 'off'}")
        self.switch(on)

    def close(self) -> None:
        pass


def console_ask(stdin: TextIO | None = None, stdout: TextIO | None = None) -> Ask:
    """A CLI prompt: Enter confirms, 'n' or 'a' (no, abort) declines."""
    def ask(text: str) -> bool:
        out = stdout or sys.stdout
        out.write(f"\n[power] {text} [Enter = done, n = abort] ")
        out.flush()
        line = (stdin or sys.stdin).readline()
        if not line:
            return False  # end of input: nobody is there to switch the power
        return not line.strip().lower().startswith(("n", "a"))

    return ask
