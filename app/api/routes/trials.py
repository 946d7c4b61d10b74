"""Trials: start, stop, list, read one (metrics and events), samples, selections, export."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path, Query, Request, status
from fastapi.responses import Response, StreamingResponse
from sqlmodel import col, func, select

from app.api.deps import (
    OperatorDep,
    ReadCacheDep,
    ReaderDep,
    ServiceDep,
    SessionDep,
    SettingsDep,
    run_command,
)
from app.models import (
    EventPublic,
    OperatorEvent,
    Sample,
    SamplePublic,
    SamplesPublic,
    SelectionEntry,
    SelectionPublic,
    SelectionsPublic,
    Trial,
    TrialCreate,
    TrialDetail,
    TrialPublic,
    TrialsPublic,
    TrialStatus,
)
from app.nav.commands import CommandError, InvalidCommand, StartTrial, StopTrial
from app.storage import exports

router = APIRouter(prefix="/trials", tags=["trials"], dependencies=[ReaderDep])

NOT_FOUND = {404: {"description": "no such trial"}}
TrialId = Annotated[int, Path(ge=1, le=2_147_483_647)]


def _get_trial(session: SessionDep, trial_id: int) -> Trial:
    trial = session.get(Trial, trial_id)
    if trial is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"trial {trial_id} not found")
    return trial


@router.post(
    "",
    response_model=TrialPublic,
    status_code=status.HTTP_201_CREATED,
    responses={409: {"description": "a trial is running, or e-stopped"}},
)
async def create_trial(
    body: TrialCreate,
    session: SessionDep,
    service: ServiceDep,
    operator: OperatorDep,
    settings: SettingsDep,
) -> Any:
    """Start a trial: load the scenario with the seed and drive to its goal."""
    names = [n for n, _ in service.factory.scenarios()]
    if body.scenario not in names:
        raise InvalidCommand(f"unknown scenario '{body.scenario}' (known: {', '.join(names)})")
    selectors = service.factory.selectors()
    selector = body.selector or (body.method if body.method in selectors else service.selector)
    if selector not in selectors:
        raise InvalidCommand(f"unknown selector '{selector}' (known: {', '.join(selectors)})")
    trial = Trial(
        scenario=body.scenario,
        method=body.method,
        selector=selector,
        seed=body.seed,
        notes=body.notes,
        config=body.config,
        status=TrialStatus.running,
    )
    session.add(trial)
    session.commit()
    session.refresh(trial)
    assert trial.id is not None
    cmd = StartTrial(
        trial_id=trial.id,
        scenario=body.scenario,
        method=body.method,
        selector=selector,
        seed=body.seed,
        config=body.config,
        who=operator.name,
    )
    try:
        await run_command(service, cmd, settings.COMMAND_TIMEOUT)
    except CommandError:
        session.delete(trial)  # it never ran
        session.commit()
        raise
    session.refresh(trial)
    return trial


@router.post(
    "/{trial_id}/stop",
    response_model=TrialPublic,
    responses={**NOT_FOUND, 409: {"description": "the trial is not running"}},
)
async def stop_trial(
    trial_id: TrialId,
    session: SessionDep,
    service: ServiceDep,
    operator: OperatorDep,
    settings: SettingsDep,
) -> Any:
    """Stop the running trial; its metrics are computed from what was logged."""
    trial = _get_trial(session, trial_id)
    if trial.status != TrialStatus.running or service.trial_id != trial_id:
        raise HTTPException(status.HTTP_409_CONFLICT, f"trial {trial_id} is not running")
    values = await run_command(
        service, StopTrial(trial_id=trial_id, who=operator.name), settings.COMMAND_TIMEOUT
    )
    public = TrialPublic.model_validate(trial).model_dump()
    return TrialPublic.model_validate({**public, **values})


@router.get("", response_model=TrialsPublic)
async def read_trials(
    session: SessionDep,
    cache: ReadCacheDep,
    offset: Annotated[int, Query(ge=0, le=2_147_483_647)] = 0,
    limit: Annotated[int, Query(ge=1, le=1000)] = 50,
    scenario: Annotated[str | None, Query(max_length=100)] = None,
    method: Annotated[str | None, Query(max_length=100)] = None,
    status_: Annotated[TrialStatus | None, Query(alias="status")] = None,
) -> Any:
    """Trials, newest first, filtered by scenario, method and status."""

    def read() -> bytes:
        where = []
        if scenario is not None:
            where.append(Trial.scenario == scenario)
        if method is not None:
            where.append(Trial.method == method)
        if status_ is not None:
            where.append(Trial.status == status_)
        count = session.exec(select(func.count()).select_from(Trial).where(*where)).one()
        rows = session.exec(
            select(Trial).where(*where).order_by(col(Trial.id).desc()).offset(offset).limit(limit)
        ).all()
        page = TrialsPublic(data=[TrialPublic.model_validate(r) for r in rows], count=count)
        return page.model_dump_json().encode()

    key = ("trials", offset, limit, scenario, method, status_)
    return Response(await cache.aget(key, read), media_type="application/json")


@router.get("/{trial_id}", response_model=TrialDetail, responses=NOT_FOUND)
async def read_trial(
    trial_id: TrialId, session: SessionDep, service: ServiceDep, cache: ReadCacheDep
) -> Any:
    """One trial with its metrics (running values while live), counts and events."""

    def read() -> tuple[TrialDetail, bytes]:
        trial = _get_trial(session, trial_id)
        events = session.exec(
            select(OperatorEvent)
            .where(OperatorEvent.trial_id == trial_id)
            .order_by(col(OperatorEvent.id))
        ).all()
        samples, selections = session.exec(  # both counts in one statement
            select(
                select(func.count())
                .select_from(Sample)
                .where(Sample.trial_id == trial_id)
                .scalar_subquery(),
                select(func.count())
                .select_from(SelectionEntry)
                .where(SelectionEntry.trial_id == trial_id)
                .scalar_subquery(),
            )
        ).one()
        detail = TrialDetail.model_validate(
            trial,
            update={
                "events": [EventPublic.model_validate(e) for e in events],
                "samples": samples,
                "selections": selections,
            },
        )
        return detail, detail.model_dump_json().encode()

    detail, body = await cache.aget(("trial", trial_id), read)
    live = service.live_metrics(trial_id)
    if live is not None and detail.status == TrialStatus.running:
        current = TrialDetail.model_validate({**detail.__dict__, **live, "live": True})
        body = current.model_dump_json().encode()
    return Response(body, media_type="application/json")


@router.get("/{trial_id}/samples", response_model=SamplesPublic, responses=NOT_FOUND)
def read_samples(
    trial_id: TrialId,
    session: SessionDep,
    offset: Annotated[int, Query(ge=0, le=2_147_483_647)] = 0,
    limit: Annotated[int, Query(ge=1, le=10_000)] = 1000,
) -> Any:
    """The trial's samples in order (robot pose and velocity, people, status)."""
    _get_trial(session, trial_id)
    count = session.exec(
        select(func.count()).select_from(Sample).where(Sample.trial_id == trial_id)
    ).one()
    rows = session.exec(
        select(Sample)
        .where(Sample.trial_id == trial_id)
        .order_by(col(Sample.seq))
        .offset(offset)
        .limit(limit)
    ).all()
    return SamplesPublic(data=[SamplePublic.model_validate(r) for r in rows], count=count)


