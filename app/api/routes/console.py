"""What the browser console needs besides the live state: its settings, the static map
of a scenario, and a check of the operator token (sign-in)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Query, Request
from sqlmodel import SQLModel

from app.api.deps import OperatorDep, ReaderDep, ServiceDep, SettingsDep
from app.nav.commands import NotFound
from app.viewer.world import scenario_map

router = APIRouter(prefix="/console", tags=["console"], dependencies=[ReaderDep])


class ConsoleConfig(SQLModel):
    token_required: bool
    """writes need the operator token (else loopback clients may write)"""
    selectors: list[str]
    viser_port: int | None
    """port of the 3D view on this host; null when it is not running"""
    deadman: float
    """[s] manual driving stops after this long without a command"""
    max_speed: float
    """[m/s] manual driving limit"""
    max_yaw_rate: float
    """[rad/s] manual driving limit"""


class SessionPublic(SQLModel):
    operator: str
    """the name writes are logged under"""
    write: bool = True


@router.get("/config", response_model=ConsoleConfig)
async def read_console_config(request: Request, service: ServiceDep, settings: SettingsDep) -> Any:
    """Console settings: whether a token is needed, selectors, the 3D view's port, limits."""
    viewer = getattr(request.app.state, "viewer", None)
    port = getattr(viewer, "port", None) if viewer is not None else None
    return ConsoleConfig(
        token_required=settings.operator_token is not None,
        selectors=service.factory.selectors(),
        viser_port=int(port) if port else None,
        deadman=settings.DEADMAN_TIMEOUT,
        max_speed=settings.MANUAL_MAX_SPEED,
        max_yaw_rate=settings.MANUAL_MAX_YAW_RATE,
    )


@router.get("/map", responses={404: {"description": "no such scenario, or no map for it"}})
def read_map(
    service: ServiceDep, scenario: Annotated[str | None, Query(max_length=100)] = None
) -> dict[str, Any]:
    """Walls, props, bounds, start, goal and robot footprint of a scenario (default: the
    loaded one, with the running simulator's bounds and robot size)."""
    loaded = service.scenario
    if scenario is None or scenario == loaded:
        world = service.loaded_map()
        if world is not None:
            return world
        scenario = loaded
    names = [n for n, _ in service.factory.scenarios()]
    if scenario is None or scenario not in names:
        if scenario is None:
            raise NotFound("no scenario is loaded")
        raise NotFound(f"unknown scenario '{scenario}' (known: {', '.join(names)})")
    return scenario_map(scenario)


@router.get(
    "/session",
    response_model=SessionPublic,
    responses={401: {"description": "no token"}, 403: {"description": "wrong token"}},
)
async def read_session(operator: OperatorDep) -> Any:
    """Whether this client may write (the operator token, or loopback without a token)."""
    return SessionPublic(operator=operator.name)
