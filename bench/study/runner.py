"""A study: N simulated campaigns of one procedure, one per seed, on a Dask cluster, resumable.

Each seed is one full campaign (``bench.campaign.runner.run_campaign``, its record kept) on a copy
of the station file whose ``[simulation] seed`` is the study's seed, so the simulated unit draws
its own noise and turn-on biases; with a population, the unit file is the population's member of
that number. The study directory holds ``study.json`` (what was asked) and ``seed-NNNN/`` per
seed; a seed's ``summary.json`` is written last, atomically, so a seed with it is finished and
kept on resume, and a seed without it is run again from scratch.

The simulated unit's memory is chosen through an environment variable, so a worker runs one
campaign at a time (a lock; start workers with one thread each to use every core).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import threading
import time
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

import can

from bench.campaign.runner import load_procedure, run_campaign
from bench.checked_toml import ConfigError
from bench.parameters import parse_assignments
from bench.outcome import Outcome
from bench.sgunit.errors import UnitError
from bench.sim.station import NVM_DIRECTORY_ENV
from bench.sim.unit.definition import load_unit
from bench.station import load_station
from bench.study import noise_free
from bench.study.population import load_population
from bench.study.truth import truth
from bench.turntable import TurntableFault

SUMMARY = "summary.json"
SPEC = "study.json"
TRUTHS = "truths"
"""The study folder's subfolder of each unit's truth (one file a unit serial), computed once."""
_ONE_CAMPAIGN_AT_A_TIME = threading.Lock()


@dataclass(frozen=True)
class StudySpec:
    """What a study runs; stored in its directory so a resumed study runs the same thing."""

    procedure: str
    station: str
    seeds: int
    assignments: list[str] = field(default_factory=list)
    sim_unit: str | None = None
    population: str | None = None
    noise_runs: int = 40
    """Power-ons of the unit model that measure the noise part of each unit's true run-to-run sigma."""

    def check(self) -> None:
        """Every input checked before a worker starts (a ConfigError names file and key)."""
        if (self.sim_unit is None) == (self.population is None):
            raise ConfigError("command line", "--sim-unit/--population", "exactly one of them")
        if self.noise_runs != 0 and self.noise_runs < 2:
            raise ConfigError("command line", "--noise-runs", "0 (no noise term) or at least 2", self.noise_runs)
        if self.seeds < 1:
            raise ConfigError("command line", "--seeds", "a positive number of campaigns", self.seeds)
        station = load_station(Path(self.station))
        if station.simulation is None:
            raise ConfigError(self.station, "simulation", "a simulated station (a study runs simulated campaigns)")
        module = load_procedure(self.procedure)
        module.PARAMETERS.resolve(parse_assignments(list(self.assignments)))
        if self.sim_unit is not None:
            load_unit(self.sim_unit)
        else:
            load_population(self.population)


def seed_directory(directory: Path, seed: int) -> Path:
    return directory / f"seed-{seed:04d}"


def station_with_seed(station: Path, seed: int, path: Path) -> Path:
    """A copy of the station file whose ``[simulation] seed`` is ``seed`` (checked by the loader)."""
    lines = station.read_text().splitlines()
    section, out, placed = None, [], False
    for line in lines:
        header = re.match(r"\s*\[([^\]]+)\]", line)
        if header:
            if section == "simulation" and not placed:
                out.append(f"seed = {seed}")
                placed = True
            section = header.group(1).strip()
        if section == "simulation" and re.match(r"\s*seed\s*=", line):
            line, placed = f"seed = {seed}", True
        out.append(line)
    if section == "simulation" and not placed:
        out.append(f"seed = {seed}")
    path.write_text(f"# {station} with the study's seed {seed}\n" + "\n".join(out) + "\n")
    if load_station(path).simulation.seed != seed:
        raise ConfigError(station, "simulation.seed", "a station file whose seed a study can set")
    return path