@router.get("/{trial_id}/selections", response_model=SelectionsPublic, responses=NOT_FOUND)
def read_trial_selections(
    trial_id: TrialId,
    session: SessionDep,
    offset: Annotated[int, Query(ge=0, le=2_147_483_647)] = 0,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
) -> Any:
    """The path choices made during the trial, oldest first."""
    _get_trial(session, trial_id)
    where = SelectionEntry.trial_id == trial_id
    count = session.exec(select(func.count()).select_from(SelectionEntry).where(where)).one()
    rows = session.exec(
        select(SelectionEntry)
        .where(where)
        .order_by(col(SelectionEntry.id))
        .offset(offset)
        .limit(limit)
    ).all()
    return SelectionsPublic(data=[SelectionPublic.model_validate(r) for r in rows], count=count)


@router.get(
    "/{trial_id}/export.jsonl",
    response_class=StreamingResponse,
    responses={**NOT_FOUND, 200: {"content": {"application/x-ndjson": {}}}},
)
def export_trial_jsonl(trial_id: TrialId, session: SessionDep, request: Request) -> Any:
    """The trial as a navcore episode log (JSON Lines: header, samples, selections, events)."""
    trial = _get_trial(session, trial_id)
    return StreamingResponse(
        exports.iter_jsonl(request.app.state.engine, trial),
        media_type="application/x-ndjson",
        headers={"Content-Disposition": f'attachment; filename="trial-{trial_id}.jsonl"'},
    )


@router.get(
    "/{trial_id}/export.csv",
    response_class=StreamingResponse,
    responses={**NOT_FOUND, 200: {"content": {"text/csv": {}}}},
)
def export_trial_csv(trial_id: TrialId, session: SessionDep, request: Request) -> Any:
    """The trial's samples as CSV (people as a JSON column)."""
    _get_trial(session, trial_id)
    return StreamingResponse(
        exports.iter_csv(request.app.state.engine, trial_id),
        media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="trial-{trial_id}.csv"'},
    )
