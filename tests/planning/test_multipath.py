"""Behaviour of the multi-path planner on hand-built costmaps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navcore.errors import ConfigError, GoalOccupied, GoalOutOfBounds, NoValidPath, StartOccupied
from navcore.planning import PLANNERS, MultiPathOptions, MultiPathPlanner
from navcore.planning.synthetic import Scene
from navcore.types import LETHAL, Pose2D
from tests.planning.maps import MAPS, costmap, crossed_lethal, lateral, window

START = Pose2D(0.0, 0.0, 0.0)
GOAL = np.array([10.0, 0.0])


@pytest.mark.parametrize("name", sorted(MAPS))
def test_candidates_join_start_and_goal_without_touching_lethal_cells(name):
    cm = costmap(name)
    candidates = MultiPathPlanner().plan(cm, START, GOAL)
    assert 1 <= len(candidates) <= 6
    for c in candidates:
        assert np.allclose(c.points[0], START.xy)
        assert np.allclose(c.points[-1], GOAL)
        assert not crossed_lethal(cm, c.points)
        steps = np.hypot(*np.diff(c.points, axis=0).T)
        assert steps.max() <= 0.15 + 1e-9  # resampled evenly
        assert c.length == pytest.approx(steps.sum())


def test_obstacle_in_the_middle_gives_three_to_six_candidates_on_both_sides():
    cm = costmap("obstacle")
    candidates = MultiPathPlanner().plan(cm, START, GOAL)
    assert 3 <= len(candidates) <= 6
    # Where the route meets the obstacle (x = 5), some pass left and some right of it.
    y_at_obstacle = [float(np.interp(5.0, c.points[:, 0], c.points[:, 1])) for c in candidates]
    assert max(y_at_obstacle) > 1.0 and min(y_at_obstacle) < -1.0


def test_person_ahead_gives_candidates_on_both_sides():
    cm = costmap("person")
    candidates = MultiPathPlanner().plan(cm, START, GOAL)
    assert 3 <= len(candidates) <= 6
    near = [c.points[np.abs(c.points[:, 0] - 5.0) < 0.2, 1].mean() for c in candidates]
    assert max(near) > 0.35 and min(near) < -0.35


def test_candidates_are_numbered_left_to_right_from_the_start_pose():
    for name in ("obstacle", "clutter"):
        candidates = MultiPathPlanner().plan(costmap(name), START, GOAL)
        assert [c.index for c in candidates] == list(range(len(candidates)))
        offsets = [lateral(c, START) for c in candidates]
        assert offsets == sorted(offsets, reverse=True)
        assert offsets[0] > 0.3 and offsets[-1] < -0.3
    # Facing the other way flips left and right: the order follows the start pose.
    pose = Pose2D(10.0, 0.0, math.pi)
    back = MultiPathPlanner().plan(costmap("obstacle"), pose, np.array([0.0, 0.0]))
    ys = [float(c.points[c.points[:, 0] > 6.0, 1].mean()) for c in back]
    assert ys[0] < -0.3 and ys[-1] > 0.3  # the robot's left is -y now
    offsets = [lateral(c, pose) for c in back]
    assert offsets == sorted(offsets, reverse=True)


def test_candidates_are_diverse_and_pass_through_their_anchors():
    result = MultiPathPlanner().plan_detailed(costmap("open"), START, GOAL)
    assert 3 <= len(result.candidates) <= 6
    for c in result.candidates:
        if c.anchor is not None:
            assert np.min(np.hypot(*(c.points - c.anchor).T)) < 0.15  # resampling
    # The plain shortest path is always among the raw paths (index 0, no anchor).
    assert result.raw.anchor[0] == -1
    assert result.raw.costs[0] == pytest.approx(10.0, abs=1e-9)
    assert result.raw.costs.min() == pytest.approx(result.raw.costs[0])


def test_planning_is_deterministic():
    a = MultiPathPlanner().plan(costmap("clutter"), START, GOAL)
    b = MultiPathPlanner().plan(costmap("clutter"), START, GOAL)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.points, y.points)


def test_fewer_than_three_only_when_no_more_distinct_paths_exist():
    # A walled corridor 0.5 m wide: every path is the same path.
    scene = window(boxes=[(-4.0, 0.25, 16.0, 7.0), (-4.0, -7.0, 16.0, -0.25)], ring=0.0)
    candidates = MultiPathPlanner().plan(scene.costmap(), START, GOAL)
    assert len(candidates) == 1
    # Two corridors around a long wall: exactly two distinct ways.
    two = window(
        boxes=[
            (-4.0, 2.0, 16.0, 7.0),
            (-4.0, -7.0, 16.0, -2.0),
            (2.0, -1.6, 8.0, 1.6),
        ],
        ring=0.0,
    )
    ys = [
        float(np.interp(5.0, c.points[:, 0], c.points[:, 1]))
        for c in MultiPathPlanner().plan(two.costmap(), START, GOAL)
    ]
    assert min(ys) < -1.6 and max(ys) > 1.6


def test_fields_and_textbook_astar_give_equal_optimal_costs():
    cm = costmap("clutter")
    fast = MultiPathPlanner(MultiPathOptions(max_anchors=12)).plan_detailed(cm, START, GOAL)
    slow = MultiPathPlanner(MultiPathOptions(max_anchors=12, search="astar")).plan_detailed(
        cm, START, GOAL
    )
    assert np.array_equal(fast.raw.anchor, slow.raw.anchor)
    assert np.allclose(fast.raw.costs, slow.raw.costs, rtol=1e-9, atol=1e-9)


def test_restricting_the_search_to_the_detour_ellipse_keeps_costs_exact():
    cm = costmap("clutter")
    tight = MultiPathPlanner(MultiPathOptions(max_detour=1.1)).plan_detailed(cm, START, GOAL)
    full = MultiPathPlanner(MultiPathOptions(max_detour=100.0)).plan_detailed(cm, START, GOAL)
    assert math.isfinite(tight.raw.radius)
    kept = {int(a): c for a, c in zip(tight.raw.anchor, tight.raw.costs, strict=True)}
    every = {int(a): c for a, c in zip(full.raw.anchor, full.raw.costs, strict=True)}
    assert set(kept) < set(every)  # some far detours are dropped ...
    for a, c in kept.items():  # ... and those kept have their true optimal cost
        assert c == pytest.approx(every[a], rel=1e-12)
        assert c <= tight.raw.radius


def test_a_detour_beyond_the_bound_falls_back_to_the_whole_grid():
    # A wall forces the only way round far outside the ellipse.
    scene = window(boxes=[(4.0, -6.0, 5.0, 7.0)], ring=0.0)
    result = MultiPathPlanner().plan_detailed(scene.costmap(), START, GOAL)
    assert result.raw.radius == math.inf
    assert result.raw.costs[0] > 16.0  # round the wall's end at y = -6
    assert not crossed_lethal(scene.costmap(), result.candidates[0].points)


def test_lethal_start_moves_to_the_nearest_free_cell_within_half_a_metre():
    cm = window(discs=[(0.3, 0.0, 0.5)]).costmap()  # the start is 0.2 m inside
    result = MultiPathPlanner().plan_detailed(cm, START, GOAL)
    assert result.start.moved
    free = cm.cell_to_world(np.array(result.start.cell))
    assert np.hypot(*(free - START.xy)) <= 0.5
    for c in result.candidates:
        assert np.allclose(c.points[0], START.xy)
        # Only the escape from the occupied start may cross lethal cells.
        k = int(np.argmin(np.hypot(*(c.points - free).T)))
        assert not crossed_lethal(cm, c.points[k:])


def test_deeply_lethal_start_raises_start_occupied():
    cm = window(discs=[(0.0, 0.0, 1.0)]).costmap()
    with pytest.raises(StartOccupied):
        MultiPathPlanner().plan(cm, START, GOAL)
    with pytest.raises(StartOccupied):
        MultiPathPlanner().plan(cm, Pose2D(-50.0, 0.0, 0.0), GOAL)


def test_lethal_goal_moves_within_a_metre_else_goal_occupied():
    cm = window(discs=[(10.0, 0.5, 0.8)]).costmap()  # the goal is 0.3 m inside
    candidates = MultiPathPlanner().plan(cm, START, GOAL)
    for c in candidates:
        assert np.hypot(*(c.points[-1] - GOAL)) <= 1.0
        assert cm.cost_at(c.points[-1][None])[0] < LETHAL
    deep = window(boxes=[(8.0, -2.0, 12.0, 2.0)]).costmap()
    with pytest.raises(GoalOccupied):
        MultiPathPlanner().plan(deep, START, GOAL)


def test_unreachable_goal_raises_no_valid_path():
    ring = Scene(x_range=(-4.0, 16.0), y_range=(-7.0, 7.0), resolution=0.1)
    cm = ring.costmap()
    cost = cm.cost.copy()
    centres = cm.cell_to_world(np.stack(np.indices(cm.shape), axis=-1))
    d = np.hypot(centres[..., 0] - 10.0, centres[..., 1])
    cost[(d > 1.0) & (d < 1.4)] = LETHAL  # a closed wall around the goal
    walled = type(cm)(cost=cost, origin=cm.origin, resolution=cm.resolution)
    with pytest.raises(NoValidPath):
        MultiPathPlanner().plan(walled, START, GOAL)


def test_goal_outside_the_window_is_planned_to_the_window_edge_toward_it():
    cm = costmap("obstacle")  # x up to 16 m
    far = np.array([40.0, 6.0])
    candidates = MultiPathPlanner().plan(cm, START, far)
    end = candidates[0].points[-1]
    assert all(np.allclose(c.points[-1], end) for c in candidates)
    x_max = cm.extent[1]
    assert x_max - end[0] < cm.resolution  # on the edge cell
    # ... where the straight line start -> goal leaves the window (y = 6 * 16 / 40).
    assert end[1] == pytest.approx(16.0 * 6.0 / 40.0, abs=cm.resolution)


def test_goal_outside_the_window_behind_a_blocked_edge_raises_goal_out_of_bounds():
    cm = window(boxes=[(15.0, -7.0, 16.0, 7.0)]).costmap()
    with pytest.raises(GoalOutOfBounds):
        MultiPathPlanner().plan(cm, START, np.array([40.0, 0.0]))
    with pytest.raises(GoalOutOfBounds):
        MultiPathPlanner().plan(cm, START, np.array([math.nan, 0.0]))


def test_registry_builds_the_planner_from_config_and_checks_parameters():
    assert "multipath" in PLANNERS.names()
    planner = PLANNERS.build({"plugin": "multipath", "max_anchors": 10, "cluster_threshold": 1})
    assert isinstance(planner, MultiPathPlanner)
    assert planner.options.max_anchors == 10 and planner.options.cluster_threshold == 1.0
    with pytest.raises(ConfigError):
        PLANNERS.build({"plugin": "multipath", "anchors": 10})
    with pytest.raises(ConfigError):
        PLANNERS.build({"plugin": "multipath", "search": "bfs"})
    with pytest.raises(ConfigError):
        PLANNERS.build({"plugin": "multipath", "min_candidates": 7})


def test_a_goal_in_the_start_cell_gives_the_straight_step():
    goal = np.array([0.02, 0.01])
    (only,) = MultiPathPlanner().plan(costmap("open"), START, goal)
    assert np.allclose(only.points, [START.xy, goal])
    assert only.length == pytest.approx(np.hypot(0.02, 0.01))
