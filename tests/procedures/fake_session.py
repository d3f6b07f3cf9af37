"""A procedure run in-process against a scripted station (in the spirit of OpenHTF's ``patch_plugs``).

The real engine runs the real procedure script; only the station is scripted: the table reaches
every commanded angle at once, the unit answers ``average()`` from a script of its errors, and
unit time advances by what the procedure waits. So a procedure's logic (its plan, steps,
measurements, verdict, resume) is tested in well under a second, beside the end-to-end campaigns
on the simulated station.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

from bench.campaign.session import MeanAttitude, Position
from bench.engine.engine import Engine, MemoryStore, StepStore
from bench.engine.events import Event, State
from bench.parameters import Values
from bench.engine.procedure import load_procedure
from bench.records.summary import results_view
from bench.station import DEFAULT_STATION, Station, load_station

IDEAL = load_station(DEFAULT_STATION)
"""The embedded ideal simulated station (level, north-aligned, aligned mount): what the fake table models."""

ALIGNMENT_S = 300.0
"""Unit time a scripted alignment takes."""

Script = Callable[[tuple[float, float, float], int], tuple[float, float, float]]
"""(table angles in degrees, power-ons so far) -> the unit's (heading, pitch, roll) errors, degrees."""


@dataclass
class FakeSession:
    """What a procedure sees of a station, scripted: the Session API in degrees and unit seconds."""

    ctx: Any
    params: Values | None
    errors: Script = lambda angles, power_ons: (0.0, 0.0, 0.0)
    time_s: float = 0.0
    angles: tuple[float, float, float] = (0.0, 0.0, 0.0)
    power_ons: int = 0
    moves: list[tuple[float, float, float]] = field(default_factory=list)
    station: Station = IDEAL

    def step(self, key: str, take: Callable[[], Any], *, repeat: bool = False) -> Any:
        return self.ctx.step(key, take, repeat=repeat)

    def measure(self, spec, value: float, **options: Any):  # noqa: ANN001 - a Spec
        return self.ctx.measure(spec, value, parameters=self.params, **options)

    def part(self, params: Values) -> FakeSession:
        part = dataclasses.replace(self, params=params)
        part.moves = self.moves
        return part

    def now(self) -> float:
        return self.time_s

    def wait(self, seconds: float) -> None:
        self.ctx.check()
        self.time_s += seconds

    def move_to(self, outer: float | None = None, middle: float | None = None, inner: float | None = None) -> Position:
        """An ideal table, level and north-aligned, the unit's mount aligned: the true heading, pitch and roll
        are the outer, middle and inner angles."""
        self.angles = tuple(a if a is not None else old for a, old in zip((outer, middle, inner), self.angles))
        self.moves.append(self.angles)
        heading, pitch, roll = self.angles
        return Position(self.angles, {"heading_deg": heading % 360.0, "pitch_deg": pitch, "roll_deg": roll,
                                      "u_heading_deg": 0.001, "u_pitch_deg": 0.001, "u_roll_deg": 0.001})

    def angles_deg(self) -> tuple[float, float, float]:
        return self.angles

    def restart_and_align(self, limit_s: float) -> None:
        self.ctx.check()
        self.power_ons += 1
        self.time_s += ALIGNMENT_S

    def average(self, seconds: float) -> MeanAttitude:
        self.time_s += seconds
        dh, dp, dr = self.errors(self.angles, self.power_ons)
        heading, pitch, roll = self.angles
        return MeanAttitude((heading + dh) % 360.0, pitch + dp, roll + dr, int(seconds * 10), 3)


@dataclass
class Run:
    engine: Engine
    state: State
    results: dict[str, Any] | None
    """results.json as the runner writes it (None unless the run finished)."""
    events: list[Event]
    session: FakeSession


def run_procedure(procedure: str | ModuleType, given: dict[str, Any] | None = None, *,
                  errors: Script | None = None, store: StepStore | None = None,
                  on_start: Callable[[Engine], None] | None = None) -> Run:
    """Run ``procedure`` to its end on a scripted station, as the campaign runner does (plan, run, results view)."""
    module = load_procedure(procedure) if isinstance(procedure, str) else procedure
    params = module.PARAMETERS.resolve(given or {})
    sessions: list[FakeSession] = []
    sections: dict[str, Any] = {}

    def body(ctx, p):  # noqa: ANN001
        session = FakeSession(ctx, p, **({"errors": errors} if errors else {}))
        sessions.append(session)
        ctx.plan(module.plan(p))
        sections.update(module.run(session, p) or {})

    engine = Engine(body, params, store=store if store is not None else MemoryStore(),
                    unit_clock=lambda: sessions[0].time_s if sessions else 0.0)
    events: list[Event] = []
    engine.bus.subscribe(events.append)
    if on_start is not None:
        on_start(engine)
    engine.start()
    state = engine.wait(30)
    results = None
    if state is State.FINISHED:
        results = results_view(module.__name__.split(".")[-1], "FAKE-1", 45.0, sections, engine.context.measurements)
    return Run(engine, state, results, events, sessions[0] if sessions else None)
