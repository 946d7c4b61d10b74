"""The API router (mounted at /api) and the error mapping shared by all routes."""

from __future__ import annotations

import logging

from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import JSONResponse
from sqlalchemy.exc import DBAPIError, IntegrityError, OperationalError

from app.api.routes import (
    camera,
    goals,
    health,
    live,
    safety,
    scenarios,
    selections,
    state,
    trials,
)
from app.nav.commands import CommandError

log = logging.getLogger(__name__)

api_router = APIRouter()
for module in (health, scenarios, state, goals, trials, selections, safety, live, camera):
    api_router.include_router(module.router)


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(CommandError)
    async def command_error(_request: Request, exc: CommandError) -> JSONResponse:
        return JSONResponse(status_code=exc.status_code, content={"detail": str(exc)})

    @app.exception_handler(OperationalError)
    @app.exception_handler(DBAPIError)
    async def database_error(_request: Request, exc: Exception) -> JSONResponse:
        if isinstance(exc, IntegrityError):
            return JSONResponse(status_code=409, content={"detail": "conflicting database row"})
        log.warning("database unavailable: %s", str(exc).splitlines()[0])
        return JSONResponse(
            status_code=503,
            content={"detail": f"database unavailable: {str(exc).splitlines()[0]}"},
        )
