"""The latest camera frame with the candidates drawn on it, as JPEG."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, Response, status

from app.api.deps import ReaderDep, ServiceDep

router = APIRouter(prefix="/camera", tags=["camera"], dependencies=[ReaderDep])


@router.get(
    "/latest.jpg",
    response_class=Response,
    responses={200: {"content": {"image/jpeg": {}}}, 404: {"description": "no image yet"}},
)
def read_camera(service: ServiceDep) -> Response:
    """The newest annotated camera image (the raw one before any request was drawn)."""
    latest = service.latest_jpeg()
    if latest is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, "no camera image yet")
    version, data = latest
    return Response(
        content=data,
        media_type="image/jpeg",
        headers={"Cache-Control": "no-store", "X-Image-Version": str(version)},
    )
