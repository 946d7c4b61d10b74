"""NavStack on the simulator: every stage's output, asynchronous selection, overrides."""

from __future__ import annotations

import numpy as np
import pytest

from navcore import pipeline_types as st
from navcore.backends.sim import SimBackend
from navcore.errors import GoalOccupied, GoalOutOfBounds, StaleCandidates
from navcore.pipeline import PLAN_HISTORY, NavStack


def _stack(selector="social", **selection):
    sections = {"selection": selection} if selection else {}
    return NavStack.from_config(None, selector=selector, **sections)


def _drive(stack: NavStack, backend: SimBackend, n: int):
    results = []
    for _ in range(n):
        tick = stack.tick(backend.sense())
        backend.command(tick.command)
        results.append(tick)
    return results


@pytest.fixture
def ladder():
    backend = SimBackend("wiping-glass-wall", seed=3)
    yield backend
    backend.stop()


def test_tick_reports_every_stage(ladder):
    stack = _stack()
    stack.set_goal(ladder.sim.goal, check=False)
    ticks = _drive(stack, ladder, 20)
    last = ticks[-1]
    assert last.status == st.NAVIGATING
    assert last.people, "the person on the ladder is perceived"
    assert last.predictions is not None
    assert last.predictions.samples.shape[1:] == (20, 6, 2)
    assert last.costmap is not None and last.costmap.lethal.any()
    assert 1 <= len(last.candidates) <= 6
    assert last.followed is not None and last.followed in last.candidates
    assert last.reference is not None
    assert {"perception", "prediction", "costmap", "planning", "selection", "control"} <= set(
        last.timings
    )
    assert any(t.replanned for t in ticks[1:]), "replanning happens at its own rate"
    assert sum(t.replanned for t in ticks) <= 6  # 2 Hz over 2 s, not every tick
    assert abs(last.command.v) <= 0.8 + 1e-9 and abs(last.command.w) <= 1.0 + 1e-9
    # The robot moves toward the goal.
    assert ladder.sim.robot_pose.x > 0.3


def test_selector_latency_is_honoured_in_simulated_time(ladder):
    stack = _stack("oracle", simulated_latency=1.5, skip_when_nobody=False, reselect_period=0.5)
    stack.set_goal(ladder.sim.goal, check=False)
    pending: float | None = None
    pending_plan: float | None = None
    applied = []
    for tick in _drive(stack, ladder, 60):
        if tick.request is not None:
            assert pending is None, "a second request while one is in flight"
            pending, pending_plan = tick.request.stamp, tick.request.plan_stamp
            assert pending_plan == tick.plan_stamp and pending_plan is not None
        if tick.new_selection is not None:
            assert pending is not None
            assert tick.new_selection.stamp == pytest.approx(pending)
            # the index means the set the request showed, planned then
            assert tick.new_selection.plan_stamp == pending_plan
            delay = tick.stamp - pending
            assert 1.5 - 1e-6 <= delay < 1.5 + 0.1 + 1e-6
            assert tick.new_selection.latency == pytest.approx(1.5)
            applied.append(delay)
            pending = None
    assert len(applied) >= 2


def test_operator_override_holds_then_releases(ladder):
    stack = _stack("oracle", skip_when_nobody=False, reselect_period=0.3)
    stack.set_goal(ladder.sim.goal, check=False)
    _drive(stack, ladder, 12)
    assert len(stack.candidates) >= 2
    index = len(stack.candidates) - 1
    sel = stack.override(index=index, hold=1.0)
    assert sel.source == "operator"
    held = _drive(stack, ladder, 8)
    for tick in held:
        assert tick.selection is not None and tick.selection.source == "operator"
        assert tick.new_selection is None, "the selector's answers are ignored while held"
        assert tick.request is None
    after = _drive(stack, ladder, 15)
    assert any(t.new_selection is not None and t.new_selection.source != "operator" for t in after)


def test_override_refuses_bad_input(ladder):
    stack = _stack()
    stack.set_goal(ladder.sim.goal, check=False)
    _drive(stack, ladder, 3)
    with pytest.raises(IndexError, match="does not exist"):
        stack.override(index=99)
    with pytest.raises(ValueError, match="exactly one"):
        stack.override()
    with pytest.raises(ValueError, match="two finite points"):
        stack.override(path=np.array([[0.0, np.nan], [1.0, 1.0]]))
    path_sel = stack.override(path=np.array([[0.0, 0.0], [3.0, 2.0], [12.0, 0.0]]))
    assert path_sel.index == -1 and path_sel.source == "operator"


