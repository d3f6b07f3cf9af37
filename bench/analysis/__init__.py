"""Estimators that turn campaign records into instrument and table errors."""
