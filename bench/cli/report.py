"""``bench report DIR``: regenerate a campaign's acceptance report from its record directory alone."""

from __future__ import annotations

import argparse
import sys

from bench.cli.arguments import input_directory

from bench.records.integrity import check_reportable


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("report", help="render report.html and report.pdf from a campaign record")
    parser.add_argument("record", type=input_directory("a campaign record directory"), metavar="DIR",
                        help="campaign record directory (holds results.json)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """An unfinished record, or one changed since its campaign wrote it, is refused naming what differs."""
    for problem in check_reportable(args.record):
        print(f"bench report: warning: {problem}", file=sys.stderr)
    # imported here: WeasyPrint and matplotlib take a second to load, which no other command should pay
    from bench.reports import render_report

    html, pdf = render_report(args.record)
    print(html)
    print(pdf)
    return 0
