"""Whether the table's certificate was valid on a day: expired, or due within the lab's warning days."""

from __future__ import annotations

import datetime as dt

from bench.lab.lab import TableCertificate


def certificate_warning(certificate: TableCertificate | None, on: dt.date) -> str:
    """The warning to show for a campaign on day ``on`` ("" when the certificate is neither expired nor near
    its due date, or when no certificate is recorded: that is stated where the certificate is shown)."""
    if certificate is None:
        return ""
    days = (certificate.due - on).days
    if days < 0:
        return (f"the table's certificate {certificate.id} expired on {certificate.due.isoformat()} "
                f"({-days} day{'s' if days != -1 else ''} before {on.isoformat()}): the reference is not traceable")
    if days <= certificate.warn_days:
        return (f"the table's certificate {certificate.id} is due on {certificate.due.isoformat()}, "
                f"in {days} day{'s' if days != 1 else ''} (recalibrate the table)")
    return ""
