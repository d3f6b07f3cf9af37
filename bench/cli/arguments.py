"""What every sub-command shares: one error form (``bench: error: …``, exit 2), defaults shown in
``--help``, and number types that refuse NaN, infinities and values out of range at parse time."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from typing import NoReturn

from bench.outcome import ExitCode

ERROR_PREFIX = "bench: error:"


def fail(text: str) -> int:
    """Print the one front-end error form and give the exit status 2."""
    print(f"{ERROR_PREFIX} {text}", file=sys.stderr)
    return ExitCode.UNFINISHED


class DefaultsFormatter(argparse.HelpFormatter):
    """``--help`` shows each option's default, unless there is none or its help already says it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.default is None or action.default is False or action.default == argparse.SUPPRESS or "default" in text or not action.option_strings:
            return text
        return text + " (default: %(default)s)"


class BenchParser(argparse.ArgumentParser):
    """An argument parser whose usage errors read ``bench: error: …`` and whose help shows defaults."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", DefaultsFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        command = self.prog.removeprefix("bench").strip()
        self.exit(2, f"{ERROR_PREFIX} {command + ': ' if command else ''}{message}\n")


def number(minimum: float | None = None, maximum: float | None = None, *, above: float | None = None,
           unit: str = "") -> Callable[[str], float]:
    """An argparse type: a finite float within the limits (``above``: strictly greater than)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
        if not math.isfinite(value) or (minimum is not None and value < minimum) \
                or (maximum is not None and value > maximum) or (above is not None and value <= above):
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
        return value

    expected = "a finite number"
    low = f"({above:g}" if above is not None else f"[{minimum:g}" if minimum is not None else None
    if low is not None and maximum is not None:
        expected += f" in {low}, {maximum:g}]"
    elif low is not None:
        expected += (" > " if above is not None else " >= ") + low[1:]
    elif maximum is not None:
        expected += f" <= {maximum:g}"
    expected += f" {unit}" if unit else ""
    parse.__name__ = "number"
    return parse


def integer(minimum: int | None = None, maximum: int | None = None) -> Callable[[str], int]:
    """An argparse type: an integer within the limits."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer{limits}, got {text!r}") from None
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            raise argparse.ArgumentTypeError(f"expected an integer{limits}, got {text!r}")
        return value

    limits = "" if minimum is None and maximum is None else \
        f" >= {minimum}" if maximum is None else f" in [{minimum}, {maximum}]"
    parse.__name__ = "integer"
    return parse
