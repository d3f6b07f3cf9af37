"""``bench simulate``: the unit model alone on a base at rest (or tumbling), no bench hardware."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from bench.cli.arguments import input_file, integer, number
from bench.checked_toml import ConfigError
from bench.sim import commands as sim

AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate", help="run the unit model through alignment and operational mode at a fixed attitude",
        description="Run a unit definition's full alignment and then its operational mode at a true "
                    "attitude on a static base; print the mean outputs and errors over the last "
                    "--average seconds.")
    parser.add_argument("--unit", required=True, type=input_file("a unit definition (TOML)"),
                        help="unit definition TOML (fixtures/units/)")
    parser.add_argument("--heading", type=number(-360.0, 360.0, unit="deg"), default=0.0,
                        help="true heading, deg (clockwise from north)")
    parser.add_argument("--pitch", type=number(-90.0, 90.0, unit="deg"), default=0.0,
                        help="true pitch, deg (nose up positive)")
    parser.add_argument("--roll", type=number(-180.0, 180.0, unit="deg"), default=0.0,
                        help="true roll, deg (right side down positive)")
    parser.add_argument("--latitude", type=number(-89.9, 89.9, unit="deg"), default=51.53,
                        help="site latitude, deg (heading is undefined at the poles)")
    parser.add_argument("--gravity", type=number(9.7, 9.9, unit="m/s^2"), default=9.80665,
                        help="local gravity, m/s^2")
    parser.add_argument("--duration", type=number(above=0.0, maximum=30 * 86400.0, unit="s"),
                        help="unit seconds to run (default: alignment + --average)")
    parser.add_argument("--average", type=number(above=0.0, maximum=86400.0, unit="s"), default=60.0,
                        help="averaging window at the end, s")
    parser.add_argument("--seed", type=integer(0), default=0, help="seed of the unit's random errors")
    parser.add_argument("--tumble-axis", choices=sorted(AXES),
                        help="tumble about this body axis in the operational mode (default: at rest)")
    parser.add_argument("--tumble-rate", type=number(-500.0, 500.0, unit="deg/s"),
                        help="tumbling rate with --tumble-axis, deg/s (default 10)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    definition = sim.load_unit(args.unit)
    _check(args, sim.alignment_seconds(definition))
    rate = 10.0 if args.tumble_rate is None else args.tumble_rate
    tumble = sim.Tumble(AXES[args.tumble_axis], math.radians(rate)) if args.tumble_axis else None
    result = sim.simulate(definition, math.radians(args.heading), math.radians(args.pitch), math.radians(args.roll),
                      math.radians(args.latitude), duration=args.duration, average=args.average,
                      seed=args.seed, gravity=args.gravity, tumble=tumble)
    values = result.as_dict()
    if args.json:
        print(json.dumps(values))
    else:
        width = max(len(k) for k in values)
        for key, value in values.items():
            print(f"{key:<{width}}  {value:.6f}" if isinstance(value, float) else f"{key:<{width}}  {value}")
    return 0


def _check(args: argparse.Namespace, aligned_at: float) -> None:
    """What the types cannot check alone (each number is already finite and within its range)."""
    if args.tumble_rate is not None and args.tumble_axis is None:
        raise ConfigError("command line", "--tumble-rate", "--tumble-axis x|y|z with it (a rate about no axis)",
                          args.tumble_rate)
    duration = aligned_at + args.average if args.duration is None else args.duration
    if duration < aligned_at + args.average:
        raise ConfigError("command line", "--duration", f"at least the alignment ({aligned_at:g} s) plus --average "
                          f"({args.average:g} s)", args.duration)
