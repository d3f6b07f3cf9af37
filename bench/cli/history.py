"""``bench history``: the campaigns run on this bench, with their verdicts and key figures."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path

from bench.campaign.runner import HISTORY
from bench.records.history import History


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("history", help="list the campaigns from reports/history.sqlite")
    parser.add_argument("--json", action="store_true", help="one JSON list")
    parser.add_argument("--history", type=Path, default=HISTORY, help="campaign history database (SQLite)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    entries = History(args.history).entries()
    if args.json:
        print(json.dumps([asdict(e) for e in entries], indent=2))
        return 0
    for e in entries:
        figures = "  ".join(f"{k} {v:.4f}" for k, v in e.key_figures.items())
        print(f"{e.started}  {e.unit_serial:<20} {e.procedure:<22} {e.verdict:<10} {figures}  {e.record_path}")
    if not entries:
        print("no campaigns yet")
    return 0
