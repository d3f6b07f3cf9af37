"""Reading a lab file (TOML) named by a station file's ``[station] lab``.

What a signed report states about who measured: the lab's name and address, its accreditation
(body, number, scope), the certificate of the table the station uses (id, due date, how many days
ahead a coming due date is warned of), the lab's default decision rule, and the lab's history
database. Every error names the file, the key and what was expected.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from bench.checked_toml import ConfigError, Table, load_toml
from bench.metrology.decision import RULE_PARAMETERS

DEFAULT_WARN_DAYS = 30
RULES = {p.name: p for p in RULE_PARAMETERS}


@dataclass(frozen=True)
class Accreditation:
    body: str
    number: str
    scope: str


@dataclass(frozen=True)
class TableCertificate:
    """The turntable's calibration certificate: its id and the date its recalibration is due."""

    id: str
    due: dt.date
    warn_days: int = DEFAULT_WARN_DAYS
    """A due date this many days ahead (or less) is warned of."""


@dataclass(frozen=True)
class Lab:
    name: str
    address: str
    accreditation: Accreditation | None
    certificate: TableCertificate | None
    decision_rule: dict[str, Any]
    """Defaults of the procedures' rule parameters (``decision_rule``, ``guard_r``, ``max_false_accept``)."""
    history: str
    """The lab's history database URL ("" none)."""
    source: Path

    def to_dict(self) -> dict[str, Any]:
        """The lab as the snapshot keeps it (dates as ISO text), so a report reads it from the record alone."""
        data = asdict(self)
        data["source"] = str(self.source)
        if self.certificate is not None:
            data["certificate"]["due"] = self.certificate.due.isoformat()
        return data


def load_lab(path: str | Path) -> Lab:
    """Parse and validate a lab file."""
    root = load_toml(path)
    header = root.table("lab", required=True)
    name = _text(header, "name")
    address = _text(header, "address")
    accreditation = None
    if root.has("accreditation"):
        table = root.table("accreditation")
        accreditation = Accreditation(_text(table, "body"), _text(table, "number"), _text(table, "scope"))
    certificate = None
    if root.has("table_certificate"):
        table = root.table("table_certificate")
        certificate = TableCertificate(_text(table, "id"), _date(table, "due"),
                                       table.int("warn_days", DEFAULT_WARN_DAYS, minimum=0, maximum=3650))
    rule = _rule(root.table("decision"))
    history = root.table("history").str("url", "")
    root.close()
    return Lab(name, address, accreditation, certificate, rule, history, Path(path))


def lab_of(station_source: Path, lab_file: Path | None) -> Lab | None:
    """The lab a station file names (None when it names none); a missing file names the station file's key."""
    if lab_file is None:
        return None
    if not lab_file.is_file():
        raise ConfigError(station_source, "station.lab", "a lab file (TOML), absolute or relative to the repository root",
                          str(lab_file))
    return load_lab(lab_file)


def _text(table: Table, key: str) -> str:
    value = table.str(key)
    if not value.strip():
        raise table.error(key, "a non-empty string")
    return value


def _date(table: Table, key: str) -> dt.date:
    if not table.has(key):
        raise table.error(key, "this key (it is required)")
    value = table._get(key, None)  # a TOML date, or ISO text
    if isinstance(value, dt.datetime):
        return value.date()
    if isinstance(value, dt.date):
        return value
    if isinstance(value, str):
        try:
            return dt.date.fromisoformat(value)
        except ValueError:
            pass
    raise table.error(key, "a date (TOML 2027-12-31 or \"2027-12-31\")", value)


def _rule(table: Table) -> dict[str, Any]:
    """``[decision] rule, guard_r, max_false_accept``: checked as the procedures' own parameters check them."""
    rule: dict[str, Any] = {}
    for key, parameter in (("rule", RULES["decision_rule"]), ("guard_r", RULES["guard_r"]),
                           ("max_false_accept", RULES["max_false_accept"])):
        if table.has(key):
            value = table.str(key) if parameter.kind is str else table.float(key)
            try:
                rule[parameter.name] = parameter.parse(value)
            except ConfigError:
                raise table.error(key, parameter.describe(), value) from None
    return rule
