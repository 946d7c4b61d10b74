"""Where a plan starts and ends on the costmap grid (nav2's start/goal checks).

- A start in a lethal cell moves to the nearest free cell within ``start_radius``, else
  ``StartOccupied``; a start outside the costmap is ``StartOccupied`` too.
- A goal in a lethal cell moves to the nearest free cell within ``goal_radius``, else
  ``GoalOccupied``.
- A goal outside the costmap (the rolling window is smaller than the map, so goals may lie
  beyond it) is planned to instead: the free cell on the window's edge nearest to where
  the straight line start -> goal leaves the window, within ``edge_radius``; else
  ``GoalOutOfBounds``. Replanning as the window rolls brings the real goal in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.errors import GoalOccupied, GoalOutOfBounds, StartOccupied
from navcore.types import Costmap

FloatArray = npt.NDArray[np.floating[Any]]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Endpoint:
    """A resolved plan end: the cell planned from/to and the point the path touches."""

    cell: tuple[int, int]
    """(row, col) free costmap cell"""
    point: FloatArray
    """(2,) map-frame point the candidate starts/ends at [m]"""
    moved: bool
    """True when the requested point was not usable and ``point`` is a substitute"""


def _nearest_free(
    costmap: Costmap, xy: FloatArray, radius: float, candidates: BoolArray | None = None
) -> tuple[int, int] | None:
    """Nearest free cell (centre distance) to ``xy`` within ``radius`` [m], restricted to
    ``candidates`` (H, W) when given; None when there is none."""
    res = costmap.resolution
    rc = costmap.world_to_cell(xy)
    k = math.ceil(radius / res) + 1
    H, W = costmap.shape
    r0, r1 = max(rc[0] - k, 0), min(rc[0] + k + 1, H)
    c0, c1 = max(rc[1] - k, 0), min(rc[1] + k + 1, W)
    if r0 >= r1 or c0 >= c1:
        return None
    ok = ~costmap.lethal[r0:r1, c0:c1]
    if candidates is not None:
        ok &= candidates[r0:r1, c0:c1]
    rows, cols = np.nonzero(ok)
    if len(rows) == 0:
        return None
    centres = costmap.cell_to_world(np.stack([rows + r0, cols + c0], axis=1))
    d = np.hypot(centres[:, 0] - xy[0], centres[:, 1] - xy[1])
    i = int(np.argmin(d))
    if d[i] > radius:
        return None
    return int(rows[i] + r0), int(cols[i] + c0)


def resolve_start(costmap: Costmap, xy: FloatArray, radius: float) -> Endpoint:
    """The start cell for ``xy`` (2,) [m]; raises StartOccupied."""
    p = np.asarray(xy, dtype=np.float64)
    rc = costmap.world_to_cell(p)
    if not np.all(np.isfinite(p)) or not bool(costmap.in_bounds(rc)):
        raise StartOccupied(f"start ({p[0]:.2f}, {p[1]:.2f}) is outside the costmap")
    if not costmap.lethal[rc[0], rc[1]]:
        return Endpoint((int(rc[0]), int(rc[1])), p, moved=False)
    cell = _nearest_free(costmap, p, radius)
    if cell is None:
        raise StartOccupied(
            f"start ({p[0]:.2f}, {p[1]:.2f}) is lethal and no free cell is within {radius} m"
        )
    return Endpoint(cell, p, moved=True)


def window_exit(costmap: Costmap, start: FloatArray, goal: FloatArray) -> FloatArray:
    """(2,) where the segment start -> goal leaves the costmap, pulled half a cell inside
    (start must be inside)."""
    x0, x1, y0, y1 = costmap.extent
    m = 0.5 * costmap.resolution
    lo, hi = np.array([x0 + m, y0 + m]), np.array([x1 - m, y1 - m])
    d = goal - start
    t = 1.0
    for axis in (0, 1):
        if d[axis] > 1e-12:
            t = min(t, (hi[axis] - start[axis]) / d[axis])
        elif d[axis] < -1e-12:
            t = min(t, (lo[axis] - start[axis]) / d[axis])
    return np.clip(start + max(t, 0.0) * d, lo, hi)


def resolve_goal(
    costmap: Costmap,
    start: FloatArray,
    xy: FloatArray,
    *,
    radius: float,
    edge_radius: float,
) -> Endpoint:
    """The goal cell for ``xy`` (2,) [m] seen from ``start`` (2,) [m]; raises GoalOccupied
    or GoalOutOfBounds."""
    p = np.asarray(xy, dtype=np.float64)
    if not np.all(np.isfinite(p)):
        raise GoalOutOfBounds(f"goal {p.tolist()} is not a finite point")
    rc = costmap.world_to_cell(p)
    if not bool(costmap.in_bounds(rc)):
        exit_xy = window_exit(costmap, np.asarray(start, dtype=np.float64), p)
        edge = np.zeros(costmap.shape, dtype=bool)
        edge[[0, -1], :] = True
        edge[:, [0, -1]] = True
        cell = _nearest_free(costmap, exit_xy, edge_radius, candidates=edge)
        if cell is None:
            raise GoalOutOfBounds(
                f"goal ({p[0]:.2f}, {p[1]:.2f}) is outside the costmap and its edge toward "
                f"it is blocked within {edge_radius} m of ({exit_xy[0]:.2f}, {exit_xy[1]:.2f})"
            )
        return Endpoint(cell, costmap.cell_to_world(np.array(cell)), moved=True)
    if not costmap.lethal[rc[0], rc[1]]:
        return Endpoint((int(rc[0]), int(rc[1])), p, moved=False)
    cell = _nearest_free(costmap, p, radius)
    if cell is None:
        raise GoalOccupied(
            f"goal ({p[0]:.2f}, {p[1]:.2f}) is lethal and no free cell is within {radius} m"
        )
    return Endpoint(cell, costmap.cell_to_world(np.array(cell)), moved=True)
