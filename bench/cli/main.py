"""``bench`` entry point: dispatches to the sub-command modules, turns bad input into exit 2."""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path
from collections.abc import Sequence

from bench.errors import BenchError

# Sub-command modules under bench.cli; each defines add_parser(subparsers) and run(args) -> int.
COMMANDS = ("simulate", "unit", "table", "sim", "run", "history", "report", "gui", "approve")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench", description="Strapdown gyrocompass test-and-calibration bench.")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"bench.cli.{name}")
        module.add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    # python-can's socketcand client warns whenever a TCP read splits a frame (no data is lost):
    # noise on a station served by `bench sim serve`
    logging.getLogger("can.interfaces.socketcand.socketcand").setLevel(logging.ERROR)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except BenchError as exc:
        print(f"bench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bench: interrupted", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug or an unforeseen fault: one line for the user, the trace kept in a file
        print(f"bench: error: {type(exc).__name__}: {exc} (details in {_keep_trace(exc)})", file=sys.stderr)
        return 2


def _keep_trace(exc: BaseException) -> Path:
    """The traceback of an unexpected error, in a file a maintainer can ask for (never on the terminal)."""
    folder = Path(tempfile.gettempdir()) / "bench-errors"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{time.strftime('%Y%m%dT%H%M%S')}-{os.getpid()}.txt"
    path.write_text("".join(traceback.format_exception(exc)))
    return path


if __name__ == "__main__":
    sys.exit(main())
