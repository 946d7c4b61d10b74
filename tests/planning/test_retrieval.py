"""Retrieval: following an earlier choice on a new candidate set."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.geometry import hausdorff, resample_polyline, truncate_polyline
from navcore.planning import MultiPathPlanner, retrieve
from navcore.planning.retrieval import trim_behind
from navcore.types import Candidate, Pose2D
from tests.planning.maps import costmap


def line(y: float, index: int) -> Candidate:
    x = np.linspace(0.0, 8.0, 81)
    pts = np.stack([x, np.full_like(x, y)], axis=1)
    return Candidate(index=index, points=pts, length=8.0)


def test_retrieve_returns_the_candidate_nearest_the_reference():
    candidates = (line(1.0, 0), line(0.0, 1), line(-1.0, 2))
    for y, expected in ((0.9, 0), (0.2, 1), (-0.7, 2), (-5.0, 2)):
        ref = np.array([[-1.0, y], [8.0, y]])
        assert retrieve(candidates, ref, position=np.zeros(2)).index == expected


def test_retrieve_ignores_the_part_of_the_reference_behind_the_robot():
    candidates = (line(1.0, 0), line(-1.0, 1))
    # The old reference came from far to the left and now runs along y = -1.
    ref = np.array([[-3.0, 6.0], [0.0, -1.0], [8.0, -1.0]])
    assert retrieve(candidates, ref, position=np.array([0.0, -1.0])).index == 1
    trimmed = trim_behind(ref, np.array([2.0, -0.9]))
    assert np.allclose(trimmed[0], [2.0, -1.0]) and np.allclose(trimmed[-1], [8.0, -1.0])


def test_retrieve_compares_only_the_first_metres():
    # The two candidates part only after 5 m; the reference matches the second early on.
    a = np.array([[0.0, 0.0], [5.0, 0.5], [8.0, 4.0]])
    b = np.array([[0.0, 0.0], [5.0, -0.5], [8.0, -4.0]])
    candidates = (Candidate(0, a, 0.0), Candidate(1, b, 0.0))
    ref = np.array([[0.0, 0.0], [5.0, -0.4], [8.0, 4.0]])
    assert retrieve(candidates, ref, horizon=3.0).index == 1
    assert retrieve(candidates, ref, horizon=12.0).index == 0


def test_each_candidate_retrieves_itself_after_replanning():
    planner = MultiPathPlanner()
    start, goal = Pose2D(0.0, 0.0, 0.0), np.array([10.0, 0.0])
    old = planner.plan(costmap("clutter"), start, goal)
    # The robot moved a little along candidate k; the new set comes from there.
    for k, chosen in enumerate(old):
        here = chosen.points[3]
        new = planner.plan(costmap("clutter"), Pose2D(here[0], here[1], 0.0), goal)
        got = retrieve(new, chosen.points, position=here)
        gaps = [retrieve_gap(c, chosen.points, here) for c in new]
        assert got.index == int(np.argmin(gaps))
        assert min(gaps) < 1.2, k  # within one cluster threshold of the old choice


def retrieve_gap(c: Candidate, ref: np.ndarray, here: np.ndarray) -> float:
    """Hausdorff distance over the first 3 m ahead of ``here``, computed independently."""

    def near(p: np.ndarray) -> np.ndarray:
        return resample_polyline(truncate_polyline(trim_behind(p, here), 3.0), 0.05)

    return hausdorff(near(c.points), near(ref))


def test_retrieve_needs_candidates_and_a_reference():
    with pytest.raises(ValueError):
        retrieve((), np.zeros((3, 2)))
    with pytest.raises(ValueError):
        retrieve((line(0.0, 0),), np.zeros((0, 2)))


def _trim_behind_by_segments(path: np.ndarray, position: np.ndarray) -> np.ndarray:
    """trim_behind as first written, with geometry.point_segment_distance."""
    from navcore.geometry import point_segment_distance

    seg = np.stack([path[:-1], path[1:]], axis=1)
    k = int(np.argmin(point_segment_distance(position[None, :], seg)[0]))
    a, b = path[k], path[k + 1]
    ab = b - a
    t = float(np.clip(np.dot(position - a, ab) / max(np.dot(ab, ab), 1e-18), 0, 1))
    return np.vstack([a + t * ab, path[k + 1 :]])


@pytest.mark.parametrize("seed", range(40))
def test_trim_behind_equals_the_point_segment_distance_form(seed):
    rng = np.random.default_rng(seed)
    path = np.cumsum(rng.normal(0.0, 0.3, (int(rng.integers(2, 60)), 2)), axis=0)
    if seed % 4 == 0:
        path[3:6] = path[2]  # repeated points: zero-length segments
    for position in (rng.normal(0.0, 2.0, 2), path[len(path) // 2], path[0] + 1e-9):
        assert np.array_equal(trim_behind(path, position), _trim_behind_by_segments(path, position))
