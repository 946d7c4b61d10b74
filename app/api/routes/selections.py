"""Selections: an operator's override (candidate index or own path), release, one record."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path, status
from fastapi.responses import FileResponse
from pydantic import ConfigDict
from sqlmodel import Field, SQLModel

from app.api.deps import (
    ImagesDep,
    OperatorDep,
    ReaderDep,
    ServiceDep,
    SessionDep,
    SettingsDep,
    run_command,
)
from app.models import SelectionEntry, SelectionPublic
from app.nav.commands import Override, Release

router = APIRouter(prefix="/selections", tags=["selections"], dependencies=[ReaderDep])

SelectionId = Annotated[int, Path(ge=1, le=2_147_483_647)]
Point = Annotated[list[Annotated[float, Field(ge=-1e6, le=1e6)]], Field(min_length=2, max_length=2)]


class OverrideCreate(SQLModel):
    model_config = ConfigDict(allow_inf_nan=False)  # type: ignore[assignment]

    index: int | None = Field(default=None, ge=0, le=1000)
    """0-based candidate index (the label shown is index + 1)"""
    path: list[Point] | None = Field(default=None, min_length=2, max_length=2000)
    """an operator's own path [[x, y], ...] in the map frame [m]"""
    hold: float | None = Field(default=None, gt=0.0, le=86_400.0)
    """keep the choice this long [s]; unset = until released"""
    plan_stamp: float | None = Field(default=None, ge=-1e12, le=1e12)
    """with ``index``: the ``plan_stamp`` of the state the choice was made on, so that the
    index means that candidate set even if the robot has replanned since (409 when that set
    is no longer kept); unset = the current set"""


class OverridePublic(SQLModel):
    index: int
    label: int
    source: str
    hold: float | None = None
    plan_stamp: float | None = None
    """the candidate set the index refers to"""
    path: list[list[float]]


class ReleasePublic(SQLModel):
    released: bool
    """whether an override was active"""


@router.post(
    "/override",
    response_model=OverridePublic,
    responses={
        409: {
            "description": "no candidates to choose from, or plan_stamp names a set no longer kept"
        },
        422: {"description": "neither or both of index and path; no such candidate"},
    },
)
async def create_override(
    body: OverrideCreate, service: ServiceDep, operator: OperatorDep, settings: SettingsDep
) -> Any:
    """Choose the path: a candidate index or a path, for a hold time or until released."""
    cmd = Override(
        index=body.index,
        path=body.path,
        hold=body.hold,
        plan_stamp=body.plan_stamp,
        who=operator.name,
    )
    return await run_command(service, cmd, settings.COMMAND_TIMEOUT)


@router.post("/release", response_model=ReleasePublic)
async def release_override(
    service: ServiceDep, operator: OperatorDep, settings: SettingsDep
) -> Any:
    """Give the choice back to the selector."""
    return await run_command(service, Release(who=operator.name), settings.COMMAND_TIMEOUT)


def _get_selection(session: SessionDep, selection_id: int) -> SelectionEntry:
    row = session.get(SelectionEntry, selection_id)
    if row is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"selection {selection_id} not found")
    return row


@router.get(
    "/{selection_id}",
    response_model=SelectionPublic,
    responses={404: {"description": "no such selection"}},
)
def read_selection(selection_id: SelectionId, session: SessionDep) -> Any:
    """One path choice with its candidates, rationale and image hash."""
    return _get_selection(session, selection_id)


@router.get(
    "/{selection_id}/image",
    response_class=FileResponse,
    responses={200: {"content": {"image/png": {}}}, 404: {"description": "no image stored"}},
)
def read_selection_image(selection_id: SelectionId, session: SessionDep, images: ImagesDep) -> Any:
    """The annotated camera image the choice was made on (PNG)."""
    row = _get_selection(session, selection_id)
    path = images.path(row.image_hash) if row.image_hash else None
    if path is None or not path.exists():
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"selection {selection_id} has no image")
    return FileResponse(path, media_type="image/png")
