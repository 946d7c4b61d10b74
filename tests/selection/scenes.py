"""Small hand-built situations for the selection tests: candidate paths and people."""

from __future__ import annotations

import math

import numpy as np

from navcore.geometry import polyline_length
from navcore.perception.camera import PinholeCamera, camera_mount
from navcore.types import Candidate, HumanState, Pose2D, SelectionRequest

GOAL = np.array([12.0, 0.0])


def candidate(index: int, points: np.ndarray) -> Candidate:
    pts = np.asarray(points, dtype=np.float64)
    return Candidate(index=index, points=pts, length=polyline_length(pts))


def bump(offset: float, x0: float = 3.0, x1: float = 9.0, n: int = 121) -> np.ndarray:
    """A path from the origin to (12, 0) that swings ``offset`` metres to the left
    (negative: right) between x0 and x1."""
    xs = np.linspace(0.0, 12.0, n)
    ys = np.zeros_like(xs)
    m = (xs > x0) & (xs < x1)
    ys[m] = offset * np.sin(np.pi * (xs[m] - x0) / (x1 - x0))
    return np.column_stack([xs, ys])


def candidates(*offsets: float) -> tuple[Candidate, ...]:
    """Candidates with the given swings, which must be ordered left to right."""
    assert list(offsets) == sorted(offsets, reverse=True)
    return tuple(candidate(i, bump(o)) for i, o in enumerate(offsets))


def person(
    pid: int,
    x: float,
    y: float,
    facing: float | None = None,
    *,
    velocity: tuple[float, float] = (0.0, 0.0),
    z: float = 1.0,
    facing_std: float = 0.1,
) -> HumanState:
    return HumanState(
        id=pid,
        position=np.array([x, y], dtype=np.float64),
        velocity=np.array(velocity, dtype=np.float64),
        stamp=0.0,
        dynamic=True,
        z=z,
        facing=facing,
        facing_std=facing_std if facing is not None else None,
    )


def request(cands, people=(), **kw) -> SelectionRequest:
    return SelectionRequest(
        stamp=kw.pop("stamp", 1.5),
        candidates=tuple(cands),
        robot=kw.pop("robot", Pose2D(0.0, 0.0, 0.0)),
        goal=GOAL,
        people=tuple(people),
        **kw,
    )


def level_camera() -> PinholeCamera:
    """640 x 480, f = 320 px, optical centre 1 m above the floor, 0.3 m ahead, level."""
    return PinholeCamera(T_robot_camera=camera_mount(height=1.0, forward=0.3, pitch=0.0))


UP, DOWN = math.pi / 2, -math.pi / 2
