"""``bench approve DIR --by NAME --role ROLE``: record an approval of a report and render its signed revision."""

from __future__ import annotations

import argparse
from bench.cli.arguments import input_directory


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("approve", help="approve a record's report: a signed new revision (report-rN)")
    parser.add_argument("record", type=input_directory("a campaign record directory"), metavar="DIR",
                        help="campaign record directory with its report")
    parser.add_argument("--by", required=True, metavar="NAME", help="who approves")
    parser.add_argument("--role", required=True, metavar="ROLE", help="in what role (e.g. quality manager)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.reports.approval import approve

    html, pdf = approve(args.record, args.by, args.role)
    print(html)
    print(pdf)
    return 0
