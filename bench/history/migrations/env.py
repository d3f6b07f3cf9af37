"""Alembic's environment: migrations always run on the connection bench.history.store hands over."""

from alembic import context

from bench.history.schema import metadata

connection = context.config.attributes["connection"]
context.configure(connection=connection, target_metadata=metadata, render_as_batch=True)
with context.begin_transaction():
    context.run_migrations()
