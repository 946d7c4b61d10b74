"""Sub-goals on the followed path, and the preferred velocity towards them.

The robot's position is projected onto the path (the closest point of any segment, ties
to the earliest), and the sub-goal is the point a fixed arc length (the look-ahead,
1.5 m by default) further along it, or the path's end when less remains (pure-pursuit
style carrot, as the paper follows its path's waypoints as sub-goals). The preferred
velocity points at the sub-goal at full speed, slowing linearly inside ``slow_radius`` of
the path's end, and is zero within ``goal_tolerance`` of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navcore.control.vec import clamp, row_norm
from navcore.types import FloatArray


@dataclass(frozen=True)
class PathProjection:
    point: FloatArray
    """(2,) closest point of the path [m]"""
    arclength: float
    """arc length from the path's start to ``point`` [m]"""
    distance: float
    """distance from the query position to ``point`` [m]"""
    remaining: float
    """arc length from ``point`` to the path's end [m]"""


def _as_path(path: FloatArray) -> FloatArray:
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if len(p) == 0:
        raise ValueError("the followed path has no points")
    return p


def project_onto_path(path: FloatArray, position: FloatArray) -> PathProjection:
    """Closest point of the (M, 2) polyline ``path`` to ``position`` (2,)."""
    p = _as_path(path)
    q = np.asarray(position, dtype=np.float64)
    if len(p) == 1:
        return PathProjection(p[0].copy(), 0.0, float(np.linalg.norm(q - p[0])), 0.0)
    a, b = p[:-1], p[1:]
    ab = b - a
    seg_len = row_norm(ab)
    denom = np.maximum(seg_len * seg_len, 1e-18)
    t = clamp(np.einsum("ij,ij->i", q - a, ab) / denom, 0.0, 1.0)
    closest = a + t[:, None] * ab
    d = row_norm(closest - q)
    k = int(np.argmin(d))
    start = np.concatenate([[0.0], np.cumsum(seg_len)])
    s = float(start[k] + t[k] * seg_len[k])
    return PathProjection(closest[k], s, float(d[k]), float(start[-1] - s))


def point_at_arclength(path: FloatArray, s: float) -> FloatArray:
    """(2,) the point at arc length ``s`` [m] along the path (clamped to its ends)."""
    p = _as_path(path)
    if len(p) == 1:
        return p[0].copy()
    seg_len = row_norm(np.diff(p, axis=0))
    start = np.concatenate([[0.0], np.cumsum(seg_len)])
    s = min(max(s, 0.0), float(start[-1]))
    return np.array([np.interp(s, start, p[:, 0]), np.interp(s, start, p[:, 1])])


def lookahead_point(
    path: FloatArray, position: FloatArray, lookahead: float = 1.5
) -> tuple[FloatArray, PathProjection]:
    """The sub-goal ``lookahead`` [m] along the path from the robot's projection onto it."""
    proj = project_onto_path(path, position)
    return point_at_arclength(path, proj.arclength + lookahead), proj


def preferred_velocity(
    position: FloatArray,
    subgoal: FloatArray,
    goal: FloatArray,
    *,
    max_speed: float,
    slow_radius: float = 1.0,
    goal_tolerance: float = 0.2,
) -> FloatArray:
    """(2,) velocity [m/s] towards ``subgoal``: ``max_speed``, scaled by
    ``distance_to_goal / slow_radius`` inside ``slow_radius`` of ``goal``, zero within
    ``goal_tolerance`` of it (or when the sub-goal is where the robot already is)."""
    q = np.asarray(position, dtype=np.float64)
    to_goal = float(np.linalg.norm(np.asarray(goal, dtype=np.float64) - q))
    if to_goal <= goal_tolerance:
        return np.zeros(2)
    d = np.asarray(subgoal, dtype=np.float64) - q
    n = float(np.linalg.norm(d))
    if n <= 1e-9:
        return np.zeros(2)
    speed = max_speed * min(1.0, to_goal / slow_radius) if slow_radius > 0 else max_speed
    return d / n * speed
