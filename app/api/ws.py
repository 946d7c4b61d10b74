"""WebSocket authentication (same rules as HTTP: reads on loopback, writes need the token).

The token may come as ``?token=`` in the URL, an ``Authorization: Bearer`` header, or,
when neither is given and one is needed, a first message ``{"token": "..."}``. A refused
client gets an error message and the close code 4401 (missing) or 4403 (wrong).
"""

from __future__ import annotations

import asyncio
import json

from fastapi import WebSocket

from app.api.deps import AuthError, check_token
from app.core.config import Settings
from app.core.security import bearer_token, client_is_loopback

FIRST_MESSAGE_TIMEOUT = 5.0
"""[s] to send the token message"""


async def authenticate_ws(websocket: WebSocket, settings: Settings, *, write: bool) -> str | None:
    """The operator's name when allowed; None after refusing and closing the socket."""
    token = websocket.query_params.get("token") or bearer_token(
        websocket.headers.get("authorization")
    )
    loopback = client_is_loopback(websocket.client.host if websocket.client else None)
    needs_token = not loopback or (write and settings.operator_token is not None)
    if token is None and needs_token:
        try:
            text = await asyncio.wait_for(websocket.receive_text(), FIRST_MESSAGE_TIMEOUT)
            first = json.loads(text)
            token = str(first["token"]) if isinstance(first, dict) and "token" in first else None
        except (TimeoutError, ValueError, KeyError):
            token = None
    try:
        how = check_token(settings, token, loopback=loopback, write=write)
    except AuthError as exc:
        await websocket.send_json(
            {"type": "error", "status": exc.status_code, "detail": exc.detail}
        )
        await websocket.close(code=4000 + exc.status_code, reason=str(exc.detail))
        return None
    name = (websocket.headers.get("x-operator") or "").strip()[:100]
    return name or ("operator" if how == "token" else "local")
