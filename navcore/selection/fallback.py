"""Falling back when a selector fails, and skipping selection when nobody is in view.

``FallbackSelector(primary, fallbacks)`` tries the primary (e.g. the VLM) and, when it
raises a ``SelectorError`` (unreachable, too slow, or an answer naming no valid path),
the fallbacks in order (e.g. social, then shortest). The answer then carries source
"fallback", the name of the selector that answered, and ``fallback_reason``: why the
ones before it failed. Other exceptions are bugs and propagate.

The paper's system does not ask the model when nobody is in view. The stack applies the
rule itself: ``people_in_view(people, camera, robot)`` is False -> follow the shortest
candidate (``skip_selection(request)`` builds that answer); ``needs_selection(request)``
is the same test on a request.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from navcore.errors import SelectorError, SelectorUnavailable
from navcore.perception.camera import CameraModel, project_world
from navcore.selection.base import Selector, make_selection, shortest_index
from navcore.types import HumanState, Pose2D, Selection, SelectionRequest


class FallbackSelector:
    """Try ``primary``, then each fallback in turn, until one answers."""

    def __init__(self, primary: Selector, fallbacks: Selector | Sequence[Selector]) -> None:
        chain = [fallbacks] if not isinstance(fallbacks, Sequence) else list(fallbacks)
        if not chain:
            raise ValueError("a FallbackSelector needs at least one fallback")
        self.primary = primary
        self.fallbacks = tuple(chain)
        self.name = ">".join(s.name for s in (primary, *self.fallbacks))

    def select(self, request: SelectionRequest) -> Selection:
        t0 = time.perf_counter()
        reasons: list[str] = []
        for k, selector in enumerate((self.primary, *self.fallbacks)):
            try:
                selection = selector.select(request)
            except SelectorError as exc:
                reasons.append(f"{selector.name}: {type(exc).__name__}: {exc}")
                continue
            if k == 0:
                return selection
            return replace(
                selection,
                source="fallback",
                fallback_reason="; ".join(reasons),
                latency=time.perf_counter() - t0,
            )
        raise SelectorUnavailable("every selector failed: " + "; ".join(reasons))

    def reset(self) -> None:
        for s in (self.primary, *self.fallbacks):
            reset = getattr(s, "reset", None)
            if callable(reset):
                reset()

    def close(self) -> None:
        for s in (self.primary, *self.fallbacks):
            close = getattr(s, "close", None)
            if callable(close):
                close()


def people_in_view(
    people: Sequence[HumanState],
    camera: CameraModel | None,
    robot: Pose2D,
    *,
    max_range: float = 12.0,
    half_fov: float = np.deg2rad(60.0),
) -> bool:
    """Whether any perceived person is in the camera's view within ``max_range`` [m].

    With a camera, a person counts when their registered 3D point (at height ``z``) or
    their feet project inside the image; without one, when they are within ``half_fov``
    [rad] of the robot's heading.
    """
    if not people:
        return False
    xy = np.array([p.position for p in people], dtype=np.float64).reshape(-1, 2)
    local = robot.inverse_transform_points(xy)
    near = np.hypot(local[:, 0], local[:, 1]) <= max_range
    if camera is None:
        bearing = np.abs(np.arctan2(local[:, 1], local[:, 0]))
        return bool(np.any(near & (local[:, 0] > 0) & (bearing <= half_fov)))
    z = np.array([p.z for p in people], dtype=np.float64)
    pts = np.vstack([np.column_stack([xy, z]), np.column_stack([xy, np.zeros(len(xy))])])
    _, ok, _ = project_world(camera, robot.matrix4(), pts)
    seen = ok[: len(xy)] | ok[len(xy) :]
    return bool(np.any(seen & near))


def needs_selection(request: SelectionRequest) -> bool:
    """False when the request leaves nothing to decide: one candidate, or nobody in view."""
    if len(request.candidates) <= 1:
        return False
    return people_in_view(request.people, request.camera, request.robot)


def skip_selection(request: SelectionRequest) -> Selection:
    """The answer used when nobody is in view: the shortest candidate."""
    if not request.candidates:
        raise SelectorUnavailable("no candidates to choose from")
    return make_selection(
        request,
        shortest_index(request.candidates),
        source="builtin",
        selector="shortest",
        rationale="Nobody is in view, so the shortest path is taken.",
    )
