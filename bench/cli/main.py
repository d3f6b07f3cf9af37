"""``bench`` entry point: dispatches to the sub-command modules, turns bad input into exit 2."""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence

from bench.config import ConfigError

# Sub-command modules under bench.cli; each defines add_parser(subparsers) and run(args) -> int.
COMMANDS = ("simulate", "unit", "table", "sim", "run", "history", "report", "gui", "study")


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
    except ConfigError as exc:
        print(f"bench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bench: interrupted", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
