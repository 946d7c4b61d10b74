"""Goals in the map frame: refused with 422 (and why) off the map or in an obstacle."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from pydantic import ConfigDict
from sqlmodel import Field, SQLModel

from app.api.deps import OperatorDep, ReaderDep, ServiceDep, SettingsDep, run_command
from app.nav.commands import SetGoal

router = APIRouter(prefix="/goals", tags=["goals"], dependencies=[ReaderDep])


class GoalCreate(SQLModel):
    model_config = ConfigDict(allow_inf_nan=False)  # type: ignore[assignment]

    x: float = Field(ge=-1e6, le=1e6)
    """map frame [m]"""
    y: float = Field(ge=-1e6, le=1e6)
    """map frame [m]"""


class GoalPublic(SQLModel):
    goal: list[float]


@router.post(
    "",
    response_model=GoalPublic,
    responses={
        409: {"description": "the robot is e-stopped"},
        422: {"description": "outside the map or inside an obstacle"},
    },
)
async def create_goal(
    body: GoalCreate, service: ServiceDep, operator: OperatorDep, settings: SettingsDep
) -> Any:
    """Send the robot to a point of the map."""
    cmd = SetGoal(x=body.x, y=body.y, who=operator.name)
    return await run_command(service, cmd, settings.COMMAND_TIMEOUT)
