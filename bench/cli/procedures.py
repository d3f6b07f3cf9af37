"""``bench procedures [NAME]``: the procedure scripts and their parameters (units, defaults, limits, docs),
read from each script's PARAMETERS, so what is listed is what ``bench run --param`` accepts."""

from __future__ import annotations

import argparse
import json
import textwrap

from bench.cli.arguments import nonblank
from bench.parameters import Parameter
from bench.engine.procedure import known, load_procedure


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "procedures", help="list the procedures and their parameters",
        description="The procedure scripts of procedures/ (or one, NAME) with each parameter's type, default, "
                    "unit, limits and description; give a value with `bench run NAME --param NAME=VALUE`.")
    parser.add_argument("name", nargs="?", type=nonblank("a procedure name"), metavar="NAME",
                        help="one procedure (default: all)")
    parser.add_argument("--json", action="store_true", help="one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    names = [args.name] if args.name else known()
    described = {name: _describe(name) for name in names}
    if args.json:
        print(json.dumps(described, indent=2))
        return 0
    for name, d in described.items():
        print(f"{name}: {d['summary']}")
        if args.name:
            print(textwrap.indent(d["description"], "  "))
        for p in d["parameters"]:
            default = str(p["default"]).lower() if p["kind"] == "bool" else p["default"]
            print(f"  {p['name']:<20} {p['kind']:<5} default {default}{' ' + p['unit'] if p['unit'] else ''}"
                  f"; {p['accepts']}")
            if p["doc"]:
                print(textwrap.fill(p["doc"], width=100, initial_indent=" " * 4, subsequent_indent=" " * 4))
        print()
    print("give a value with: bench run PROCEDURE --param NAME=VALUE")
    return 0


def _describe(name: str) -> dict:
    module = load_procedure(name)
    doc = (module.__doc__ or "").strip()
    summary, _, rest = doc.partition("\n")
    return {"summary": summary.strip(), "description": rest.strip(),
            "parameters": [_parameter(p) for p in module.PARAMETERS]}


def _parameter(p: Parameter) -> dict:
    return {"name": p.name, "kind": p.kind.__name__, "default": p.default, "unit": p.unit, "minimum": p.minimum,
            "maximum": p.maximum, "choices": list(p.choices) if p.choices else None, "accepts": p.describe(),
            "doc": p.doc}
