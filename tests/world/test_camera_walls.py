"""The camera's walls: the strips' shortcut that skips the near-plane check paints what the
checked path paints, also when a glass wall reaches behind the camera; the painter's
grouping of panels matches the plain pass that updates every group at every entry."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.types import Pose2D
from navcore.world import Simulator
from navcore.world.walls import Box, WallFrame, overlaps, paint_order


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
    init = WallFrame.__init__

    def always_check(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        init(self, *args, **kwargs)
        if self.items:  # no panel counts as wholly in front: every strip is checked
            self.all_front = False
            self.panel_front = [False] * self.n_panels

    monkeypatch.setattr(WallFrame, "__init__", always_check)
    slow = Simulator("wiping-glass-wall", seed=0).renderer.render(pose, people)
    assert np.array_equal(fast[0], slow[0])
    assert np.array_equal(fast[1], slow[1])


def plain_paint_order(
    entries: list[tuple[int, int, Box, int]],
) -> list[tuple[int, int | list[int]]]:
    """``paint_order`` as it was first written: every open group's union of the boxes
    painted since its place grows at every entry."""
    slots: list[tuple[int, int | list[int]]] = []
    groups: dict[int, list] = {}
    for kind, ref, box, wall in entries:
        own = None
        if wall >= 0:
            g = groups.get(wall)
            if g is not None and (g[1] is None or not overlaps(g[1], box)):
                g[0].append(ref)
            else:
                g = groups[wall] = [[ref], None]
                slots.append((0, g[0]))
            own = g
        else:
            slots.append((kind, ref))
        for g in groups.values():
            if g is not own:
                ob = g[1]
                g[1] = box if ob is None else (
                    min(ob[0], box[0]), min(ob[1], box[1]), max(ob[2], box[2]), max(ob[3], box[3])
                )  # fmt: skip
    return slots


@pytest.mark.parametrize("seed", range(20))
def test_paint_order_groups_panels_as_the_plain_pass(seed: int) -> None:
    rng = np.random.default_rng(seed)
    entries = []
    for ref in range(int(rng.integers(1, 60))):
        x, y = rng.uniform(0, 640), rng.uniform(0, 480)
        box = (x, y, x + rng.uniform(1, 200), y + rng.uniform(1, 200))
        wall = int(rng.integers(-1, 4))  # -1: a prop or a person
        entries.append((0 if wall >= 0 else int(rng.integers(1, 3)), ref, box, wall))
    assert paint_order(entries) == plain_paint_order(entries)


@pytest.mark.parametrize("name", ["wiping-glass-wall", "queuing"])
def test_wall_points_hold_each_strip_that_is_on_where_strip_base_says(name: str) -> None:
    panels = Simulator(name, seed=0).renderer.panels
    n = len(panels.corners)
    assert np.array_equal(panels.points[: 4 * n], panels.corners.reshape(-1, 3))
    seen = 0
    for p in range(n):
        for s, on in enumerate(panels.strip_on[p].tolist()):
            k = panels.strip_base[p][s]
            if not on:
                assert k == -1
                continue
            assert np.array_equal(panels.points[k : k + 4], panels.strips[p, s])
            seen += 1
    assert len(panels.points) == 4 * n + 4 * seen
