"""The footprint's extent toward neighbours: a 0.5 m wide robot passes where it fits."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from navcore.control import OrcaController, OrcaOptions
from navcore.control.footprint import footprint_extent
from navcore.control.safety import FootprintGuard
from navcore.geometry import footprint_polygon, point_polygon_distance
from navcore.types import HumanState, Pose2D, VelocityCommand

from .test_controller import drive


def test_extent_ahead_abeam_and_at_the_corner():
    e = footprint_extent(np.radians([0.0, 90.0, 180.0, -90.0]), 0.55, 0.25, margin=0.0)
    assert np.allclose(e, [0.55, 0.25, 0.55, 0.25])
    corner = math.atan2(0.25, 0.55)
    assert np.isclose(
        footprint_extent(np.array([corner]), 0.55, 0.25, margin=0.0)[0], math.hypot(0.55, 0.25)
    )


@given(st.floats(-math.pi, math.pi), st.floats(0.0, 0.6))
def test_extent_bounds_the_footprint_within_the_margin(bearing, margin):
    e = float(footprint_extent(np.array([bearing]), 0.55, 0.25, margin=margin)[0])
    assert 0.25 - 1e-9 <= e <= math.hypot(0.55, 0.25) + 1e-9
    # Every direction within the margin reaches the rectangle's edge no farther than e.
    poly = footprint_polygon(0.0, 0.0, 0.0, 1.1, 0.5)
    for b in np.linspace(bearing - margin, bearing + margin, 7):
        p = np.array([[math.cos(b), math.sin(b)]]) * (e + 1e-6)
        assert point_polygon_distance(p, poly)[0] >= 0.0
    # With no margin the extent is exactly the distance to the edge along the bearing.
    e0 = float(footprint_extent(np.array([bearing]), 0.55, 0.25, margin=0.0)[0])
    u = np.array([[math.cos(bearing), math.sin(bearing)]])
    assert point_polygon_distance(u * (e0 - 1e-3), poly)[0] == 0.0
    assert point_polygon_distance(u * (e0 + 1e-3), poly)[0] > 0.0


def _standing(pid, xy):
    return HumanState(pid, np.array(xy, float), np.zeros(2), 0.0, False)


def _pass_between(options: OrcaOptions) -> float:
    """Drive straight between two people 1.2 m apart; returns how far the robot got [m]."""
    people = [_standing(1, (3.0, 0.6)), _standing(2, (3.0, -0.6))]
    path = np.array([[0.0, 0.0], [6.0, 0.0]])
    pose, log = drive(OrcaController(options), path, steps=150, people_at=lambda t: people)
    for p, _, _ in log:  # never touches either person
        fp = footprint_polygon(p.x, p.y, p.theta)
        gaps = point_polygon_distance(np.array([q.position for q in people]), fp) - 0.2
        assert gaps.min() > 0.0
    return pose.x


def test_footprint_passes_a_gap_that_the_circumscribed_disc_cannot():
    assert _pass_between(OrcaOptions(footprint=True)) > 5.0
    assert _pass_between(OrcaOptions(footprint=False)) < 3.0


def test_footprint_obstacles_pass_a_narrow_door():
    door = np.array([[[3.0, 0.5], [3.0, 5.0]], [[3.0, -0.5], [3.0, -5.0]]])
    path = np.array([[0.0, 0.0], [6.0, 0.0]])
    narrow, log = drive(OrcaController(OrcaOptions()), path, steps=150, obstacles=door)
    disc, _ = drive(
        OrcaController(OrcaOptions(footprint_obstacles=False)), path, steps=150, obstacles=door
    )
    guard = FootprintGuard()
    assert all(guard.clearance(p, door, np.zeros((0, 2))) > 0.0 for p, _, _ in log)
    assert narrow.x > 5.0
    assert disc.x < 3.0


def test_guard_refuses_a_turn_that_swings_the_nose_into_a_wall():
    guard = FootprintGuard()
    wall = np.array([[[-3.0, 0.35], [3.0, 0.35]]])  # 0.1 m beside the robot's left side
    pose = Pose2D(0.0, 0.0, 0.0)
    cmd, weakened = guard.check(pose, VelocityCommand(0.0, 1.0), wall, np.zeros((0, 2)))
    assert weakened and cmd.w == 0.0
    # Driving along the wall is fine, and so is turning away when there is room.
    cmd, weakened = guard.check(pose, VelocityCommand(0.5, 0.0), wall, np.zeros((0, 2)))
    assert not weakened and cmd.v == 0.5
    far = np.array([[[-3.0, 2.0], [3.0, 2.0]]])
    cmd, weakened = guard.check(pose, VelocityCommand(0.0, 1.0), far, np.zeros((0, 2)))
    assert not weakened


def test_guard_stops_short_of_a_person():
    guard = FootprintGuard()
    person = np.array([[0.55 + 0.2 + 0.06, 0.0]])  # 6 cm ahead of the nose
    cmd, weakened = guard.check(
        Pose2D(0, 0, 0), VelocityCommand(0.8, 0.0), np.zeros((0, 2, 2)), person
    )
    assert weakened and cmd.v == 0.0


def test_batched_clearances_equal_the_clearance_of_each_pose():
    # The guard judges all roll-out poses in one pass; each value must be exactly the
    # single-pose clearance (segments crossing, starting inside, people inside or not;
    # overlaps measured as a negative depth).
    guard = FootprintGuard()
    rng = np.random.default_rng(0)
    seen_overlap = seen_person = 0
    for i in range(400):
        segs = rng.uniform(-1.5, 1.5, (int(rng.integers(0, 8)), 2, 2))
        if i % 4 == 0 and len(segs):
            segs[0, 0] = rng.uniform(-0.2, 0.2, 2)  # starts inside the footprint
        people = rng.uniform(-1.5, 1.5, (int(rng.integers(0, 4)), 2))
        poses = np.c_[rng.uniform(-0.5, 0.5, (4, 2)), rng.uniform(-4, 4, 4)]
        got = guard.clearances(poses, segs, people)
        want = [guard.clearance(Pose2D(*p), segs, people) for p in poses]
        np.testing.assert_array_equal(got, want)
        seen_overlap += int((got < 0.0).sum())
        seen_person += int(len(people) > 0 and not len(segs))
    assert seen_overlap > 0 and seen_person > 0


def test_overlap_with_an_outline_is_measured_and_may_not_deepen():
    # A wall outline 0.1 m inside the front half of the footprint's left side (cell
    # outlines lie beyond the points): the overlap has a depth, turning the nose further in
    # deepens it and is refused, turning out of it and driving along it are allowed.
    guard = FootprintGuard()
    wall = np.array([[[0.2, 0.15], [3.0, 0.15]]])
    nobody = np.zeros((0, 2))
    pose = Pose2D(0.0, 0.0, 0.0)
    now = guard.clearance(pose, wall, nobody)
    assert -0.15 < now < -0.05
    deeper = guard.clearance(Pose2D(0.0, 0.0, 0.2), wall, nobody)
    assert deeper < now
    cmd, weakened = guard.check(pose, VelocityCommand(0.0, 1.0), wall, nobody)
    assert weakened and cmd.w == 0.0
    assert not guard.check(pose, VelocityCommand(0.0, -1.0), wall, nobody)[1]
    assert not guard.check(pose, VelocityCommand(0.5, 0.0), wall, nobody)[1]


def test_the_controller_guard_keeps_the_safety_margin_from_people():
    # Perceived positions are a few centimetres off: a left turn that swings the front
    # corner to 5 cm of a perceived person's 0.2 m disc (the bare guard's 3 cm margin would
    # allow it) is refused, as the guard keeps ORCA's 0.05 m safety margin from people too.
    ctrl = OrcaController(OrcaOptions())
    pose, turn, nothing = Pose2D(0.0, 0.0, 0.0), VelocityCommand(0.0, 1.0), np.zeros((0, 2, 2))
    person = np.array([[0.45, 0.65]])
    bare = FootprintGuard(person_radius=0.2)
    rollout = np.array(bare._rollout(pose, turn))
    assert 0.03 < bare.clearances(rollout, nothing, person).min() < 0.05
    assert not bare.check(pose, turn, nothing, person)[1]
    assert ctrl._guard.person_radius == 0.2 + 0.05
    cmd, weakened = ctrl._guard.check(pose, turn, nothing, person)
    assert weakened and cmd.w == 0.0


def test_what_the_guard_leaves_out_of_reach_never_changes_its_decision():
    # Segments and people farther than the roll-outs can bring the footprint within the
    # margin are left out; a guard that keeps everything (a huge max_speed only widens
    # the reach) must decide the same on random scenes.
    guard, keep_all = FootprintGuard(), FootprintGuard(max_speed=100.0)
    rng = np.random.default_rng(1)
    weakened = 0
    for _ in range(300):
        segs = rng.uniform(-2.5, 2.5, (int(rng.integers(0, 10)), 2, 2))
        people = rng.uniform(-2.5, 2.5, (int(rng.integers(0, 5)), 2))
        pose = Pose2D(*rng.uniform(-0.3, 0.3, 2), float(rng.uniform(-3, 3)))
        cmd = VelocityCommand(float(rng.uniform(-0.3, 0.8)), float(rng.uniform(-1, 1)))
        got = guard.check(pose, cmd, segs, people)
        assert got == keep_all.check(pose, cmd, segs, people)
        weakened += got[1]
    assert 0 < weakened < 300
