"""``bench simulate``: the unit model alone on a base at rest (or tumbling), no bench hardware."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from bench.config import ConfigError
from bench.station.open import simulation_commands

AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate", help="run the unit model through alignment and operational mode at a fixed attitude",
        description="Run a unit definition's full alignment and then its operational mode at a true "
                    "attitude on a static base; print the mean outputs and errors over the last "
                    "--average seconds.")
    parser.add_argument("--unit", required=True, help="unit definition TOML (fixtures/units/)")
    parser.add_argument("--heading", type=float, default=0.0, help="true heading, deg (clockwise from north)")
    parser.add_argument("--pitch", type=float, default=0.0, help="true pitch, deg (nose up positive)")
    parser.add_argument("--roll", type=float, default=0.0, help="true roll, deg (right side down positive)")
    parser.add_argument("--latitude", type=float, default=51.53, help="site latitude, deg")
    parser.add_argument("--gravity", type=float, default=9.80665, help="local gravity, m/s^2")
    parser.add_argument("--duration", type=float, help="unit seconds to run (default: alignment + --average)")
    parser.add_argument("--average", type=float, default=60.0, help="averaging window at the end, s")
    parser.add_argument("--seed", type=int, default=0, help="seed of the unit's random errors")
    parser.add_argument("--tumble-axis", choices=sorted(AXES), help="tumble about this body axis in the operational mode")
    parser.add_argument("--tumble-rate", type=float, default=10.0, help="tumbling rate, deg/s")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    sim = simulation_commands()
    definition = sim.load_unit(args.unit)
    _check(args, sim.alignment_seconds(definition))
    tumble = sim.Tumble(AXES[args.tumble_axis], math.radians(args.tumble_rate)) if args.tumble_axis else None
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
    if not -90.0 <= args.pitch <= 90.0:
        raise ConfigError("--pitch", "", "a pitch in [-90, 90] deg", args.pitch)
    if not -90.0 < args.latitude < 90.0:
        raise ConfigError("--latitude", "", "a latitude in (-90, 90) deg (heading is undefined at the poles)",
                          args.latitude)
    if args.gravity <= 0.0:
        raise ConfigError("--gravity", "", "a positive gravity in m/s^2", args.gravity)
    if args.seed < 0:
        raise ConfigError("--seed", "", "a non-negative integer", args.seed)
    if args.average <= 0.0:
        raise ConfigError("--average", "", "a positive averaging time in s", args.average)
    duration = aligned_at + args.average if args.duration is None else args.duration
    if duration < aligned_at + args.average:
        raise ConfigError("--duration", "", f"at least the alignment ({aligned_at:g} s) plus --average "
                          f"({args.average:g} s)", args.duration)
