"""Operator events: goals, overrides, e-stops, mode changes, manual driving (who, when)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlmodel import Field, SQLModel

from app.models.common import UtcDatetime, datetime_field, json_field

EVENT_KINDS = ("goal", "override", "release", "estop", "resume", "pause", "mode", "manual", "load")


class EventBase(SQLModel):
    t: float | None = None
    """simulated time of the event [s]"""
    kind: str = Field(max_length=16, index=True)
    payload: dict[str, Any] = json_field(nullable=False, default=dict)
    who: str = Field(default="operator", max_length=100)


class OperatorEvent(EventBase, table=True):
    __tablename__ = "operator_events"

    id: int | None = Field(default=None, primary_key=True)
    trial_id: int | None = Field(default=None, foreign_key="trials.id", index=True)
    created_at: datetime = datetime_field(nullable=False, default_now=True)


class EventPublic(EventBase):
    id: int
    trial_id: int | None = None
    created_at: UtcDatetime
