"""Typed procedure parameters, declared once: they validate input and describe the GUI form.

A value arrives as text (``--param NAME=VALUE`` or a form field); it is converted to the
declared type and checked against its limits, and a bad one is a :class:`ConfigError` that
names the parameter and what was expected, before anything moves.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from bench.config import ConfigError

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
        if self.kind is float and value != value:  # NaN
            raise ValueError(text)
        return value

    def _error(self, got: object) -> ConfigError:
        return ConfigError("parameter", self.name, self.describe(), got)


class Parameters:
    """The declared parameters of one procedure, in declaration order."""

    def __init__(self, *parameters: Parameter) -> None:
        self.declared = {p.name: p for p in parameters}

    def resolve(self, given: Mapping[str, Any]) -> dict[str, Any]:
        """Defaults overridden by ``given``; an unknown name or a bad value is a ConfigError."""
        unknown = sorted(set(given) - set(self.declared))
        if unknown:
            raise ConfigError("parameter", unknown[0], "one of " + ", ".join(self.declared))
        return {name: p.parse(given[name]) if name in given else p.default for name, p in self.declared.items()}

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
