"""The operator switches the unit's power: the bench asks, the operator confirms, the off time is recorded.

``ask(text)`` is a front end's: :func:`console_ask` for the CLI (a prompt on the terminal, Enter to
confirm, anything else beginning with ``n`` or ``a`` to abort), a dialog in the GUI. It returns
True once the operator has done what it says, False to decline (the campaign stops unfinished).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TextIO

from bench.power.base import PowerCycle, PowerError, wall
from bench.units.config import PowerConfig

OFF_TEXT = "Switch the unit OFF now, then confirm."
ON_TEXT = "Keep it off for at least {off_s:g} s, switch the unit ON, then confirm."

Ask = Callable[[str], bool]


class OperatorPower:
    name = "operator"

    def __init__(self, config: PowerConfig, ask: Ask) -> None:
        self.config = config
        self.ask = ask

    def cycle(self) -> PowerCycle:
        if not self.ask(OFF_TEXT):
            raise PowerError("the operator declined to switch the unit off")
        off_at = wall()
        while True:
            if not self.ask(ON_TEXT.format(off_s=self.config.off_s)):
                raise PowerError("the operator declined to switch the unit on")
            on_at = wall()
            if on_at - off_at >= self.config.off_s:
                return PowerCycle(self.name, off_at, on_at)
            self.ask(f"The unit was off for {on_at - off_at:.1f} s only: switch it OFF again, then confirm.")
            off_at = wall()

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
