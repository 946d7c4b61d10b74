"""Safety: e-stop, resume, pause, manual/auto mode, and manual driving over a WebSocket.

E-stop and resume are always available to an operator. Manual driving
(``/api/safety/manual``) needs the operator token: in the query (``?token=``), the
``Authorization`` header, or a first message ``{"token": "..."}``. Each message
``{"v": m/s, "w": rad/s}`` is the velocity until the next one; with no message for
DEADMAN_TIMEOUT (0.5 s) the robot stops, and it stops at once when the client leaves.
"""

from __future__ import annotations

import asyncio
import json
import time
from typing import Any, Literal

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from pydantic import ConfigDict, ValidationError
from sqlmodel import SQLModel

from app.api.deps import OperatorDep, ReaderDep, ServiceDep, SettingsDep, run_command
from app.api.ws import authenticate_ws
from app.nav.commands import (
    CommandError,
    EStop,
    ManualSession,
    ManualVelocity,
    Pause,
    Resume,
    SetMode,
)

router = APIRouter(prefix="/safety", tags=["safety"])


class ModeChange(SQLModel):
    mode: Literal["auto", "manual"]


class SafetyPublic(SQLModel):
    estop: bool | None = None
    paused: bool | None = None
    mode: str | None = None
    previous: str | None = None


class ManualDrive(SQLModel):
    model_config = ConfigDict(allow_inf_nan=False, extra="forbid")  # type: ignore[assignment]

    v: float
    """forward speed [m/s]"""
    w: float = 0.0
    """yaw rate [rad/s]"""


@router.post("/estop", response_model=SafetyPublic, dependencies=[ReaderDep])
async def create_estop(service: ServiceDep, operator: OperatorDep, settings: SettingsDep) -> Any:
    """Emergency stop: command zero now, refuse goals until resumed."""
    return await run_command(service, EStop(who=operator.name), settings.COMMAND_TIMEOUT)


@router.post("/resume", response_model=SafetyPublic, dependencies=[ReaderDep])
async def create_resume(service: ServiceDep, operator: OperatorDep, settings: SettingsDep) -> Any:
    """Clear the e-stop and the pause."""
    return await run_command(service, Resume(who=operator.name), settings.COMMAND_TIMEOUT)


@router.post("/pause", response_model=SafetyPublic, dependencies=[ReaderDep])
async def create_pause(service: ServiceDep, operator: OperatorDep, settings: SettingsDep) -> Any:
    """Freeze the simulation (a real robot stands still) until resumed."""
    return await run_command(service, Pause(who=operator.name), settings.COMMAND_TIMEOUT)


@router.post("/mode", response_model=SafetyPublic, dependencies=[ReaderDep])
async def update_mode(
    body: ModeChange, service: ServiceDep, operator: OperatorDep, settings: SettingsDep
) -> Any:
    """Switch between autonomous (auto) and manual driving."""
    cmd = SetMode(mode=body.mode, who=operator.name)
    return await run_command(service, cmd, settings.COMMAND_TIMEOUT)


@router.websocket("/manual")
async def drive_manual(websocket: WebSocket, service: ServiceDep, settings: SettingsDep) -> None:
    """Manual driving: {"v", "w"} messages; the dead-man rule stops the robot."""
    await websocket.accept()
    who = await authenticate_ws(websocket, settings, write=True)
    if who is None:
        return
    timeout = settings.COMMAND_TIMEOUT
    await run_command(service, ManualSession(connected=True, who=who), timeout)
    try:
        await websocket.send_json(
            {"type": "ready", "deadman": settings.DEADMAN_TIMEOUT, "mode": service.mode}
        )
        while True:
            text = await websocket.receive_text()
            received = time.monotonic()
            try:
                drive = ManualDrive.model_validate(json.loads(text))
            except (ValueError, ValidationError) as exc:
                await websocket.send_json({"type": "error", "status": 422, "detail": str(exc)})
                continue
            cmd = ManualVelocity(v=drive.v, w=drive.w, received=received, who=who)
            try:
                await run_command(service, cmd, timeout)
            except CommandError as exc:
                await websocket.send_json(
                    {"type": "error", "status": exc.status_code, "detail": str(exc)}
                )
    except WebSocketDisconnect:
        pass
    finally:
        # the driver is gone: stop now rather than after the dead-man time
        future = service.submit(ManualSession(connected=False, who=who))
        await asyncio.wrap_future(future)
