"""Campaigns: a procedure run on a station, through the engine, into a record."""
