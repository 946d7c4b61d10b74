"""Contract every registered planner satisfies (Gymnasium-style, over the registry)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navcore.planning import PLANNERS
from navcore.types import Pose2D
from tests.planning.maps import MAPS, costmap, crossed_lethal, lateral

CASES = [
    ("open", Pose2D(0.0, 0.0, 0.0), (10.0, 0.0)),
    ("obstacle", Pose2D(0.0, 0.0, 0.0), (10.0, 0.0)),
    ("person", Pose2D(1.0, -2.0, 0.5), (9.0, 3.0)),
    ("clutter", Pose2D(0.0, 0.0, 0.0), (10.0, 0.0)),
    ("clutter", Pose2D(12.0, 3.0, math.pi), (-1.0, -2.0)),
]


@pytest.mark.parametrize("plugin", PLANNERS.names())
@pytest.mark.parametrize(
    ("name", "start", "goal"), CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)]
)
def test_candidates_start_at_start_end_at_goal_and_avoid_lethal_cells(plugin, name, start, goal):
    assert name in MAPS
    cm = costmap(name)
    goal = np.array(goal)
    candidates = PLANNERS.build({"plugin": plugin}).plan(cm, start, goal)
    assert len(candidates) >= 1
    assert [c.index for c in candidates] == list(range(len(candidates)))
    for c in candidates:
        assert c.points.ndim == 2 and c.points.shape[1] == 2
        assert np.allclose(c.points[0], start.xy)
        assert np.allclose(c.points[-1], goal)
        assert not crossed_lethal(cm, c.points)
    offsets = [lateral(c, start) for c in candidates]
    assert offsets == sorted(offsets, reverse=True)
