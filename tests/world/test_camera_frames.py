"""The camera's frames: a frame a caller keeps (or a view of it) is never painted over by
later frames, and each frame equals a fresh renderer's, whichever buffers it reused."""

from __future__ import annotations

import numpy as np

from navcore.types import Pose2D
from navcore.world import Simulator

POSES = [Pose2D(0.0, 0.0, 0.0), Pose2D(1.0, -1.0, 0.6), Pose2D(2.0, 1.0, -0.8)]


def test_kept_frames_and_views_survive_later_frames() -> None:
    sim = Simulator("queuing", seed=0)
    people = list(sim.people.truth())
    r = sim.renderer
    kept = r.render(POSES[0], people)
    copy = (kept[0].copy(), kept[1].copy())
    rgb_view = r.render(POSES[1], people)[0][100:200]  # only a view of the frame is kept
    view_copy = rgb_view.copy()
    for _ in range(3):
        for pose in POSES[1:]:
            r.render(pose, people)  # dropped at once: its buffers may be reused
    assert np.array_equal(kept[0], copy[0]) and np.array_equal(kept[1], copy[1])
    assert np.array_equal(rgb_view, view_copy)


def test_frames_on_reused_buffers_equal_a_fresh_renderers() -> None:
    sim = Simulator("photography", seed=0)
    people = list(sim.people.truth())
    r = sim.renderer
    seen = set()
    for _ in range(2):
        for pose in POSES:
            rgb, depth = r.render(pose, people)
            seen.add(id(rgb))
            fresh = Simulator("photography", seed=0).renderer.render(pose, people)
            assert np.array_equal(rgb, fresh[0]) and np.array_equal(depth, fresh[1])
            del rgb, depth
    assert len(seen) < 2 * len(POSES)  # dropped frames' buffers were reused
