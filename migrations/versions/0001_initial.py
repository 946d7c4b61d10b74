"""trials, samples, selections, operator events

Revision ID: 0001
Revises:
Create Date: 2026-12-12
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

TZ = sa.DateTime(timezone=True)


def upgrade() -> None:
    op.create_table(
        "trials",
        sa.Column("id", sa.Integer(), primary_key=True),
        sa.Column("scenario", sa.String(length=100), nullable=False),
        sa.Column("method", sa.String(length=100), nullable=False),
        sa.Column("selector", sa.String(length=100), nullable=False),
        sa.Column("seed", sa.Integer(), nullable=False),
        sa.Column("config", sa.JSON(), nullable=True),
        sa.Column("notes", sa.String(length=10000), nullable=False),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("outcome", sa.String(length=200), nullable=True),
        sa.Column("started_at", TZ, nullable=False),
        sa.Column("ended_at", TZ, nullable=True),
        sa.Column("duration", sa.Float(), nullable=True),
        sa.Column("header", sa.JSON(), nullable=True),
        sa.Column("nt", sa.Float(), nullable=True),
        sa.Column("psv", sa.Float(), nullable=True),
        sa.Column("tfp", sa.Float(), nullable=True),
        sa.Column("sit", sa.Float(), nullable=True),
        sa.Column("max_sir", sa.Float(), nullable=True),
        sa.Column("success", sa.Boolean(), nullable=True),
        sa.Column("collisions", sa.Integer(), nullable=True),
        sa.Column("path_length", sa.Float(), nullable=True),
        sa.Column("min_gap", sa.Float(), nullable=True),
    )
    op.create_index("ix_trials_scenario", "trials", ["scenario"])
    op.create_index("ix_trials_method", "trials", ["method"])
    op.create_index("ix_trials_status", "trials", ["status"])

    op.create_table(
        "samples",
        sa.Column("id", sa.Integer(), primary_key=True),
        sa.Column("trial_id", sa.Integer(), sa.ForeignKey("trials.id"), nullable=False),
        sa.Column("seq", sa.Integer(), nullable=False),
        sa.Column("t", sa.Float(), nullable=False),
        sa.Column("x", sa.Float(), nullable=False),
        sa.Column("y", sa.Float(), nullable=False),
        sa.Column("theta", sa.Float(), nullable=False),
        sa.Column("v", sa.Float(), nullable=False),
        sa.Column("w", sa.Float(), nullable=False),
        sa.Column("status", sa.String(length=32), nullable=False),
        sa.Column("collision", sa.Boolean(), nullable=False),
        sa.Column("people", sa.JSON(), nullable=False),
        sa.Column("zones", sa.JSON(), nullable=True),
        sa.UniqueConstraint("trial_id", "seq", name="uq_samples_trial_seq"),
    )

    op.create_table(
        "selections",
        sa.Column("id", sa.Integer(), primary_key=True),
        sa.Column("trial_id", sa.Integer(), sa.ForeignKey("trials.id"), nullable=True),
        sa.Column("t", sa.Float(), nullable=False),
        sa.Column("stamp", sa.Float(), nullable=False),
        sa.Column("chosen", sa.Integer(), nullable=False),
        sa.Column("source", sa.String(length=16), nullable=False),
        sa.Column("selector", sa.String(length=100), nullable=False),
        sa.Column("rationale", sa.String(), nullable=False),
        sa.Column("descriptions", sa.JSON(), nullable=False),
        sa.Column("candidates", sa.JSON(), nullable=False),
        sa.Column("path", sa.JSON(), nullable=False),
        sa.Column("latency", sa.Float(), nullable=False),
        sa.Column("fallback_reason", sa.String(), nullable=False),
        sa.Column("image_hash", sa.String(length=64), nullable=True),
        sa.Column("created_at", TZ, nullable=False),
    )
    op.create_index("ix_selections_trial_id", "selections", ["trial_id"])

    op.create_table(
        "operator_events",
        sa.Column("id", sa.Integer(), primary_key=True),
        sa.Column("trial_id", sa.Integer(), sa.ForeignKey("trials.id"), nullable=True),
        sa.Column("t", sa.Float(), nullable=True),
        sa.Column("kind", sa.String(length=16), nullable=False),
        sa.Column("payload", sa.JSON(), nullable=False),
        sa.Column("who", sa.String(length=100), nullable=False),
        sa.Column("created_at", TZ, nullable=False),
    )
    op.create_index("ix_operator_events_trial_id", "operator_events", ["trial_id"])
    op.create_index("ix_operator_events_kind", "operator_events", ["kind"])


def downgrade() -> None:
    op.drop_table("operator_events")
    op.drop_table("selections")
    op.drop_table("samples")
    op.drop_table("trials")
