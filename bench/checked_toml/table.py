"""A checked view of one TOML table.

Each accessor takes the key, validates type, shape and range, and records the key as
known; :meth:`Table.close` then refuses any key nobody asked for. Every error names
the file and the dotted key path, so an operator can fix the file without a traceback.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from bench.checked_toml.errors import ConfigError

_MISSING: Any = object()


def load_toml(path: str | Path) -> "Table":
    """Parse ``path``; a missing, unreadable or binary file or a syntax error becomes a :class:`ConfigError`."""
    path = Path(path)
    text = read_text(path, "TOML")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(path, "", f"valid TOML ({exc})") from None
    return Table(data, path)


def read_text(path: str | Path, kind: str) -> str:
    """A definition file's UTF-8 text; what stops it being read (an empty name, a directory, no permission,
    binary content) is a :class:`ConfigError` naming the file and the operation, never an ``OSError``."""
    if str(path).strip() in ("", "."):
        raise ConfigError("command line", "", f"a {kind} file name", str(path))
    path = Path(path)
    try:
        return path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(path, "", f"an existing {kind} file") from None
    except IsADirectoryError:
        raise ConfigError(path, "", f"a {kind} file, not a directory") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(path, "", f"a {kind} text file in UTF-8 (byte {exc.start} is not: a binary file?)") from None
    except OSError as exc:
        raise ConfigError(path, "", f"a {kind} file it can read (reading it failed: {exc.strerror})") from None


class Table:
    """Typed, validated access to a TOML table; unknown keys are an error at :meth:`close`."""

    def __init__(self, data: dict[str, Any], source: str | Path, prefix: str = "") -> None:
        self.data = data
        self.source = Path(source)
        self.prefix = prefix
        self._known: set[str] = set()
        self._children: list[Table] = []

    def key_path(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str, expected: str, got: object = None) -> ConfigError:
        return ConfigError(self.source, self.key_path(key), expected, got)

    def has(self, key: str) -> bool:
        return key in self.data

    def _get(self, key: str, default: Any) -> Any:
        self._known.add(key)
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            raise self.error(key, "this key (it is required)")
        return default

    def float(self, key: str, default: Any = _MISSING, *, minimum: float | None = None,
              maximum: float | None = None, exclusive_minimum: bool = False) -> float:
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(key, "a finite number", value)
        self._check_range(key, float(value), minimum, maximum, exclusive_minimum)
        return float(value)

    def int(self, key: str, default: Any = _MISSING, *, minimum: int | None = None,
            maximum: int | None = None) -> int:
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, "an integer", value)
        self._check_range(key, value, minimum, maximum, False)
        return value

    def str(self, key: str, default: Any = _MISSING, *, choices: tuple[str, ...] | None = None) -> str:
        value = self._get(key, default)
        if not isinstance(value, str):
            raise self.error(key, "a string", value)
        if choices is not None and value not in choices:
            raise self.error(key, "one of " + ", ".join(repr(c) for c in choices), value)
        return value

    def bool(self, key: str, default: Any = _MISSING) -> bool:
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise self.error(key, "true or false", value)
        return value

    def strings(self, key: str, default: Any = _MISSING) -> list[str]:
        value = self._get(key, default)
        if not isinstance(value, list) or not all(isinstance(item, str) for item in value):
            raise self.error(key, "a list of strings", value)
        return list(value)

    def vector(self, key: str, n: int = 3, default: Any = _MISSING, *,
               minimum: float | None = None) -> np.ndarray:
        value = self._get(key, default)
        if value is None:
            return np.zeros(n)
        array = self._numeric_array(key, value, (n,), f"a list of {n} numbers")
        if minimum is not None and np.any(array < minimum):
            raise self.error(key, f"every element >= {minimum}", value)
        return array

    def matrix(self, key: str, n: int = 3, default: Any = _MISSING, *,
               zero_diagonal: bool = False) -> np.ndarray:
        value = self._get(key, default)
        if value is None:
            return np.zeros((n, n))
        array = self._numeric_array(key, value, (n, n), f"{n} lists of {n} numbers")
        if zero_diagonal and np.any(np.diag(array) != 0.0):
            raise self.error(key, "zeros on the diagonal (only off-diagonal terms are misalignments)", value)
        return array

    def table(self, key: str, *, required: bool = False) -> "Table":
        """The sub-table ``key``; an absent optional one reads as empty (all defaults)."""
        value = self._get(key, _MISSING if required else {})
        if not isinstance(value, dict):
            raise self.error(key, "a table ([section])", value)
        child = Table(value, self.source, self.key_path(key))
        self._children.append(child)
        return child

    def close(self) -> None:
        """Refuse keys that no accessor asked for, here and in every sub-table read."""
        unknown = sorted(set(self.data) - self._known)
        if unknown:
            known = ", ".join(sorted(self._known)) or "none"
            raise self.error(unknown[0], f"no such key here (known keys: {known})")
        for child in self._children:
            child.close()

    def _check_range(self, key: str, value: float, minimum: float | None, maximum: float | None,
                     exclusive_minimum: bool) -> None:
        if minimum is not None and (value <= minimum if exclusive_minimum else value < minimum):
            raise self.error(key, f"a value {'>' if exclusive_minimum else '>='} {minimum}", value)
        if maximum is not None and value > maximum:
            raise self.error(key, f"a value <= {maximum}", value)

    def _numeric_array(self, key: str, value: Any, shape: tuple[int, ...], expected: str) -> np.ndarray:
        if not _is_numeric_nest(value):
            raise self.error(key, expected, value)
        array = np.array(value, dtype=float)
        if array.shape != shape or not np.all(np.isfinite(array)):
            raise self.error(key, expected, value)
        return array


def _is_numeric_nest(value: Any) -> bool:
    """True for a number or a (nested) list of numbers; strings and booleans are refused."""
    if isinstance(value, list):
        return all(_is_numeric_nest(item) for item in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)
