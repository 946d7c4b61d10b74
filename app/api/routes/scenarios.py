"""Scenarios: what can be loaded, and loading one with a selector and config sections."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from sqlmodel import Field, SQLModel

from app.api.deps import OperatorDep, ReaderDep, ServiceDep, SettingsDep, run_command
from app.nav.commands import LoadScenario

router = APIRouter(prefix="/scenarios", tags=["scenarios"], dependencies=[ReaderDep])


class ScenarioPublic(SQLModel):
    name: str
    description: str


class ScenarioLoad(SQLModel):
    scenario: str = Field(min_length=1, max_length=100)
    selector: str | None = Field(default=None, min_length=1, max_length=100)
    """vlm | social | shortest | oracle; unset = the server's"""
    config: dict[str, Any] | None = None
    """config sections merged over the server's config file, e.g. {"planner": {...}}"""
    seed: int | None = Field(default=None, ge=0, le=2_147_483_647)


class ServiceState(SQLModel):
    scenario: str | None
    selector: str | None
    seed: int
    mode: str
    estop: bool
    paused: bool
    trial_id: int | None = None


@router.get("", response_model=list[ScenarioPublic])
async def read_scenarios(service: ServiceDep) -> list[ScenarioPublic]:
    """The scenarios the simulator can load."""
    return [ScenarioPublic(name=n, description=d) for n, d in service.factory.scenarios()]


@router.post("/load", response_model=ServiceState)
async def load_scenario(
    body: ScenarioLoad, service: ServiceDep, operator: OperatorDep, settings: SettingsDep
) -> Any:
    """Load a scenario (fresh episode) with a selector and config; refused during a trial."""
    cmd = LoadScenario(
        scenario=body.scenario,
        selector=body.selector,
        config=body.config,
        seed=body.seed,
        who=operator.name,
    )
    return await run_command(service, cmd, settings.COMMAND_TIMEOUT)
