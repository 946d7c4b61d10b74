"""The current tick state (the same JSON document the live stream sends)."""

from __future__ import annotations

from fastapi import APIRouter, Response

from app.api.deps import ReaderDep, ServiceDep
from app.nav.commands import ServiceUnavailable

router = APIRouter(prefix="/state", tags=["state"], dependencies=[ReaderDep])

STATE_SCHEMA = {
    "type": "object",
    "description": "robot, command, goal, people, predictions, candidates, reference, "
    "followed path, selection, trial with running metrics, mode flags, loop figures",
}


@router.get(
    "",
    response_class=Response,
    responses={200: {"content": {"application/json": {"schema": STATE_SCHEMA}}}},
)
async def read_state(service: ServiceDep) -> Response:
    """The latest tick snapshot."""
    snap = service.latest
    if snap is None:
        raise ServiceUnavailable("no tick has run yet")
    return Response(content=snap.text, media_type="application/json")
