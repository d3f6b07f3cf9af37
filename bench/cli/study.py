"""``bench study PROCEDURE``: N simulated campaigns on Dask, their statistics and a study report."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from urllib.parse import urlsplit

from bench.cli.arguments import input_file, integer, output_directory
from bench.outcome import ExitCode, Outcome
from bench.station import DEFAULT_STATION, REPO_ROOT


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "study", help="Monte Carlo study of a procedure: N simulated campaigns on Dask",
        description="Run a procedure on the simulated station once per seed (0 .. N-1), each a full record, on a "
                    "Dask cluster (a LocalCluster here, or the scheduler given); finished seeds are kept, so the same "
                    "command again resumes. Writes study.html, study.png/.svg and statistics.json in the study folder.")
    parser.add_argument("procedure", help="procedure name (procedures/NAME.py) or a script path")
    units = parser.add_mutually_exclusive_group(required=True)
    units.add_argument("--sim-unit", type=input_file("a simulated unit definition (TOML)"),
                       help="one simulated unit file for every seed")
    units.add_argument("--population", type=input_file("a population file (TOML)"),
                       help="a population file: seed k runs member k")
    parser.add_argument("--seeds", type=integer(1, 100_000), required=True, help="number of campaigns (seeds 0 .. N-1)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="a procedure parameter")
    parser.add_argument("--station", type=input_file("a station file (TOML)"), default=DEFAULT_STATION,
                        help="simulated station file")
    parser.add_argument("--scheduler", metavar="ADDRESS", type=scheduler_address,
                        help="a running Dask scheduler (tcp://host:port); "
                        "default a LocalCluster on this machine")
    parser.add_argument("--workers", type=integer(1, 256), default=2, help="LocalCluster worker processes")
    parser.add_argument("--noise-runs", type=integer(0, 10_000), default=40,
                        help="power-ons of the unit model that measure the "
                        "noise part of each unit's true run-to-run sigma (default 40; 0 leaves it out)")
    parser.add_argument("--out", type=output_directory("a study folder"),
                        help="study folder (default reports/studies/PROCEDURE-UNIT)")
    parser.set_defaults(run=run)


SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss")


def scheduler_address(text: str) -> str:
    """An argparse type: a Dask scheduler's address, ``[tcp|tls|ws|wss://]HOST:PORT`` (what its log prints),
    checked here so a typo is one line, not a ValueError from deep in Dask."""
    schemes = ", ".join(SCHEDULER_SCHEMES)
    expected = f"a Dask scheduler address SCHEME://HOST:PORT (SCHEME one of {schemes}), got {text!r}"
    parts = urlsplit(text if "://" in text else f"tcp://{text}")
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme not in SCHEDULER_SCHEMES or not parts.hostname or port is None or port == 0 \
            or parts.path not in ("", "/") or parts.query or parts.fragment:
        raise argparse.ArgumentTypeError(f"expected {expected}")
    return text if "://" in text else f"tcp://{text}"


class StudyProgress:
    """A one-line progress bar of finished campaigns on a terminal, plain lines otherwise."""

    def __init__(self, stream) -> None:  # noqa: ANN001
        self.stream = stream
        self.tty = stream.isatty()
        self.start = time.monotonic()
        self.first: int | None = None

    def __call__(self, done: int, total: int) -> None:
        if self.first is None:
            self.first = done  # kept from an earlier run: no part of this run's pace
            if done:  # a resumed study (perhaps with more seeds than before): say why the count starts there
                self.stream.write(f"resuming: {done} of {total} campaigns already finished in this study folder\n")
        elapsed = time.monotonic() - self.start
        ran = done - self.first
        left = f"  about {elapsed / ran * (total - done) / 60:.0f} min left" if ran and done < total else ""
        filled = round(30 * done / total)
        line = f"[{'#' * filled}{'.' * (30 - filled)}] {done}/{total} campaigns, {elapsed / 60:.1f} min{left}"
        self.stream.write(("\r" + line + ("\n" if done == total else "")) if self.tty else line + "\n")
        self.stream.flush()


def run(args: argparse.Namespace) -> int:
    unit = args.sim_unit or args.population
    out = args.out or REPO_ROOT / "reports" / "studies" / f"{Path(args.procedure).stem}-{unit.stem}"
    from bench.study.report import write_report  # Dask, only for a study
    from bench.study.runner import StudySpec, run_study

    spec = StudySpec(args.procedure, str(args.station), args.seeds, list(args.param),
                     str(args.sim_unit) if args.sim_unit else None, str(args.population) if args.population else None,
                     args.noise_runs)
    summaries = run_study(spec, out, scheduler=args.scheduler, workers=args.workers, progress=StudyProgress(sys.stderr))
    report = write_report(out.resolve(), summaries)
    unfinished = [s["seed"] for s in summaries if s["results"] is None]
    passed = sum(s["verdict"] == Outcome.PASS for s in summaries)
    print(f"{passed}/{len(summaries) - len(unfinished)} passed  study {out}\n      report {report}")
    if unfinished:
        print(f"bench study: seeds {unfinished} did not finish; the same command runs them again", file=sys.stderr)
        return ExitCode.UNFINISHED
    return ExitCode.OK
