"""Selections: each path choice with its candidates, source, rationale and image hash."""

from __future__ import annotations

from datetime import datetime

from sqlmodel import Field, SQLModel

from app.models.common import UtcDatetime, datetime_field, json_field


class SelectionBase(SQLModel):
    t: float
    """simulated time the choice was applied [s]"""
    stamp: float
    """simulated time of the request it answers [s]"""
    chosen: int
    """0-based candidate index (-1: an operator's own path)"""
    source: str = Field(max_length=16)
    """model | builtin | operator | fallback"""
    selector: str = Field(max_length=100)
    rationale: str = ""
    descriptions: list[str] = json_field(nullable=False, default=list)
    candidates: list[list[list[float]]] = json_field(nullable=False, default=list)
    """the candidate paths the choice was made on, each [[x, y], ...] [m]"""
    path: list[list[float]] = json_field(nullable=False, default=list)
    """the chosen path [m]"""
    latency: float = 0.0
    """request to answer [s]"""
    fallback_reason: str = ""
    image_hash: str | None = Field(default=None, max_length=64)
    """SHA-256 of the annotated image (PNG under DATA_DIR/images)"""


class SelectionEntry(SelectionBase, table=True):
    __tablename__ = "selections"

    id: int | None = Field(default=None, primary_key=True)
    trial_id: int | None = Field(default=None, foreign_key="trials.id", index=True)
    created_at: datetime = datetime_field(nullable=False, default_now=True)


class SelectionPublic(SelectionBase):
    id: int
    trial_id: int | None = None
    created_at: UtcDatetime


class SelectionsPublic(SQLModel):
    data: list[SelectionPublic]
    count: int