def run_seed(spec: StudySpec, directory: str, seed: int) -> dict[str, Any]:
    """One campaign of the study (runs on a worker) and its summary.

    A finished campaign's summary is also written to seed-NNNN/summary.json (kept on resume); one
    that could not finish (a fault, an engine error) is reported but not written, so a resumed
    study runs that seed again.
    """
    folder = seed_directory(Path(directory), seed)
    if (folder / SUMMARY).exists():
        return json.loads((folder / SUMMARY).read_text())
    with _ONE_CAMPAIGN_AT_A_TIME:
        shutil.rmtree(folder, ignore_errors=True)  # an unfinished attempt: start the seed anew
        folder.mkdir(parents=True)
        if spec.population is not None:
            unit_path = folder / "unit.toml"
            definition = load_population(spec.population).write_member(seed, unit_path)
        else:
            unit_path = Path(spec.sim_unit)
            definition = load_unit(unit_path)
        station_path = station_with_seed(Path(spec.station), seed, folder / "station.toml")
        summary: dict[str, Any] = {"seed": seed, "unit_serial": definition.serial, "exit_code": 2,
                                   "verdict": Outcome.UNFINISHED, "results": None, "detail": "", "unit_seconds": 0.0,
                                   "wall_seconds": 0.0, "record": str(folder / "record"),
                                   "truth": _truth(spec, station_path, unit_path, definition, Path(directory))}
        previous = os.environ.get(NVM_DIRECTORY_ENV)
        os.environ[NVM_DIRECTORY_ENV] = str(folder / "sim-nvm")  # a fresh memory: no coefficients stored
        start = time.perf_counter()
        try:
            outcome = run_campaign(spec.procedure, station_path, sim_unit=unit_path, assignments=spec.assignments,
                                   out=folder / "record", history=folder / "history.sqlite")
            summary.update(exit_code=outcome.exit_code, verdict=(outcome.results or {}).get("verdict", Outcome.UNFINISHED),
                           results=outcome.results, detail=outcome.detail, unit_seconds=outcome.unit_seconds)
        except (UnitError, TurntableFault, can.CanError, OSError) as exc:
            summary["detail"] = f"{type(exc).__name__}: {exc}"
        finally:
            summary["wall_seconds"] = time.perf_counter() - start
            if previous is None:
                os.environ.pop(NVM_DIRECTORY_ENV, None)
            else:
                os.environ[NVM_DIRECTORY_ENV] = previous
        if summary["results"] is not None:
            partial = folder / (SUMMARY + ".part")
            partial.write_text(json.dumps(summary, indent=2, default=float))
            partial.replace(folder / SUMMARY)
        return summary


def _truth(spec: StudySpec, station_path: Path, unit_path: Path, definition, directory: Path  # noqa: ANN001
           ) -> dict[str, Any] | None:
    """The unit's true state against the procedure's limits, when the procedure has both parts: the unit's, not
    the seed's. Its noise runs draw from a seed of the unit's own (its serial), its static error is that of a
    noise-free campaign of the unit in the procedure's mode (bench/study/noise_free.py; the equations' value
    beside it as ``static_model_deg``), so every seed of one unit has the same truth, computed once per unit
    (kept in the study folder's ``truths/``)."""
    kept = directory / TRUTHS / f"{definition.serial}.json"
    if kept.exists():
        return json.loads(kept.read_text())
    module = load_procedure(spec.procedure)
    p = module.PARAMETERS.resolve(parse_assignments(list(spec.assignments)))
    static, run = getattr(p, "static", None), getattr(p, "run_to_run", None)  # an acceptance's two parts
    if static is None or run is None:
        return None
    positions = load_procedure("static_characteristic").positions(static)
    site = load_station(station_path).site
    t = truth(definition, site, positions, static.mode, (run.outer_deg, run.middle_deg, run.inner_deg),
              static.limit_deg, run.limit_sigma_deg, settle_s=run.settle_s, average_s=run.average_s,
              noise_runs=spec.noise_runs, seed=zlib.crc32(definition.serial.encode()))
    own = [a.split(".", 1)[1] for a in spec.assignments if a.startswith("static.")]
    static_deg = noise_free.static_error_deg(station_path, unit_path, own,
                                             kept.with_suffix(f".{os.getpid()}.campaign"))
    found = {**asdict(t), "static_max_abs_heading_error_deg": static_deg,
             "static_model_deg": t.static_max_abs_heading_error_deg,
             "good": static_deg <= static.limit_deg and t.run_to_run_sigma_heading_deg <= run.limit_sigma_deg}
    kept.parent.mkdir(parents=True, exist_ok=True)
    partial = kept.with_suffix(f".{os.getpid()}.part")
    partial.write_text(json.dumps(found))
    partial.replace(kept)
    return json.loads(kept.read_text())


