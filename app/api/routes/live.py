"""The live stream: every tick's snapshot over a WebSocket, at the tick rate.

The current snapshot is sent on connect, then each new one. A client that reads slower
than the loop ticks misses frames (bounded per-client queue); the loop never waits.
Reading is open on loopback; elsewhere the token is needed (see ``app.api.ws``).
"""

from __future__ import annotations

import asyncio
import contextlib

from fastapi import APIRouter, WebSocket, WebSocketDisconnect

from app.api.deps import HubDep, ServiceDep, SettingsDep
from app.api.ws import authenticate_ws

router = APIRouter(prefix="/live", tags=["live"])


@router.websocket("")
async def stream_live(
    websocket: WebSocket, service: ServiceDep, hub: HubDep, settings: SettingsDep
) -> None:
    """Tick snapshots (JSON text frames) until the client leaves."""
    await websocket.accept()
    if await authenticate_ws(websocket, settings, write=False) is None:
        return
    sub = hub.subscribe()
    try:
        latest = service.latest
        if latest is not None:
            await websocket.send_text(latest.text)

        async def send() -> None:
            while True:
                await websocket.send_text(await sub.next())

        async def receive() -> None:
            while True:
                message = await websocket.receive()
                if message["type"] == "websocket.disconnect":
                    return

        tasks = {asyncio.create_task(send()), asyncio.create_task(receive())}
        done, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        for task in pending:
            task.cancel()
        for task in pending:
            with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect):
                await task
        for task in done:
            with contextlib.suppress(WebSocketDisconnect, RuntimeError, OSError):
                task.result()
    except (WebSocketDisconnect, RuntimeError, OSError):
        pass  # the client left mid-send
    finally:
        hub.unsubscribe(sub)
