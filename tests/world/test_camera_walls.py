"""The camera's wall strips: the shortcut that skips the near-plane check paints what the
checked path paints, also when a glass wall reaches behind the camera."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.types import Pose2D
from navcore.world import Simulator
from navcore.world.walls import WallFrame


@pytest.mark.parametrize(
    "pose",
    [Pose2D(0.0, 0.0, 0.0), Pose2D(3.0, 2.0, 0.3), Pose2D(5.0, 1.8, 0.9), Pose2D(2.0, 1.0, 2.8)],
)
def test_wall_strips_in_front_paint_what_the_checked_path_paints(
    pose: Pose2D, monkeypatch: pytest.MonkeyPatch
) -> None:
    sim = Simulator("wiping-glass-wall", seed=0)
    people = list(sim.people.truth())
    fast = sim.renderer.render(pose, people)
    checked = WallFrame._fill_many

    def always_check(self, canvas, polys, color, front=False):  # type: ignore[no-untyped-def]
        checked(self, canvas, polys, color, False)

    monkeypatch.setattr(WallFrame, "_fill_many", always_check)
    slow = Simulator("wiping-glass-wall", seed=0).renderer.render(pose, people)
    assert np.array_equal(fast[0], slow[0])
    assert np.array_equal(fast[1], slow[1])
