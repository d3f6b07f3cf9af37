"""Fixtures for the turntable tests."""

from turntable_helpers import table  # noqa: F401  (the fixture)
