"""Typed procedure parameters, declared once: they validate input and describe the GUI form.

A value arrives as text (``--param NAME=VALUE`` or a form field); it is converted to the
declared type (a number must be finite) and checked against its limits, then the procedure's
cross-parameter check runs; a bad one is a :class:`ConfigError` that names the parameter and
what was expected, before the record exists and before anything moves. The procedure gets a
:class:`Values`: attributes in the declared types (``p.dwell_s``, a float in seconds). A
composition (``Parameters.compose``) namespaces its parts' parameters (``static.average_s``)
except those it declares shared, and gives each part its own ``Values`` (``p.static``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from bench.checked_toml import ConfigError

_TRUE = {"true", "yes", "1", "on"}
_FALSE = {"false", "no", "0", "off"}


@dataclass(frozen=True)
class Parameter:
    name: str
    kind: type
    """float, int, bool or str."""
    default: Any
    unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] | None = None
    doc: str = ""

    def parse(self, text: str | Any) -> Any:
        """The value of ``text`` (or of an already typed value), checked against the limits."""
        try:
            value = self._convert(text)
        except ValueError:
            raise self._error(text) from None
        if self.choices is not None and value not in self.choices:
            raise self._error(text)
        if self.minimum is not None and value < self.minimum or self.maximum is not None and value > self.maximum:
            raise self._error(text)
        return value

    def describe(self) -> str:
        """What a valid value looks like, for errors and help text."""
        if self.choices is not None:
            return "one of " + ", ".join(self.choices)
        text = {float: "a number", int: "an integer", bool: "true or false", str: "text"}[self.kind]
        if self.minimum is not None and self.maximum is not None:
            text += f" in [{self.minimum:g}, {self.maximum:g}]"
        elif self.minimum is not None:
            text += f" >= {self.minimum:g}"
        elif self.maximum is not None:
            text += f" <= {self.maximum:g}"
        return text + (f" {self.unit}" if self.unit else "")

    def _convert(self, text: str | Any) -> Any:
        if not isinstance(text, str):
            if self.kind is float and isinstance(text, (int, float)) and not isinstance(text, bool):
                if not math.isfinite(text):
                    raise ValueError(text)
                return float(text)
            if isinstance(text, self.kind) and not (self.kind is int and isinstance(text, bool)):
                return text
            raise ValueError(text)
        if self.kind is bool:
            lowered = text.strip().lower()
            if lowered in _TRUE | _FALSE:
                return lowered in _TRUE
            raise ValueError(text)
        value = self.kind(text.strip())
        if self.kind is float and not math.isfinite(value):  # nan, inf
            raise ValueError(text)
        return value

    def _error(self, got: object) -> ConfigError:
        return ConfigError("parameter", self.name, self.describe(), got)


class Values(Mapping[str, Any]):
    """A procedure's resolved parameters: ``p.name`` (or ``p["name"]``), and ``p.part`` for a composition's part."""

    def __init__(self, values: dict[str, Any], parts: dict[str, Values] | None = None) -> None:
        self._values = values
        self._parts = parts or {}

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        if name in self._values:
            return self._values[name]
        if name in self._parts:
            return self._parts[name]
        raise AttributeError(f"no parameter {name!r} (declared: {', '.join([*self._values, *self._parts])})")

    def __getitem__(self, name: str) -> Any:
        return self._values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Values({self._values!r})"


Check = Callable[[Values], None]
"""A cross-parameter check: raises ConfigError naming a parameter and what was expected."""


class Parameters:
    """The declared parameters of one procedure, in declaration order, and its cross-parameter check."""

    def __init__(self, *parameters: Parameter, check: Check | None = None) -> None:
        self.declared = {p.name: p for p in parameters}
        self.check = check
        self._parts: dict[str, tuple[Parameters, frozenset[str]]] = {}

    @classmethod
    def compose(cls, parts: dict[str, Parameters], shared: tuple[str, ...] = (), check: Check | None = None
                ) -> Parameters:
        """The parameters of parts run in one campaign: ``part.name`` each, one ``name`` for each shared one
        (declared alike in every part that has it: a different declaration is a ConfigError)."""
        declared: dict[str, Parameter] = {}
        for name in shared:
            having = [part.declared[name] for part in parts.values() if name in part.declared]
            if not having:
                raise ConfigError("parameters", name, "a shared parameter some part declares")
            if any(dataclasses.replace(p, doc="") != dataclasses.replace(having[0], doc="") for p in having):
                raise ConfigError("parameters", name, "one declaration in every part that shares it")
            declared[name] = having[0]
        for prefix, part in parts.items():
            for name, parameter in part.declared.items():
                if name not in shared:
                    declared[f"{prefix}.{name}"] = dataclasses.replace(parameter, name=f"{prefix}.{name}")
        composed = cls(*declared.values(), check=check)
        composed._parts = {prefix: (part, frozenset(shared) & set(part.declared)) for prefix, part in parts.items()}
        return composed

    def resolve(self, given: Mapping[str, Any]) -> Values:
        """Defaults overridden by ``given``, then the checks; an unknown name or a bad value is a ConfigError."""
        unknown = sorted(set(given) - set(self.declared))
        if unknown:
            raise ConfigError("parameter", unknown[0], "one of " + ", ".join(self.declared))
        flat = {name: p.parse(given[name]) if name in given else p.default for name, p in self.declared.items()}
        parts = {}
        for prefix, (part, shared) in self._parts.items():
            parts[prefix] = part.resolve({name: flat[name if name in shared else f"{prefix}.{name}"]
                                          for name in part.declared})
        values = Values(flat, parts)
        if self.check is not None:
            self.check(values)
        return values

    def __iter__(self):
        return iter(self.declared.values())


def parse_assignments(assignments: list[str]) -> dict[str, str]:
    """``["runs=26", "mode=realign"]`` -> mapping; a malformed one is a ConfigError."""
    values: dict[str, str] = {}
    for item in assignments:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ConfigError("command line", "--param", "NAME=VALUE", item)
        values[name.strip()] = value
    return values
