"""Reading TOML definition files with errors that name the file, the key and what was expected."""

from bench.checked_toml.errors import ConfigError
from bench.checked_toml.table import Table, load_toml, read_text

__all__ = ["ConfigError", "Table", "load_toml", "read_text"]
