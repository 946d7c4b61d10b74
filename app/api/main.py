"""The API router (mounted at /api) and the error mapping shared by all routes."""

from __future__ import annotations

import logging
import math
from typing import Any

from fastapi import APIRouter, FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from sqlalchemy.exc import DataError, DBAPIError, IntegrityError, OperationalError

from app.api.routes import (
    camera,
    console,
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
for module in (health, scenarios, state, goals, trials, selections, safety, live, camera, console):
    api_router.include_router(module.router)


def _strict_json(value: Any) -> Any:
    """Replace NaN and infinities (which JSON cannot carry) by their names."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _strict_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict_json(v) for v in value]
    return value


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def validation_error(_request: Request, exc: RequestValidationError) -> JSONResponse:
        # the default handler echoes the input, and a NaN in it would make a 500
        detail = _strict_json(jsonable_encoder(exc.errors()))
        return JSONResponse(status_code=422, content={"detail": detail})

    @app.exception_handler(CommandError)
    async def command_error(_request: Request, exc: CommandError) -> JSONResponse:
        return JSONResponse(status_code=exc.status_code, content={"detail": str(exc)})

    @app.exception_handler(OperationalError)
    @app.exception_handler(DBAPIError)
    async def database_error(_request: Request, exc: Exception) -> JSONResponse:
        if isinstance(exc, IntegrityError):
            return JSONResponse(status_code=409, content={"detail": "conflicting database row"})
        if isinstance(exc, DataError):  # e.g. a NUL character, which PostgreSQL refuses
            return JSONResponse(
                status_code=422,
                content={"detail": f"value refused by the database: {str(exc).splitlines()[0]}"},
            )
        log.warning("database unavailable: %s", str(exc).splitlines()[0])
        return JSONResponse(
            status_code=503,
            content={"detail": f"database unavailable: {str(exc).splitlines()[0]}"},
        )
