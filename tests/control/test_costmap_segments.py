"""Obstacle segments for ORCA from a costmap."""

from __future__ import annotations

import numpy as np

from navcore.control import obstacle_segments_from_costmap
from navcore.geometry import point_segment_distance
from navcore.types import Costmap


def grid_with(cells: list[tuple[int, int]], size: int = 100, res: float = 0.1) -> Costmap:
    occ = np.zeros((size, size), dtype=np.float32)
    for r, c in cells:
        occ[r, c] = 1.0
    return Costmap(cost=occ.copy(), origin=(-5.0, -5.0), resolution=res, layers={"obstacles": occ})


def test_single_cell_gives_its_four_sides():
    cm = grid_with([(50, 60)])  # cell x in [1.0, 1.1], y in [0.0, 0.1]
    segs = obstacle_segments_from_costmap(cm, np.zeros(2), 3.0)
    assert segs.shape == (4, 2, 2)
    np.testing.assert_allclose(np.sort(segs[..., 0].ravel()), [1.0] * 4 + [1.1] * 4, atol=1e-9)
    np.testing.assert_allclose(np.sort(segs[..., 1].ravel()), [0.0] * 4 + [0.1] * 4, atol=1e-9)


def test_wall_becomes_a_few_long_segments():
    cm = grid_with([(r, 70) for r in range(30, 71)])  # x in [2.0, 2.1], y in [-2, 2.1]
    segs = obstacle_segments_from_costmap(cm, np.zeros(2), 4.0)
    assert len(segs) == 4  # two long sides and two caps
    lengths = np.sort(np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1))
    np.testing.assert_allclose(lengths, [0.1, 0.1, 4.1, 4.1], atol=1e-9)


def test_window_limits_and_window_edge_closes_outlines():
    cm = grid_with([(r, 70) for r in range(0, 100)])  # a wall across the whole map
    segs = obstacle_segments_from_costmap(cm, np.zeros(2), 2.5)
    assert np.all(np.abs(segs[..., 1]) <= 2.5 + 0.1 + 1e-9)
    d = point_segment_distance(np.array([[2.05, 0.0]]), segs).min()
    assert d < 0.06  # the wall near the robot is there
    assert len(obstacle_segments_from_costmap(cm, np.zeros(2), 1.0)) == 0  # out of reach


def test_people_are_not_walls():
    blob = [(r, c) for r in range(48, 52) for c in range(58, 62)]  # a person at (1.0, 0.0)
    cm = grid_with(blob)
    assert len(obstacle_segments_from_costmap(cm, np.zeros(2), 3.0)) > 0
    segs = obstacle_segments_from_costmap(cm, np.zeros(2), 3.0, exclude=[np.array([1.0, 0.0])])
    assert len(segs) == 0


def test_falls_back_to_lethal_cells_without_an_obstacle_layer():
    cost = np.zeros((100, 100), dtype=np.float32)
    cost[50, 60] = 1.0
    cost[50, 40] = 0.9  # inflated, not lethal
    cm = Costmap(cost=cost, origin=(-5.0, -5.0), resolution=0.1)
    segs = obstacle_segments_from_costmap(cm, np.zeros(2), 3.0)
    assert len(segs) == 4 and segs[..., 0].min() >= 1.0 - 1e-9


def test_outline_equals_the_runs_stacked_by_hand():
    # The segments are written straight into the output array; they must be exactly the
    # runs' end points as a plain stack of horizontal then vertical runs gives them.
    from navcore.control.costmap_segments import _edges

    rng = np.random.default_rng(3)
    for _ in range(20):
        occ = rng.random((100, 100)) < 0.05
        cm = Costmap(
            cost=occ.astype(np.float32), origin=(-5.0, -5.0), resolution=0.1,
            layers={"obstacles": occ.astype(np.float32)},
        )  # fmt: skip
        centre = rng.uniform(-2, 2, 2)
        got = obstacle_segments_from_costmap(cm, centre, 2.0)
        c0, r0 = (
            int(np.floor((centre[0] - 2.0 + 5.0) / 0.1)),
            int(np.floor((centre[1] - 2.0 + 5.0) / 0.1)),
        )
        c1, r1 = (
            int(np.ceil((centre[0] + 2.0 + 5.0) / 0.1)),
            int(np.ceil((centre[1] + 2.0 + 5.0) / 0.1)),
        )
        (hr, hs, he), (vc, vs, ve) = _edges(occ[max(r0, 0) : r1, max(c0, 0) : c1])
        x0, y0 = -5.0 + max(c0, 0) * 0.1, -5.0 + max(r0, 0) * 0.1
        h = np.stack([np.stack([x0 + hs * 0.1, y0 + hr * 0.1], 1),
                      np.stack([x0 + he * 0.1, y0 + hr * 0.1], 1)], 1)  # fmt: skip
        v = np.stack([np.stack([x0 + vc * 0.1, y0 + vs * 0.1], 1),
                      np.stack([x0 + vc * 0.1, y0 + ve * 0.1], 1)], 1)  # fmt: skip
        np.testing.assert_array_equal(got, np.concatenate([h, v]))
        assert got.dtype == np.float64 and got.flags.c_contiguous
