"""Who measured, for whom, with what: the lab, its accreditation, the table's certificate and the operator,
as the record's snapshot holds them (written by the runner from the lab file the station names).

A record without a lab or an operator reads as "not recorded" and is flagged: such a report cannot be signed
as the record of an accredited measurement until a lab file and the operator are given at the next campaign.
"""

from __future__ import annotations

import datetime as dt
from typing import Any

from bench.checked_toml import ConfigError
from bench.lab import Accreditation, TableCertificate, certificate_warning
from bench.records.record import SNAPSHOT

NOT_RECORDED = "not recorded"


def identity(snapshot: dict[str, Any], campaign_day: dt.date | None) -> dict[str, Any]:
    """The lab's identity, accreditation, certificate (the lab's, else the station's) with its warning for the
    campaign's day, the operator, and what is missing for a signature (``flags``)."""
    lab = snapshot.get("lab") or None
    if lab is not None and not isinstance(lab, dict):
        raise ConfigError(SNAPSHOT, "lab", "the lab as an object (name, address, accreditation, certificate)", lab)
    operator = str(snapshot.get("operator") or "").strip()
    station = snapshot.get("station")
    accreditation = _accreditation(lab)
    certificate, undated = _certificate(lab), ""
    if certificate is None and station is not None and station.installation.certificate:
        due = _date(station.installation.certificate_due)
        if due is None:
            undated = station.installation.certificate  # shown with its due date as the station states it
        else:
            certificate = TableCertificate(station.installation.certificate, due)
    flags = []
    if lab is None:
        flags.append("no lab file was named by the station: the laboratory's identity and accreditation are not "
                     "recorded")
    if not operator:
        flags.append("the operator was not recorded at the start (bench run --operator NAME, or the GUI's "
                      "operator field): the report cannot be signed as the record of who measured")
    warning = certificate_warning(certificate, campaign_day) if certificate and campaign_day else ""
    if warning:
        flags.append(warning)
    return {"lab": lab, "name": lab["name"] if lab else NOT_RECORDED,
            "address": lab["address"] if lab else NOT_RECORDED,
            "accreditation": accreditation, "certificate": certificate, "certificate_undated": undated,
            "certificate_warning": warning, "operator": operator or NOT_RECORDED, "flags": flags}


def _accreditation(lab: dict[str, Any] | None) -> Accreditation | None:
    given = (lab or {}).get("accreditation")
    if not isinstance(given, dict):
        return None
    return Accreditation(str(given.get("body", "")), str(given.get("number", "")), str(given.get("scope", "")))


def _certificate(lab: dict[str, Any] | None) -> TableCertificate | None:
    given = (lab or {}).get("certificate")
    if not isinstance(given, dict):
        return None
    due = _date(given.get("due"))
    if due is None:
        raise ConfigError(SNAPSHOT, "lab.certificate.due", "an ISO date", given.get("due"))
    return TableCertificate(str(given.get("id", "")), due, int(given.get("warn_days", 30)))


def _date(text: Any) -> dt.date | None:
    try:
        return dt.date.fromisoformat(str(text))
    except ValueError:
        return None
