"""The robot's extent toward a neighbour, for ORCA with a rectangular robot.

ORCA models every agent as a disc. A disc that circumscribes a 0.5 m x 1.1 m footprint
(0.61 m) doubles the robot's width: it cannot pass a person closer than 0.86 m side to
side, though the real robot would clear them by 0.4 m, and so it stalls in gaps the
planner (which knows the real width) sends it through.

Instead, the robot's radius toward each person depends on the relative motion, in the
robot's frame:

- when the person will be passed (the relative trajectory's closest approach lies
  farther than ``clearance``, the half-width plus their radius plus a margin): the
  footprint's extent toward that closest-approach point, which is what has to clear
  them (the half-width when moving straight past; more when the robot is turned).
- otherwise (on a collision course, at rest relative to each other, or moving apart):
  the footprint's extent along the current bearing to them.

Both are maximised over a small angular margin (the robot turns, the person moves).
It never exceeds the circumscribed radius.
"""

from __future__ import annotations

import numpy as np

from navcore.control.vec import clamp, row_norm
from navcore.types import FloatArray


def footprint_extent(
    bearing: FloatArray, half_length: float, half_width: float, *, margin: float = 0.35
) -> FloatArray:
    """(N,) distance from the centre of a rectangle to its edge along ``bearing`` (relative
    to the long axis) [m], the largest over ``bearing +- margin`` [rad]."""
    b = np.asarray(bearing, dtype=np.float64)
    corner = np.arctan2(half_width, half_length)
    a = np.abs(np.arctan2(np.sin(b), np.cos(b)))  # [0, pi]
    a = np.minimum(a, np.pi - a)  # symmetric front/back: [0, pi/2]
    lo, hi = clamp(a - margin, 0.0, np.pi / 2), clamp(a + margin, 0.0, np.pi / 2)

    def extent(x: FloatArray) -> FloatArray:
        c = np.maximum(np.abs(np.cos(x)), 1e-12)
        s = np.maximum(np.abs(np.sin(x)), 1e-12)
        return np.minimum(half_length / c, half_width / s)

    # Between two bearings the extent is largest at an end, or at the corner if inside.
    around = np.maximum(extent(lo), extent(hi))
    has_corner = (lo <= corner) & (corner <= hi)
    return np.where(has_corner, np.hypot(half_length, half_width), around)


def neighbour_extent(
    rel_robot: FloatArray,
    rel_velocity: FloatArray,
    half_length: float,
    half_width: float,
    *,
    clearance: float,
    margin: float = 0.35,
) -> FloatArray:
    """(N,) the robot's radius toward neighbours.

    rel_robot: (N, 2) their positions relative to the robot, in the robot frame [m];
    rel_velocity: (N, 2) the robot's velocity relative to theirs, robot frame [m/s];
    clearance: closest approach beyond which a neighbour counts as passed [m].
    """
    rel = np.asarray(rel_robot, dtype=np.float64).reshape(-1, 2)
    vr = np.asarray(rel_velocity, dtype=np.float64).reshape(-1, 2)
    speed = row_norm(vr)
    u = vr / np.maximum(speed, 1e-9)[:, None]
    ahead = np.sum(rel * u, axis=1)
    closest = rel - ahead[:, None] * u  # closest approach if the relative motion goes on
    passing = (speed > 0.05) & (ahead > 0.0) & (row_norm(closest) >= clearance)
    toward = np.where(passing[:, None], closest, rel)
    bearing = np.arctan2(toward[:, 1], toward[:, 0])
    return footprint_extent(bearing, half_length, half_width, margin=margin)
