"""Properties of the planner's building blocks (Hypothesis where it helps)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from navcore.errors import NoValidPath
from navcore.geometry import hausdorff
from navcore.planning.anchors import sample_anchors
from navcore.planning.astar import GridSearch
from navcore.planning.clustering import (
    HausdorffColumns,
    pairwise_hausdorff,
    path_prefix,
    path_prefixes,
    select_representatives,
)
from navcore.planning.endpoints import window_exit
from navcore.planning.grid_graph import cost_fields, step_cost
from navcore.planning.smoothing import SegmentChecker, compress, shortcut_paths
from navcore.planning.synthetic import Scene
from navcore.types import LETHAL, Costmap
from tests.planning.maps import crossed_lethal

coord = st.floats(-5.0, 5.0, allow_nan=False)
point_sets = st.integers(1, 6).flatmap(
    lambda n: st.lists(
        st.lists(st.tuples(coord, coord), min_size=n, max_size=n), min_size=1, max_size=5
    )
)


@given(point_sets)
def test_pairwise_hausdorff_matches_the_plain_definition(sets):
    arr = np.array(sets, dtype=np.float64)
    d = pairwise_hausdorff(arr)
    for i in range(len(arr)):
        for j in range(len(arr)):
            assert d[i, j] == pytest.approx(hausdorff(arr[i], arr[j]), abs=1e-6)


polylines = st.lists(st.tuples(coord, coord), min_size=1, max_size=8)


@given(st.lists(polylines, min_size=1, max_size=4), st.floats(0.5, 6.0), st.floats(0.1, 1.0))
def test_path_prefixes_match_one_path_at_a_time(paths, horizon, spacing):
    arrs = [np.array(p, dtype=np.float64) for p in paths]
    batch = path_prefixes(arrs, horizon, spacing)
    for k, p in enumerate(arrs):
        assert np.allclose(batch[k], path_prefix(p, horizon, spacing), atol=1e-9)


def random_costmap(seed: int, size: int = 14, density: float = 0.2) -> Costmap:
    rng = np.random.default_rng(seed)
    cost = rng.uniform(0.0, 0.6, (size, size)).astype(np.float32)
    cost[rng.random((size, size)) < density] = LETHAL
    return Costmap(cost=cost, origin=(-0.7, 0.3), resolution=0.1)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.floats(0.0, 1.4), min_size=4, max_size=4))
def test_segments_judged_free_never_touch_a_lethal_cell(seed, ends):
    cm = random_costmap(seed)
    checker = SegmentChecker.from_costmap(cm, weight=3.0)
    p = np.array([[-0.7 + ends[0], 0.3 + ends[1]]])
    q = np.array([[-0.7 + ends[2], 0.3 + ends[3]]])
    blocked, cost = checker.check(p, q)
    if not blocked[0]:
        assert not crossed_lethal(cm, np.vstack([p, q]), step=0.001)
    assert cost[0] >= np.hypot(*(q - p)[0]) - 1e-12


def test_segment_cost_equals_the_grid_step_cost_on_single_steps():
    cm = random_costmap(3, density=0.0)
    checker = SegmentChecker.from_costmap(cm, weight=2.5)
    a = np.array([5, 5])
    for dr, dc in [(0, 1), (1, 0), (1, 1), (-1, 1)]:
        b = a + np.array([dr, dc])
        pa, pb = cm.cell_to_world(a), cm.cell_to_world(b)
        _, c = checker.check(pa[None], pb[None])
        expected = step_cost(
            float(cm.cost[a[0], a[1]]), float(cm.cost[b[0], b[1]]), math.hypot(dr, dc) * 0.1, 2.5
        )
        assert c[0] == pytest.approx(expected, rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000))
def test_cost_fields_equal_textbook_astar(seed):
    cm = random_costmap(seed, size=12, density=0.25)
    free = np.argwhere(~cm.lethal)
    assume(len(free) >= 2)
    rng = np.random.default_rng(seed)
    s, g = free[rng.choice(len(free), 2, replace=False)]
    fields = cost_fields(cm.cost, cm.lethal, s, g, resolution=0.1, weight=3.0)
    grid = GridSearch.from_arrays(cm.cost, cm.lethal, 0.1, 3.0)
    for target in free[rng.choice(len(free), min(5, len(free)), replace=False)]:
        d_s, d_g = fields.cost(target[None])[:, 0]
        for root, d in ((s, d_s), (g, d_g)):
            try:
                c, cells = grid.search(tuple(root), tuple(target))
            except NoValidPath:
                assert d == math.inf
                continue
            assert d == pytest.approx(c, rel=1e-12)
            assert tuple(cells[0]) == tuple(root) and tuple(cells[-1]) == tuple(target)
        # The traced chain is a valid 8-connected walk of free cells.
        if math.isfinite(d_s):
            chain = fields.window.to_global(fields.trace(0, target[None])[0])
            assert np.abs(np.diff(chain, axis=0)).max(initial=0) <= 1
            assert not cm.lethal[chain[:, 0], chain[:, 1]].any()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_shortcuts_keep_the_ends_avoid_lethal_cells_and_never_cost_more(seed):
    cm = random_costmap(seed, size=16, density=0.15)
    free = np.argwhere(~cm.lethal)
    rng = np.random.default_rng(seed)
    s, g = free[rng.choice(len(free), 2, replace=False)]
    grid = GridSearch.from_arrays(cm.cost, cm.lethal, 0.1, 3.0)
    try:
        _, cells = grid.search(tuple(s), tuple(g))
    except NoValidPath:
        return
    raw = cm.cell_to_world(cells)
    checker = SegmentChecker.from_costmap(cm, 3.0)
    (smooth,) = shortcut_paths([raw], checker)
    assert np.array_equal(smooth[0], raw[0]) and np.array_equal(smooth[-1], raw[-1])
    assert all(any(np.array_equal(v, r) for r in raw) for v in smooth)  # a subset
    assert not crossed_lethal(cm, smooth, step=0.002)
    if len(raw) > 1:  # in the sampled line metric the smoothing uses
        straight = compress(raw)
        raw_cost = checker.check(straight[:-1], straight[1:])[1].sum()
        smooth_cost = checker.check(smooth[:-1], smooth[1:])[1].sum() if len(smooth) > 1 else 0
        assert smooth_cost <= raw_cost + 1e-9


@given(polylines)
def test_compress_drops_only_straight_through_vertices(pts):
    p = np.array(pts, dtype=np.float64)
    c = compress(p)
    assert np.array_equal(c[0], p[0]) and np.array_equal(c[-1], p[-1])
    # Every dropped vertex lies on the segment between its kept neighbours.
    kept = [i for i in range(len(p)) if any(np.array_equal(p[i], v) for v in c)]
    for i in range(len(p)):
        if i in kept:
            continue
        a = max(k for k in kept if k < i)
        b = min(k for k in kept if k > i)
        d = p[b] - p[a]
        cross = d[0] * (p[i] - p[a])[1] - d[1] * (p[i] - p[a])[0]
        assert abs(cross) <= 1e-6 * (1 + np.hypot(*d) ** 2)


ANCHOR_ARGS = dict(
    width=4.5, start_fraction=0.15, end_fraction=1.0, max_anchors=40, spacing=0.8, clearance=0.3
)


def test_anchors_are_spaced_inside_the_rectangle_and_clear_of_obstacles():
    cm = Scene(resolution=0.1, discs=[(4.0, 0.5, 0.8), (7.0, -1.0, 0.5)]).costmap()
    start, goal = np.array([0.0, 0.0]), np.array([9.0, 2.0])
    anchors = sample_anchors(cm, start, goal, **ANCHOR_ARGS)
    p = anchors.points
    assert 20 <= len(p) <= 40
    d = np.hypot(*(p[:, None] - p[None, :]).transpose(2, 0, 1)) + np.eye(len(p)) * 99
    assert d.min() >= 0.8 - 1e-9
    u = (goal - start) / np.hypot(*(goal - start))
    along = (p - start) @ u
    across = (p - start) @ np.array([-u[1], u[0]])
    dist = float(np.hypot(*(goal - start)))
    assert along.min() >= 0.15 * dist - 1e-9 and along.max() <= dist + 1e-9
    assert np.abs(across).max() <= 2.25 + 1e-9
    centres = cm.cell_to_world(np.argwhere(cm.lethal))
    gap = np.hypot(*(p[:, None] - centres[None, :]).transpose(2, 0, 1)).min()
    assert gap > 0.3 - 1e-9
    again = sample_anchors(cm, start, goal, **ANCHOR_ARGS)
    assert np.array_equal(again.points, p)


def test_anchors_stay_put_when_the_window_rolls():
    start, goal = np.array([0.0, 0.0]), np.array([8.0, 0.0])
    a = sample_anchors(Scene(resolution=0.1).costmap(), start, goal, **ANCHOR_ARGS)
    shifted = Scene(x_range=(-7.0, 13.0), y_range=(-9.0, 11.0), resolution=0.1).costmap()
    b = sample_anchors(shifted, start, goal, **ANCHOR_ARGS)
    assert np.allclose(a.points, b.points)


def test_representatives_are_cluster_leaders_most_different_first():
    # Five paths: two near-duplicates at y = 0, one each at y = 3, -3, 6.
    ys = np.array([0.0, 0.2, 3.0, -3.0, 6.0])
    dist = np.abs(ys[:, None] - ys[None, :])
    costs = np.array([2.0, 1.0, 3.0, 4.0, 5.0])
    kw = dict(threshold=1.0, min_count=1, distinct=0.1)
    assert select_representatives(dist, costs, max_count=6, **kw) == [1, 4, 3, 2]
    assert select_representatives(dist, costs, max_count=2, **kw) == [1, 4]
    # Fewer clusters than min_count: fill with distinct paths, never with duplicates.
    one = np.array([0.0, 0.05, 0.5])
    d1 = np.abs(one[:, None] - one[None, :])
    got = select_representatives(
        d1, np.array([1.0, 2.0, 3.0]), threshold=1.0, min_count=3, max_count=6, distinct=0.1
    )
    assert got == [0, 2]


@given(st.floats(-30, 30), st.floats(-30, 30))
def test_window_exit_lies_on_the_window_edge_toward_the_goal(gx, gy):
    cm = Scene(resolution=0.1).costmap()  # [-10, 10]^2
    goal = np.array([gx, gy])
    assume(max(abs(gx), abs(gy)) > 10.0)
    e = window_exit(cm, np.zeros(2), goal)
    assert max(abs(e[0]), abs(e[1])) == pytest.approx(9.95, abs=1e-9)
    # On the line start -> goal.
    assert abs(e[0] * gy - e[1] * gx) <= 1e-6 * max(1.0, np.hypot(gx, gy))
    assert np.dot(e, goal) > 0


@given(point_sets)
def test_hausdorff_columns_equal_the_pairwise_matrix(sets):
    arr = np.array(sets, dtype=np.float64)
    full = pairwise_hausdorff(arr)
    lazy = HausdorffColumns(arr)
    for j in reversed(range(len(arr))):
        assert np.array_equal(lazy.column(j), full[:, j])
    rows, cols = [len(arr) - 1, 0], [0, len(arr) - 1]
    assert np.array_equal(lazy[np.ix_(rows, cols)], full[np.ix_(rows, cols)])
    assert np.array_equal(lazy[1 % len(arr), cols], full[1 % len(arr), cols])


@given(st.integers(0, 10_000))
def test_representatives_from_lazy_columns_equal_those_from_the_matrix(seed):
    rng = np.random.default_rng(seed)
    P = int(rng.integers(1, 25))
    sets = np.cumsum(rng.normal(0.0, 0.4, (P, 9, 2)), axis=1)
    costs = rng.uniform(1.0, 3.0, P)
    kw = dict(threshold=0.8, min_count=3, max_count=6, distinct=0.3)
    expected = select_representatives(pairwise_hausdorff(sets), costs, **kw)
    assert select_representatives(HausdorffColumns(sets), costs, **kw) == expected