_OPTION = {"procedure": "procedure", "station": "--station", "assignments": "--param", "sim_unit": "--sim-unit",
           "population": "--population", "noise_runs": "--noise-runs"}
"""The command line's name of each field of a study's spec, to say in its words what differs."""


def _shown(value: Any) -> str:
    if isinstance(value, list):
        return " ".join(map(str, value)) if value else "(none)"
    return "(none)" if value is None else str(value)


def prepare(spec: StudySpec, directory: Path) -> list[int]:
    """Check the spec against a study already in ``directory`` (resume) and say which seeds remain."""
    spec.check()
    directory.mkdir(parents=True, exist_ok=True)
    stored = directory / SPEC
    if stored.exists():
        before = json.loads(stored.read_text())
        mine = asdict(spec)
        different = [k for k, v in mine.items() if k != "seeds" and before.get(k) != v]
        if different:
            held = ", ".join(f"{_OPTION[k]} {_shown(before.get(k))}" for k in different)
            asked = ", ".join(f"{_OPTION[k]} {_shown(mine[k])}" for k in different)
            raise ConfigError(stored, "", f"the same study to resume the one in {directory}: it was started with "
                              f"{held}, this command asks for {asked} (give --out DIR for a new study, or the same "
                              f"options to go on with this one)")
    stored.write_text(json.dumps(asdict(spec), indent=2))
    return [s for s in range(spec.seeds) if not (seed_directory(directory, s) / SUMMARY).exists()]


def run_study(spec: StudySpec, directory: Path, *, scheduler: str | None = None, workers: int = 2,
              progress: Callable[[int, int], None] | None = None) -> list[dict[str, Any]]:
    """Run the seeds not yet finished on Dask (a LocalCluster of ``workers`` processes, or the scheduler
    at ``scheduler``); return every seed's summary in seed order. ``progress(done, total)`` after each."""
    from distributed import Client, LocalCluster, as_completed

    directory = directory.resolve()
    spec = StudySpec(**{**asdict(spec), "station": str(Path(spec.station).resolve()),
                        "sim_unit": spec.sim_unit and str(Path(spec.sim_unit).resolve()),
                        "population": spec.population and str(Path(spec.population).resolve())})
    todo = prepare(spec, directory)
    done = spec.seeds - len(todo)
    summaries = {s: json.loads((seed_directory(directory, s) / SUMMARY).read_text())
                 for s in range(spec.seeds) if s not in todo}
    if progress:
        progress(done, spec.seeds)
    if todo:
        # this machine only: every socket on 127.0.0.1, the scheduler's HTTP routes on a free port, no dashboard
        cluster = None if scheduler else LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                      host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                                      scheduler_kwargs={"dashboard": False})
        try:
            with Client(scheduler or cluster) as client:
                futures = [client.submit(run_seed, spec, str(directory), s, key=f"study-seed-{s}-{directory.name}",
                                         pure=False) for s in todo]
                for future in as_completed(futures):
                    summary = future.result()
                    summaries[summary["seed"]] = summary
                    done += 1
                    if progress:
                        progress(done, spec.seeds)
        finally:
            if cluster is not None:
                cluster.close()
    return [summaries[s] for s in range(spec.seeds)]


def load_summaries(directory: Path) -> list[dict[str, Any]]:
    """The finished seeds' summaries of the study in ``directory``, in seed order."""
    return [json.loads(p.read_text()) for p in sorted(directory.glob(f"seed-*/{SUMMARY}"))]
