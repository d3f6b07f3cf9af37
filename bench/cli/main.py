"""``bench`` entry point: dispatches to the sub-command modules, turns bad input into exit 2.

Every front-end error has one form, ``bench: error: …`` on stderr with exit status 2: bad options
(argparse), bad files and parameters (ConfigError), and a port or bus that cannot be opened.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from collections.abc import Sequence

import can

from bench import __version__
from bench.cli.arguments import BenchParser, error_text, fail
from bench.config import ConfigError
from bench.sgunit.errors import UnitError

# Sub-command modules under bench.cli; each defines add_parser(subparsers) and run(args) -> int.
COMMANDS = ("simulate", "unit", "table", "sim", "run", "history", "report", "gui",
            "procedures")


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
    # python-can's socketcand client warns whenever a TCP read splits a frame (no data is lost):
    # noise on a station served by `bench sim serve`
    logging.getLogger("can.interfaces.socketcand.socketcand").setLevel(logging.ERROR)
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except BrokenPipeError:  # `bench … | head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0
    except (ConfigError, UnitError, can.CanError, OSError) as exc:
        return fail(error_text(exc))
    except KeyboardInterrupt:
        print("bench: interrupted", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
