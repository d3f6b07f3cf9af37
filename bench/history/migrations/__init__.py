"""Alembic migrations of the history's schema, run by bench.history.store (no alembic.ini: the script location
is this package)."""
