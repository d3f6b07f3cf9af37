"""The bench side of the SG unit's serial link: protocol (docs/sg-protocol.md), driver, data clock."""

from bench.sgunit.clock import DataClock
from bench.sgunit.driver import Subscription, UnitDriver
from bench.sgunit.errors import UnitDisconnected, UnitError, UnitRefused, UnitSilent, UnitTimeout
from bench.sgunit.parser import FrameParser, ParserStats

__all__ = ["DataClock", "FrameParser", "ParserStats", "Subscription", "UnitDisconnected", "UnitDriver",
           "UnitError", "UnitRefused", "UnitSilent", "UnitTimeout"]
