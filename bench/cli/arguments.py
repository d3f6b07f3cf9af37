"""What every sub-command shares: one error form (``bench: error: …``, exit 2), defaults shown in
``--help``, number types that refuse NaN, infinities and values out of range at parse time, and path
types that refuse an empty name, a directory where a file is meant, or an output nowhere writable
before anything runs."""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

from bench.errors import BenchError
from bench.outcome import ExitCode

ERROR_PREFIX = "bench: error:"


class UsageError(BenchError):
    """A command line argparse refuses: the one error line, no usage block (``--help`` has that)."""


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
        command = self.prog.removeprefix("bench").strip()
        raise UsageError(f"{command + ': ' if command else ''}{message}")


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


def path_argument(kind: str) -> Callable[[str], Path]:
    """An argparse type: a path that is not empty (``Path("")`` would be the working directory)."""

    def parse(text: str) -> Path:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}")
        return Path(text)

    parse.__name__ = "path"
    return parse


def input_file(kind: str) -> Callable[[str], Path]:
    """An argparse type: an existing file that is not a directory."""

    def parse(text: str) -> Path:
        path = path_argument(kind)(text)
        if not path.exists():
            raise argparse.ArgumentTypeError(f"expected an existing {kind}, got {text!r} (no such file)")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r} (a directory)")
        return path

    parse.__name__ = "file"
    return parse


def input_directory(kind: str) -> Callable[[str], Path]:
    """An argparse type: an existing directory."""

    def parse(text: str) -> Path:
        path = path_argument(kind)(text)
        if not path.is_dir():
            what = "not a directory" if path.exists() else "no such directory"
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r} ({what})")
        return path

    parse.__name__ = "directory"
    return parse


def output_file(kind: str, suffixes: tuple[str, ...] = ()) -> Callable[[str], Path]:
    """An argparse type: a file to write, not a directory, with a suffix of ``suffixes`` (if given), in a
    directory where files can be created (tried now, so a read-only place is refused before any work)."""

    def parse(text: str) -> Path:
        path = path_argument(kind)(text)
        if suffixes and path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"expected {kind} ending {' or '.join(suffixes)}, got {text!r}")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r} (a directory)")
        _writable_place(path.parent, kind, text)
        return path

    parse.__name__ = "file"
    return parse


def output_directory(kind: str) -> Callable[[str], Path]:
    """An argparse type: a directory to create or fill, not an existing file, under a writable directory."""

    def parse(text: str) -> Path:
        path = path_argument(kind)(text)
        if path.exists() and not path.is_dir():
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r} (an existing file)")
        _writable_place(path if path.is_dir() else path.parent, kind, text)
        return path

    parse.__name__ = "directory"
    return parse


def _writable_place(folder: Path, kind: str, text: str) -> None:
    """Refuse ``folder`` (or, for one still to be made, its nearest existing ancestor) unless a file can be
    created in it: a temporary file made and removed at once, the one test that also holds for root."""
    existing = folder if str(folder) else Path(".")
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r} ({existing} is a file, not a directory)")
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise argparse.ArgumentTypeError(f"expected {kind} in a writable place, got {text!r} (cannot create a file "
                                         f"in {existing}: {reason})") from None


def nonblank(kind: str) -> Callable[[str], str]:
    """An argparse type: a word that is not empty or only spaces (an empty name would mean "all" or "none")."""

    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}")
        return text

    parse.__name__ = "text"
    return parse
