"""The one root of the bench's own errors, so each front end catches ``BenchError`` once.

Beneath it: :class:`~bench.checked_toml.ConfigError` (bad files and parameters),
:class:`~bench.sgunit.errors.UnitError` (the unit's link), :class:`~bench.turntable.errors.TurntableFault`
(the table was quick-stopped), :class:`~bench.records.record.RecordError` (a record on disk that
cannot be used: held by another campaign, or damaged; a kind of ConfigError) and
:class:`ProcedureError` (a procedure that breaks the engine's rules or finds the station
misbehaving), and beside it :class:`~bench.power.base.PowerError` (a power supply that failed),
:class:`~bench.campaign.supervisor.CampaignFault` (the campaign has a fault: nothing measured after it
counts), :class:`~bench.analysis.calibration.fit.NotObservable` (windows that do not determine a
parameter) and :class:`~bench.gui.station.StationUnavailable` (a bus that cannot be opened). Each
message says what is wrong and where, for an operator to act on. Not errors, and so not beneath it:
an operator's safe stop or abort (:class:`~bench.engine.engine.Aborted`, ``Stopped``, the GUI's
``Cancelled``), which end a run on purpose.
"""

from __future__ import annotations

import re

_ERRNO = re.compile(r"\[Errno -?\d+\] ")


class BenchError(Exception):
    """Anything the bench itself reports as wrong (never a programming error)."""


class ProcedureError(BenchError):
    """A procedure broke the engine's rules, or the station did not deliver what a step needs."""


def error_text(exc: BaseException) -> str:
    """The message once: OS errors wrapped by pyserial or python-can repeat ``[Errno N]``; keep the last."""
    text = str(exc)
    for _ in _ERRNO.findall(text)[:-1]:
        text = _ERRNO.sub("", text, count=1)
    return text
