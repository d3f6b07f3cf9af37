"""The history as the bench first kept it: one SQLite table keyed by the record's path, times as campaign ids,
key figures as JSON text. A database from before Alembic is stamped at this revision, then upgraded.

Revision ID: 0001
"""

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "campaigns",
        sa.Column("record_path", sa.Text, primary_key=True),
        sa.Column("unit_serial", sa.Text, nullable=False),
        sa.Column("procedure", sa.Text, nullable=False),
        sa.Column("started", sa.Text, nullable=False),
        sa.Column("ended", sa.Text, nullable=False),
        sa.Column("verdict", sa.Text, nullable=False),
        sa.Column("key_figures", sa.Text, nullable=False),
    )


def downgrade() -> None:
    op.drop_table("campaigns")
