"""Typed dependencies: the settings, a database session, the nav service, the operator.

The cheap ones (the database session too) are ``async`` so that FastAPI runs them on
the event loop instead of hopping to the thread pool for every request.

``ReaderDep`` guards reads (open on loopback, the token from elsewhere); ``OperatorDep``
guards writes (the bearer token; without a configured token, loopback clients in
development). Missing credentials give 401, a wrong token 403.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from dataclasses import dataclass
from typing import Annotated, Any

from fastapi import Depends, Header, HTTPException, Request, status
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlmodel import Session
from starlette.requests import HTTPConnection

from app.core.config import Settings
from app.core.security import client_is_loopback, token_matches
from app.nav.commands import Command, ServiceUnavailable
from app.nav.hub import StreamHub
from app.nav.service import NavService
from app.storage.cache import ReadCache
from app.storage.images import ImageStore
from app.storage.writer import DbWriter

bearer_scheme = HTTPBearer(auto_error=False, description="ETIQUETTE_OPERATOR_TOKEN")


async def get_settings(conn: HTTPConnection) -> Settings:
    return conn.app.state.settings


async def get_session(request: Request) -> AsyncIterator[Session]:
    """A session for one request. Made and closed on the event loop (making one does no
    I/O; closing returns its connection to the pool), so that a sync endpoint costs one
    hop to the thread pool instead of three (enter, endpoint, exit): under load each hop
    waits for a worker thread to be scheduled."""
    session = Session(request.app.state.engine)
    try:
        yield session
    finally:
        session.close()


async def get_service(conn: HTTPConnection) -> NavService:
    service = getattr(conn.app.state, "service", None)
    if service is None:
        raise ServiceUnavailable("the nav service is not running")
    return service


async def get_hub(conn: HTTPConnection) -> StreamHub:
    return conn.app.state.hub


async def get_writer(conn: HTTPConnection) -> DbWriter:
    return conn.app.state.writer


async def get_images(conn: HTTPConnection) -> ImageStore:
    return conn.app.state.images


async def get_read_cache(conn: HTTPConnection) -> ReadCache:
    return conn.app.state.read_cache


SettingsDep = Annotated[Settings, Depends(get_settings)]
SessionDep = Annotated[Session, Depends(get_session)]
ServiceDep = Annotated[NavService, Depends(get_service)]
HubDep = Annotated[StreamHub, Depends(get_hub)]
WriterDep = Annotated[DbWriter, Depends(get_writer)]
ImagesDep = Annotated[ImageStore, Depends(get_images)]
ReadCacheDep = Annotated[ReadCache, Depends(get_read_cache)]
CredentialsDep = Annotated[HTTPAuthorizationCredentials | None, Depends(bearer_scheme)]


@dataclass(frozen=True)
class Operator:
    name: str
    """who, for the operator-event log (X-Operator header, else 'operator' / 'local')"""


class AuthError(HTTPException):
    def __init__(self, status_code: int, detail: str) -> None:
        headers = {"WWW-Authenticate": "Bearer"} if status_code == 401 else None
        super().__init__(status_code=status_code, detail=detail, headers=headers)


def check_token(settings: Settings, token: str | None, *, loopback: bool, write: bool) -> str:
    """'token' or 'loopback' when allowed, else raises AuthError (401 missing, 403 wrong)."""
    expected = settings.operator_token
    if token is not None:
        if expected is not None and token_matches(token, expected):
            return "token"
        raise AuthError(status.HTTP_403_FORBIDDEN, "invalid operator token")
    if loopback and (not write or expected is None):
        return "loopback"
    if expected is None:
        raise AuthError(status.HTTP_403_FORBIDDEN, "only loopback clients may use this server")
    raise AuthError(status.HTTP_401_UNAUTHORIZED, "an operator bearer token is required")


async def require_reader(conn: HTTPConnection, credentials: CredentialsDep) -> None:
    token = credentials.credentials if credentials is not None else None
    loopback = client_is_loopback(conn.client.host if conn.client else None)
    check_token(conn.app.state.settings, token, loopback=loopback, write=False)


async def require_operator(
    conn: HTTPConnection,
    credentials: CredentialsDep,
    x_operator: Annotated[str | None, Header(max_length=100)] = None,
) -> Operator:
    token = credentials.credentials if credentials is not None else None
    loopback = client_is_loopback(conn.client.host if conn.client else None)
    how = check_token(conn.app.state.settings, token, loopback=loopback, write=True)
    name = (x_operator or "").strip() or ("operator" if how == "token" else "local")
    return Operator(name=name)


ReaderDep = Depends(require_reader)
OperatorDep = Annotated[Operator, Depends(require_operator)]


async def run_command(service: NavService, command: Command, timeout: float) -> Any:
    """Submit a command to the nav thread and wait for its answer."""
    future = service.submit(command)
    try:
        return await asyncio.wait_for(asyncio.wrap_future(future), timeout)
    except TimeoutError:
        raise ServiceUnavailable(f"the nav service did not answer within {timeout:.0f} s") from None
