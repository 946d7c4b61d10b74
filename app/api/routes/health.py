"""Health: the database, the nav loop and the writer at a glance (open to everyone)."""

from __future__ import annotations

import asyncio
import os
import time
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Request
from sqlalchemy import text
from sqlalchemy.engine import Engine
from sqlalchemy.exc import SQLAlchemyError
from sqlmodel import Field, SQLModel
from starlette.concurrency import run_in_threadpool

from app.api.deps import HubDep, ServiceDep, WriterDep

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
    process: dict[str, Any] = Field(default_factory=dict)
    """the API process: pid, objects excluded from garbage collection (``GC_FREEZE``)"""


PING_TTL = 1.0
"""[s] a database ping's answer is reused for (monitors poll health many times a second)"""


class DatabasePing:
    """``SELECT 1`` on the engine, at most once per ``ttl``, off the event loop; concurrent
    callers share one ping."""

    def __init__(self, engine: Engine, ttl: float = PING_TTL) -> None:
        self.engine = engine
        self.ttl = ttl
        self._at = -float("inf")
        self._error: str | None = None
        self._lock = asyncio.Lock()

    def _ping(self) -> str | None:
        try:
            with self.engine.connect() as conn:
                conn.execute(text("SELECT 1"))
        except SQLAlchemyError as exc:
            return f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
        return None

    async def error(self) -> str | None:
        """None when the database answered within the last ``ttl``, else the error."""
        async with self._lock:
            if time.monotonic() - self._at >= self.ttl:
                self._error = await run_in_threadpool(self._ping)
                self._at = time.monotonic()
            return self._error


async def database_ping(request: Request) -> DatabasePing:
    state = request.app.state
    ping = getattr(state, "database_ping", None)
    if ping is None or ping.engine is not state.engine:
        ping = state.database_ping = DatabasePing(state.engine)
    return ping


@router.get("", response_model=HealthPublic)
async def read_health(
    request: Request,
    ping: Annotated[DatabasePing, Depends(database_ping)],
    service: ServiceDep,
    writer: WriterDep,
    hub: HubDep,
) -> HealthPublic:
    """Database reachability (pinged at most once a second), nav loop figures, writer
    queue and live subscribers."""
    error = await ping.error()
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
            "gc_frozen": getattr(service, "gc_frozen", None),
            **service.describe(),
            **service.stats().as_dict(),
        },
        writer=wstats.__dict__,
        subscribers=hub.subscribers,
        # counted once at the freeze: gc.get_freeze_count() walks the whole frozen list
        process={"pid": os.getpid(), "gc_frozen": getattr(request.app.state, "gc_frozen", 0)},
    )