def test_an_override_names_the_candidate_set_it_was_made_on(ladder):
    """An index with a plan stamp means that set's candidate, however often the stack has
    replanned since; a set no longer kept is refused, and a new goal forgets every set."""
    stack = _stack()
    stack.set_goal(ladder.sim.goal, check=False)
    seen = None
    for tick in _drive(stack, ladder, 40):
        if seen is None and len(tick.candidates) >= 2:
            seen = tick  # what an operator's screen showed
    assert seen is not None and seen.plan_stamp is not None
    assert stack.plan_stamp is not None and stack.plan_stamp > seen.plan_stamp, "replanned since"
    assert stack.candidates is not seen.candidates
    index = len(seen.candidates) - 1
    sel = stack.override(index=index, plan_stamp=seen.plan_stamp + 4e-4)  # a rounded stamp
    assert sel.index == index and sel.plan_stamp == seen.plan_stamp
    assert sel.num_candidates == len(seen.candidates)
    np.testing.assert_array_equal(sel.path, seen.candidates[index].points)
    # followed through the current candidate nearest it, like a selector's late answer
    tick = stack.tick(ladder.sense())
    assert tick.reference is sel.path and tick.followed in tick.candidates
    # without a stamp: the current set
    now = stack.override(index=0)
    assert now.plan_stamp == stack.plan_stamp
    np.testing.assert_array_equal(now.path, stack.candidates[0].points)
    with pytest.raises(IndexError, match="does not exist"):
        stack.override(index=len(seen.candidates), plan_stamp=seen.plan_stamp)
    with pytest.raises(ValueError, match="goes with a candidate index"):
        stack.override(path=np.array([[0.0, 0.0], [1.0, 1.0]]), plan_stamp=seen.plan_stamp)
    with pytest.raises(StaleCandidates, match="is kept"):
        stack.override(index=0, plan_stamp=seen.plan_stamp + 0.05)  # between two plans
    # only the last PLAN_HISTORY sets are kept
    first = None
    for tick in _drive(stack, ladder, 10 * (PLAN_HISTORY + 2)):
        if tick.replanned and first is None:
            first = tick.plan_stamp
    assert first is not None
    with pytest.raises(StaleCandidates, match=f"the last {PLAN_HISTORY} plans"):
        stack.override(index=0, plan_stamp=first)
    stack.override(index=0, plan_stamp=stack.plan_stamp)
    stack.set_goal(ladder.sim.goal, check=False)
    assert stack.plan_stamp is None
    with pytest.raises(StaleCandidates, match="for an earlier goal"):
        stack.candidates_at(seen.plan_stamp)
    with pytest.raises(StaleCandidates, match="there are no candidates"):
        stack.candidates_at(stack._stamp + 1.0)  # nothing planned for the new goal yet


