"""The one error type for bad definition files and bad parameters."""

from __future__ import annotations

from pathlib import Path

from bench.errors import BenchError


class ConfigError(BenchError, ValueError):
    """A definition file or a parameter is wrong; the message says where and what was expected."""

    def __init__(self, source: str | Path, key: str, expected: str, got: object = None) -> None:
        self.source = str(source)
        self.key = key
        self.expected = expected
        self.got = got
        detail = f"expected {expected}"
        if got is not None:
            detail += f", got {got!r}"
        where = f"{self.source}: {key}" if key else self.source
        super().__init__(f"{where}: {detail}")
