"""The history's tables (the head of the migrations in migrations/versions: change both together)."""

from __future__ import annotations

import sqlalchemy as sa
from sqlalchemy.dialects.postgresql import JSONB

metadata = sa.MetaData()

campaigns = sa.Table(
    "campaigns", metadata,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("host", sa.String(255), nullable=False),
    sa.Column("record_path", sa.Text, nullable=False),
    sa.Column("station", sa.String(255), nullable=False),
    sa.Column("unit_serial", sa.String(255), nullable=False),
    sa.Column("unit_model", sa.String(255), nullable=False),
    sa.Column("procedure", sa.String(255), nullable=False),
    sa.Column("started", sa.DateTime(timezone=True), nullable=False),
    sa.Column("ended", sa.DateTime(timezone=True), nullable=True),
    sa.Column("verdict", sa.String(16), nullable=False),
    sa.Column("key_figures", sa.JSON().with_variant(JSONB(), "postgresql"), nullable=False),
    sa.UniqueConstraint("host", "record_path", name="uq_campaigns_location"),
    sa.Index("ix_campaigns_unit_started", "unit_serial", "started"),
    sa.Index("ix_campaigns_station_started", "station", "started"),
)
