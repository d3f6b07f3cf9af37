"""A lab's history: rows keyed by the record's location (host and path), naming the station and the unit's model,
times as UTC timestamps (queried by date), key figures as JSON (JSONB on PostgreSQL). Old rows keep their values;
their host is the machine that upgrades the file (an old history was always local), their station and model are
empty until ``bench history --rebuild`` reads them from the records.

Revision ID: 0002
Revises: 0001
"""

import datetime as dt
import json
import socket

import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects.postgresql import JSONB

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None

TIME_FORMAT = "%Y%m%dT%H%M%SZ"


def _time(text: str) -> dt.datetime | None:
    return dt.datetime.strptime(text, TIME_FORMAT).replace(tzinfo=dt.timezone.utc) if text else None


def upgrade() -> None:
    new = op.create_table(
        "campaigns_v2",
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
    )
    connection = op.get_bind()
    old = sa.table("campaigns", *(sa.column(name) for name in
                                  ("record_path", "unit_serial", "procedure", "started", "ended", "verdict",
                                   "key_figures")))
    host = socket.gethostname()
    rows = [{"host": host, "record_path": r.record_path, "station": "", "unit_serial": r.unit_serial,
             "unit_model": "", "procedure": r.procedure, "started": _time(r.started), "ended": _time(r.ended),
             "verdict": r.verdict, "key_figures": json.loads(r.key_figures)}
            for r in connection.execute(sa.select(old).order_by(old.c.started, old.c.record_path))]
    if rows:
        op.bulk_insert(new, rows)
    op.drop_table("campaigns")
    op.rename_table("campaigns_v2", "campaigns")
    op.create_index("ix_campaigns_unit_started", "campaigns", ["unit_serial", "started"])
    op.create_index("ix_campaigns_station_started", "campaigns", ["station", "started"])


def downgrade() -> None:
    raise NotImplementedError("the history is only ever upgraded (a copy of the file keeps the old schema)")
