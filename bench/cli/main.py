"""``bench`` entry point: dispatches to the sub-command modules, turns bad input into exit 2.

Every front-end error has one form, ``bench: error: …`` on stderr with exit status 2: bad options
(argparse, without its usage block), bad files and parameters (ConfigError), a path the system refuses
(the path and the cause), and a port or bus that cannot be opened.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import logging
import os
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path
from collections.abc import Sequence

import can

from bench import __version__
from bench.cli.arguments import BenchParser, fail
from bench.errors import error_text
from bench.errors import BenchError
from bench.outcome import ExitCode

# Sub-command modules under bench.cli; each defines add_parser(subparsers) and run(args) -> int.
COMMANDS = ("simulate", "unit", "table", "sim", "run", "history", "report", "approve", "gui", "study", "procedures")


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser; given the command line, only the sub-command it names is imported (some import the report
    renderer or the unit model, seconds of start-up that ``bench --version`` or ``bench table`` should not pay)."""
    parser = BenchParser(prog="bench", description="Strapdown gyrocompass test-and-calibration bench.")
    parser.add_argument("--version", action="version", version=f"bench {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    first = next((a for a in argv or () if not a.startswith("-")), None)
    if argv and argv[0] == "--version":
        wanted: Sequence[str] = ()
    elif first in COMMANDS:
        wanted = (first,)
    else:  # `bench`, `bench --help`, a misspelt command: every command, for the listing
        wanted = COMMANDS
    for name in wanted:
        module = importlib.import_module(f"bench.cli.{name}")
        module.add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    # python-can's socketcand client warns whenever a TCP read splits a frame (no data is lost): noise on a
    # station served by `bench sim serve`; and it logs a failed receive with a traceback, which the master
    # reports once as a latched fault
    logging.getLogger("can.interfaces.socketcand.socketcand").setLevel(logging.CRITICAL)
    # scipy warns whenever ZYX Euler angles are taken at pitch ±90° (a calibration's position): the bench's
    # reference there is the rotation itself, its heading and roll a convention, nothing for an operator to act on
    warnings.filterwarnings("ignore", message="Gimbal lock detected", category=UserWarning)
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser(argv).parse_args(argv)
        return int(args.run(args))
    except BrokenPipeError:  # `bench … | head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0
    except OSError as exc:
        return fail(os_error_text(exc))
    except (BenchError, can.CanError) as exc:
        return fail(error_text(exc))
    except KeyboardInterrupt:
        print("bench: interrupted", file=sys.stderr)
        return ExitCode.UNFINISHED
    except Exception as exc:  # a bug or an unforeseen fault: one line for the user, the trace kept in a file
        print(f"bench: error: {type(exc).__name__}: {exc} (details in {_keep_trace(exc)})", file=sys.stderr)
        return ExitCode.UNFINISHED


def os_error_text(exc: OSError) -> str:
    """An OS error with the path it concerns first and its cause in words (``[Errno N]`` once at most)."""
    if exc.filename is None or exc.strerror is None:
        return error_text(exc)
    other = f" -> {exc.filename2}" if exc.filename2 else ""
    name = errno.errorcode.get(exc.errno or 0, "")
    return f"{exc.filename}{other}: {exc.strerror.lower()}{f' ({name})' if name else ''}"


def _keep_trace(exc: BaseException) -> Path:
    """The traceback of an unexpected error, in a file a maintainer can ask for (never on the terminal)."""
    folder = Path(tempfile.gettempdir()) / "bench-errors"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{time.strftime('%Y%m%dT%H%M%S')}-{os.getpid()}.txt"
    path.write_text("".join(traceback.format_exception(exc)))
    return path


if __name__ == "__main__":
    sys.exit(main())
