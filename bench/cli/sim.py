"""``bench sim serve``: run a simulated station as its own process, for the CLI and GUI to connect to."""

from __future__ import annotations

import argparse
import json
import signal
import threading

from bench.cli.arguments import input_file, integer, number, output_file
from bench.checked_toml import ConfigError
from bench.station import DEFAULT_STATION, REPO_ROOT, load_station
from bench.sim import commands as sim


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("sim", help="simulated stations")
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    serve = actions.add_parser(
        "serve", help="serve a simulated station (CAN on 127.0.0.1, unit on a pty or socket) until interrupted",
        description="Run a simulated station in real time. Its CAN bus is served by a socketcand bridge on "
                    "127.0.0.1 and its unit on a pseudo-terminal or socket://127.0.0.1:PORT; a client station "
                    "file naming both is written, so `bench table|unit --station CLIENT_FILE` (and the GUI) "
                    "connect to it as to hardware.")
    serve.add_argument("--station", type=input_file("a station file (TOML)"), default=DEFAULT_STATION,
                       help="a station file with [simulation]")
    serve.add_argument("--sim-unit", type=input_file("a simulated unit definition (TOML)"),
                       help="simulated unit definition (overrides the station's)")
    serve.add_argument("--unit-transport", choices=("pty", "socket"), default="pty")
    serve.add_argument("--unit-port", type=integer(0, 65535), default=0,
                       help="TCP port for --unit-transport socket (0: any)")
    serve.add_argument("--can-port", type=integer(0, 65535), default=0,
                       help="TCP port of the socketcand bridge (0: any)")
    serve.add_argument("--write-station", type=output_file("a station file", (".toml",)),
                       default=REPO_ROOT / "reports" / "served-station.toml",
                       help="where to write the client station file")
    serve.add_argument("--memory", type=output_file("a memory file", (".json",)),
                       help="the simulated unit's non-volatile memory (JSON)")
    serve.add_argument("--seconds", type=number(above=0.0, maximum=366 * 86400.0, unit="s"),
                       help="stop after this many wall seconds (default: on Ctrl-C)")
    serve.set_defaults(run=run)
    reset = actions.add_parser(
        "reset", help="forget a simulated unit's stored coefficients (its memory in reports/sim-nvm/)",
        description="Delete a simulated unit's non-volatile memory, so that it powers on with the coefficients "
                    "of its definition file again (a degraded unit is degraded again). The memory is "
                    "reports/sim-nvm/<serial>.json, or the folder named by $BENCH_SIM_NVM.")
    reset.add_argument("--station", type=input_file("a station file (TOML)"), default=DEFAULT_STATION,
                       help="a station file with [simulation]")
    reset.add_argument("--sim-unit", type=input_file("a simulated unit definition (TOML)"),
                       help="simulated unit definition (default: the station's)")
    reset.add_argument("--all", action="store_true", help="every simulated unit's memory")
    reset.set_defaults(run=reset_memory)


def reset_memory(args: argparse.Namespace) -> int:
    if args.sim_unit is None:
        station = load_station(args.station)
        if station.simulation is None:
            raise ConfigError(args.station, "simulation", "a [simulation] section (this station drives hardware)")
    memory = sim.default_memory(sim.load_unit(args.sim_unit or station.simulation.unit))
    files = sorted(memory.parent.glob("*.json")) if args.all else [memory] if memory.exists() else []
    for path in files:
        path.unlink()
        print(f"removed {path}")
    if not files:
        print(f"nothing to reset: no stored coefficients in {memory.parent}")
    return 0


def run(args: argparse.Namespace) -> int:
    station = load_station(args.station)
    if station.simulation is None:
        raise ConfigError(args.station, "simulation", "a [simulation] section (this station drives hardware)")
    unit = sim.load_unit(args.sim_unit) if args.sim_unit else None
    served = sim.ServedStation(station, unit, unit_transport=args.unit_transport, unit_port=args.unit_port,
                           can_port=args.can_port, memory=args.memory)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    try:
        served.write_client_station(args.write_station)
        client = served.client_station()
        print(json.dumps({"station": str(args.write_station), "can": client["can"], "unit": client["unit"]}),
              flush=True)
        stop.wait(args.seconds)
    finally:
        served.close()
    return 0
