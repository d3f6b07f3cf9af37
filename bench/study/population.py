"""A population of simulated units: a nominal unit file and distributions of some of its error keys.

``fixtures/populations/*.toml`` (documented in fixtures/populations/README.md)::

    [population]
    unit = "fixtures/units/sim-paper.toml"   # the nominal unit: every key not drawn keeps its value
    serial_prefix = "SIM-POP"               # member k is SIM-POP-<k>

    [draw.gyro.bias_dph]                    # one table per drawn key of the unit file
    distribution = "normal"                 # or "uniform" (low, high)
    mean = [0.0, 0.0, 0.0]                  # default: the nominal value
    sigma = [0.03, 0.03, 0.03]

Member ``k`` is drawn from its own generator (seed [k, POPULATION_STREAM]), so a member is the
same whichever worker draws it and however many members a study has.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bench.checked_toml import ConfigError, Table, load_toml
from bench.sim.unit.definition import UnitDefinition, load_unit
from bench.station import REPO_ROOT

POPULATION_STREAM = 0x5EED
"""Second word of a member's seed: keeps the population's draws apart from the unit's own noise."""
SECTIONS = ("gyro", "accel")
SERIAL_DIGITS = 4


@dataclass(frozen=True)
class Draw:
    section: str
    key: str
    distribution: str
    first: np.ndarray
    """mean (normal) or low (uniform), the nominal value's shape."""
    second: np.ndarray
    """sigma (normal) or high (uniform)."""


@dataclass(frozen=True)
class Population:
    source: Path
    unit: Path
    serial_prefix: str
    draws: tuple[Draw, ...]

    def member(self, index: int) -> dict[str, Any]:
        """Member ``index``'s unit file as a TOML document (a dict), its serial numbered."""
        document = tomllib.loads(self.unit.read_text())
        rng = np.random.default_rng([index, POPULATION_STREAM])
        for d in self.draws:
            if d.distribution == "normal":
                value = d.first + d.second * rng.standard_normal(d.first.shape)
            else:
                value = d.first + (d.second - d.first) * rng.random(d.first.shape)
            document.setdefault(d.section, {})[d.key] = value.tolist() if value.ndim else float(value)
        document["unit"]["serial"] = f"{self.serial_prefix}-{index:0{SERIAL_DIGITS}d}"
        return document

    def write_member(self, index: int, path: Path) -> UnitDefinition:
        """Member ``index``'s unit file at ``path``, checked by the unit-file loader."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f"# member {index} of the population {self.source}\n" + to_toml(self.member(index)))
        return load_unit(path)


def load_population(path: str | Path) -> Population:
    root = load_toml(path)
    head = root.table("population", required=True)
    unit_text = head.str("unit")
    unit = Path(unit_text) if Path(unit_text).is_absolute() else REPO_ROOT / unit_text
    if not unit.is_file():
        raise head.error("unit", "an existing unit file", unit_text)
    prefix = head.str("serial_prefix", "SIM-POP")
    if not prefix.isascii() or not 0 < len(prefix) <= 16 - SERIAL_DIGITS - 1:
        raise head.error("serial_prefix", f"1 to {16 - SERIAL_DIGITS - 1} ASCII characters", prefix)
    nominal = tomllib.loads(unit.read_text())
    draws = []
    draw_table = root.table("draw", required=True)
    for section in sorted(draw_table.data):
        if section not in SECTIONS:
            raise draw_table.error(section, "a drawn section of the unit file: " + ", ".join(SECTIONS))
        sections = draw_table.table(section)
        for key in sorted(sections.data):
            draws.append(_draw(sections.table(key), section, key, nominal.get(section, {}).get(key)))
    root.close()
    if not draws:
        raise ConfigError(path, "draw", "at least one [draw.SECTION.KEY] table")
    return Population(Path(path), unit, prefix, tuple(draws))


def _draw(t: Table, section: str, key: str, nominal: Any) -> Draw:
    kind = t.str("distribution", choices=("normal", "uniform"))
    names = ("mean", "sigma") if kind == "normal" else ("low", "high")
    shape = np.shape(nominal) if nominal is not None else None
    values = []
    for name in names:
        default = nominal if name == "mean" and nominal is not None else None
        raw = t.data.get(name, default)
        t._get(name, default)  # marks the key known; a missing required one is reported here
        if raw is None:
            raise t.error(name, "this key (the nominal unit has no value to default to)")
        array = np.asarray(raw, dtype=float) if _numeric(raw) else None
        if array is None or (shape is not None and array.shape != shape and array.shape != ()):
            raise t.error(name, f"a number or a list shaped as {section}.{key} {list(shape or ())}", raw)
        values.append(np.broadcast_to(array, shape if shape is not None else array.shape).astype(float))
    if kind == "normal" and np.any(values[1] < 0.0):
        raise t.error("sigma", "every element >= 0", t.data["sigma"])
    if kind == "uniform" and np.any(values[1] < values[0]):
        raise t.error("high", "every element >= low", t.data["high"])
    t.close()
    return Draw(section, key, kind, values[0], values[1])


def _numeric(value: Any) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return math.isfinite(value)
    return isinstance(value, list) and len(value) > 0 and all(_numeric(v) for v in value)


def to_toml(document: dict[str, Any]) -> str:
    """A unit file's document (tables of strings, numbers and nested lists) as TOML text."""
    lines: list[str] = []
    for name, table in document.items():
        lines.append(f"[{name}]")
        lines.extend(f"{key} = {_value(value)}" for key, value in table.items())
        lines.append("")
    return "\n".join(lines)


def _value(value: Any) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return "[" + ", ".join(_value(v) for v in value) + "]"
