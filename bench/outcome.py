"""A verdict as a value, not a string (OpenHTF's ``Outcome``): what a measurement, a section or a campaign came to.

A :class:`str` enum, so a record written with it keeps the very strings it always had (``"PASS"`` in
``results.json``, the history, the report) and a record read back compares equal to the members.
"""

from __future__ import annotations

from enum import IntEnum, StrEnum


class Outcome(StrEnum):
    PASS = "PASS"
    FAIL = "FAIL"
    INFO = "INFO"
    """Measured and recorded, not judged (no limit)."""
    UNFINISHED = "UNFINISHED"
    """A campaign that ended on a fault or an abort: no verdict (docs/faults.md)."""


JUDGED = (Outcome.PASS, Outcome.FAIL)
"""The verdicts of a judged measurement or section."""
CAMPAIGN_VERDICTS = (Outcome.PASS, Outcome.FAIL, Outcome.UNFINISHED)
"""What a campaign in the history can have come to."""


class ExitCode(IntEnum):
    """What every ``bench`` command exits with, decided here only."""

    OK = 0
    """Done as asked; a campaign that passed."""
    FAILED = 1
    """A finished campaign that failed; a control chart in alarm."""
    UNFINISHED = 2
    """Bad input (one ``bench: error:`` line), a fault or an abort: nothing was judged."""


EXIT_CODES = {Outcome.PASS: ExitCode.OK, Outcome.FAIL: ExitCode.FAILED, Outcome.UNFINISHED: ExitCode.UNFINISHED}
"""A campaign's exit code by its verdict."""