def test_goals_outside_the_map_or_in_obstacles_are_refused(ladder):
    stack = _stack()
    stack.set_goal(ladder.sim.goal, check=False)
    _drive(stack, ladder, 2)
    x1 = stack.costmap.extent[1]
    with pytest.raises(GoalOutOfBounds, match="outside the map"):
        stack.set_goal(np.array([x1 + 5.0, 0.0]))
    with pytest.raises(GoalOutOfBounds, match="finite"):
        stack.set_goal(np.array([np.inf, 0.0]))
    occupied = np.argwhere(stack.costmap.layers["obstacles"] > 0)
    wall_xy = stack.costmap.cell_to_world(occupied[len(occupied) // 2])
    with pytest.raises(GoalOccupied, match="inside an obstacle"):
        stack.set_goal(wall_xy)
    ok = stack.set_goal(np.array([3.0, -2.0]))
    assert np.allclose(stack.goal, ok)


def test_ground_truth_people_ablation(ladder):
    stack = NavStack.from_config(None, stack={"ground_truth_people": True})
    stack.set_goal(ladder.sim.goal, check=False)
    tick = _drive(stack, ladder, 2)[-1]
    truth_ids = {p.id for p in ladder.sim.truth().people}
    assert {p.id for p in tick.people} == truth_ids


def test_unreachable_vlm_falls_back_without_blocking_control(ladder):
    selector = {"plugin": "vlm", "base_url": "http://127.0.0.1:9/v1", "retries": 0, "timeout": 1.0}
    stack = _stack(selector, skip_when_nobody=False, fallback=["shortest"])
    stack.set_goal(ladder.sim.goal, check=False)
    ticks = _drive(stack, ladder, 30)
    got = [t.new_selection for t in ticks if t.new_selection is not None]
    assert got, "the fallback answered"
    assert got[0].source == "fallback"
    assert "vlm" in got[0].fallback_reason
    assert all(t.command is not None for t in ticks)
    stack.close()


def test_goal_reached_stops_the_robot(ladder):
    stack = _stack()
    pose = ladder.sim.robot_pose
    stack.set_goal(np.array([pose.x + 0.2, pose.y]), check=False)
    tick = _drive(stack, ladder, 1)[-1]
    assert tick.status == st.GOAL_REACHED
    assert tick.command.v == 0.0 and tick.command.w == 0.0


@pytest.mark.parametrize("predictor", ["learned", "constant_velocity"])
def test_predicting_at_the_planning_rate_moves_the_robot_exactly_alike(predictor):
    # Predictions and the full costmap are made on planning ticks (and at the planning
    # rate); the controller reads every tick's obstacle layer, and the predictor skips its
    # samples in between. The robot must move exactly as when everything runs every tick.
    runs = {}
    for every in (True, False):
        backend = SimBackend("photography", seed=1)
        stack = NavStack.from_config(
            None, selector="social", predict_every_tick=every, prediction={"plugin": predictor}
        )
        stack.set_goal(backend.sim.goal, check=False)
        runs[every] = _drive(stack, backend, 40)
        backend.stop()
    fresh = 0
    for a, b in zip(runs[True], runs[False], strict=True):
        assert a.command == b.command
        assert a.replanned == b.replanned
        assert a.costmap_changed
        if b.replanned:
            assert b.costmap_changed
        if b.costmap_changed:
            fresh += 1
            assert b.costmap.stamp == a.stamp
            np.testing.assert_array_equal(b.costmap.cost, a.costmap.cost)
            np.testing.assert_array_equal(b.predictions.samples, a.predictions.samples)
        else:  # the latest full costmap and predictions, from an earlier tick
            assert b.costmap.stamp < b.stamp and b.predictions.stamp < b.stamp
    assert 4 <= fresh < 20
    assert sum(bool(t.people) for t in runs[False]) > 20


def test_unannotated_requests_choose_exactly_as_annotated_ones():
    # annotate=False (batch runs without --out) leaves built-in selectors' requests with
    # the raw image only; they never read the drawing, so the robot moves exactly alike.
    runs = {}
    for annotate in (True, False):
        backend = SimBackend("photography", seed=1)
        stack = NavStack.from_config(None, selector="social", annotate=annotate)
        stack.set_goal(backend.sim.goal, check=False)
        runs[annotate] = _drive(stack, backend, 40)
        backend.stop()
    requests = {a: [t.request for t in runs[a] if t.request is not None] for a in runs}
    assert requests[True] and len(requests[True]) == len(requests[False])
    assert all(r.image is not None and r.uv for r in requests[True])
    assert all(r.image is None and r.raw_image is not None for r in requests[False])
    assert all(t.annotated_image is None for t in runs[False])
    for a, b in zip(runs[True], runs[False], strict=True):
        assert a.command == b.command
        assert (a.new_selection is None) == (b.new_selection is None)
        if a.new_selection is not None:
            assert a.new_selection.index == b.new_selection.index
    # The vlm selector needs the drawing: its requests are always annotated.
    vlm = {"plugin": "vlm", "base_url": "http://127.0.0.1:9/v1", "retries": 0, "timeout": 1.0}
    stack = NavStack.from_config(None, selector=vlm, annotate=False)
    assert stack.annotate
    stack.close()


def test_the_obstacle_window_is_the_controllers_reach_and_changes_nothing():
    # The controller sees the obstacle outline within its reach (ORCA's obstacle range,
    # the guard's roll-out, the back-up check) plus a cell; a wider window only adds
    # segments that cannot change a command.
    stack = NavStack.from_config(None, selector="social")
    assert stack.obstacle_radius == pytest.approx(stack.controller.obstacle_range + 0.1)
    # the back-up check reaches farthest: radius + back-up distance + obstacle radius
    assert stack.controller.obstacle_range == pytest.approx(0.61 + 0.3 + 0.61)
    runs = {}
    for radius in (None, 3.0):
        backend = SimBackend("queuing", seed=1)
        stack = NavStack.from_config(None, selector="social")
        if radius is not None:
            stack.obstacle_radius = radius
        stack.set_goal(backend.sim.goal, check=False)
        runs[radius] = _drive(stack, backend, 60)
        backend.stop()
    assert [t.command for t in runs[None]] == [t.command for t in runs[3.0]]
