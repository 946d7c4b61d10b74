"""Health: the database, the nav loop and the writer at a glance (open to everyone)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from sqlalchemy import text
from sqlalchemy.exc import SQLAlchemyError
from sqlmodel import SQLModel

from app.api.deps import HubDep, ServiceDep, SessionDep, WriterDep

router = APIRouter(prefix="/health", tags=["health"])


class HealthPublic(SQLModel):
    status: str
    """ok | degraded (the database is away; records are queued in memory)"""
    database: str
    """ok | down"""
    database_error: str | None = None
    nav: dict[str, Any]
    writer: dict[str, Any]
    subscribers: int


@router.get("", response_model=HealthPublic)
def read_health(
    session: SessionDep, service: ServiceDep, writer: WriterDep, hub: HubDep
) -> HealthPublic:
    """Database reachability, nav loop figures, writer queue and live subscribers."""
    error = None
    try:
        session.exec(text("SELECT 1"))  # type: ignore[call-overload]
    except SQLAlchemyError as exc:
        error = f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
    wstats = writer.stats()
    ok = error is None and wstats.healthy
    return HealthPublic(
        status="ok" if ok else "degraded",
        database="ok" if error is None else "down",
        database_error=error or wstats.last_error,
        nav={
            "running": service.running,
            "pid": getattr(service, "pid", None),
            "exitcode": getattr(service, "exitcode", None),
            **service.describe(),
            **service.stats().as_dict(),
        },
        writer=wstats.__dict__,
        subscribers=hub.subscribers,
    )
