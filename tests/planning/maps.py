"""Hand-built costmaps and checks shared by the planning tests."""

from __future__ import annotations

import itertools
import math
from functools import cache

import numpy as np

from navcore.planning.synthetic import Person, Scene
from navcore.types import LETHAL, Candidate, Costmap, Pose2D

START_X, GOAL_X = 0.0, 10.0


def window(**kw) -> Scene:
    """A 20 m x 14 m window at 0.1 m around the route (0, 0) -> (10, 0)."""
    return Scene(x_range=(-4.0, 16.0), y_range=(-7.0, 7.0), resolution=0.1, **kw)


MAPS = {
    "open": window(),
    "obstacle": window(discs=[(5.0, 0.0, 1.0)]),
    "person": window(people=[Person(5.0, 0.0, heading=math.pi)]),
    "clutter": window(
        discs=[(3.0, 1.0, 0.6), (6.0, -1.0, 0.7), (8.0, 1.5, 0.5)],
        boxes=[(4.0, -4.0, 5.0, -2.5)],
        people=[Person(7.0, 0.5, heading=math.pi / 2)],
    ),
}


@cache
def costmap(name: str) -> Costmap:
    return MAPS[name].costmap()


def crossed_lethal(costmap: Costmap, points: np.ndarray, step: float = 0.005) -> bool:
    """Whether the polyline enters a lethal cell, sampled every ``step`` metres."""
    p = np.asarray(points, dtype=np.float64)
    for a, b in itertools.pairwise(p):
        n = max(math.ceil(np.hypot(*(b - a)) / step), 1)
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        if np.any(costmap.cost_at(a + t * (b - a)) >= LETHAL):
            return True
    return False


def lateral(candidate: Candidate, pose: Pose2D, horizon: float = 4.0) -> float:
    """Mean offset to the left of ``pose`` [m] of the candidate's first ``horizon`` metres."""
    p = pose.inverse_transform_points(candidate.points)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    return float(p[s <= horizon, 1].mean())
