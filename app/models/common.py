"""Column helpers shared by the tables."""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Annotated, Any

from pydantic import AfterValidator
from sqlalchemy import JSON, Column, DateTime
from sqlmodel import Field


def utcnow() -> datetime:
    return datetime.now(UTC)


def as_utc(value: datetime) -> datetime:
    """SQLite returns naive timestamps: they are UTC."""
    return value.replace(tzinfo=UTC) if value.tzinfo is None else value.astimezone(UTC)


UtcDatetime = Annotated[datetime, AfterValidator(as_utc)]
"""a timestamp that always serialises with its UTC offset"""


def json_field(*, nullable: bool = True, default: Any = None) -> Any:
    """A JSON column (TEXT on SQLite, JSON on PostgreSQL)."""
    kwargs: dict[str, Any] = {"sa_column": Column(JSON, nullable=nullable)}
    if callable(default):
        kwargs["default_factory"] = default
    else:
        kwargs["default"] = default
    return Field(**kwargs)


def datetime_field(*, nullable: bool = True, default_now: bool = False) -> Any:
    """A timezone-aware timestamp column (UTC)."""
    column = Column(DateTime(timezone=True), nullable=nullable)
    if default_now:
        return Field(default_factory=utcnow, sa_column=column)
    return Field(default=None, sa_column=column)
