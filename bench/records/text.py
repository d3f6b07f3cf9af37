"""Identity strings between the bench and what reads it: refused at input when they hold control characters,
shown escaped on a terminal, written into CSV so that no spreadsheet takes them for a formula.

A unit's serial comes from the unit (untrusted), an operator's name from the command line: an ESC sequence
reaches the terminal as a command to it, a newline forges a line of output, a NUL cut ``A\\0B`` to ``A``, and a
cell beginning ``=``, ``+``, ``-`` or ``@`` is run by a spreadsheet (OWASP "CSV injection").
"""

from __future__ import annotations

from bench.checked_toml import ConfigError

FORMULA_START = ("=", "+", "-", "@", "\t", "\r")
"""What a spreadsheet takes as the start of a formula (OWASP): such a cell is written with a leading '."""


def require_printable(value: str, source: str, key: str) -> str:
    """``value`` unchanged, or a ConfigError naming ``key`` when it holds a control or other non-printable
    character (shown escaped)."""
    if not value.isprintable():
        raise ConfigError(source, key, "printable text (no control characters)", shown(value))
    return value


def shown(text: str) -> str:
    """``text`` as a terminal may show it: every non-printable character escaped (``\\x1b``, ``\\n``, ``\\x00``)."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


def shown_lines(text: str) -> str:
    """Each line of ``text`` :func:`shown` (for a message whose own lines are meant)."""
    return "\n".join(shown(line) for line in text.split("\n"))


def csv_cell(value: object) -> object:
    """A text cell that a spreadsheet would run as a formula, quoted with a leading ``'``; numbers unchanged."""
    if isinstance(value, str) and value.startswith(FORMULA_START):
        return "'" + value
    return value


def require_printable_identity(identity: object, source: str) -> None:
    """A unit's IDENTITY (serial, model, firmware) refused before a record takes its name from it."""
    for key in ("serial_number", "model", "firmware"):
        require_printable(str(getattr(identity, key)), source, key)
