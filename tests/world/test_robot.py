"""Robot kinematics and contacts: limits, exact integration, holonomic mode, collisions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from navcore.types import Pose2D, VelocityCommand
from navcore.world import SimConfig, Simulator, parse_scenario
from navcore.world.robot import Odometry, OdometryOptions, RobotBase, RobotOptions, integrate
from tests.world.conftest import corridor

NO_CAMERA = {"camera_rate": 0.0}


@given(
    v=st.floats(-3, 3), w=st.floats(-5, 5), vy=st.floats(-3, 3), holo=st.booleans(),
    steps=st.integers(1, 30),
)  # fmt: skip
@settings(max_examples=60, deadline=None)
def test_commands_never_exceed_velocity_or_acceleration_limits(
    v: float, w: float, vy: float, holo: bool, steps: int
) -> None:
    o = RobotOptions(holonomic=holo)
    base = RobotBase(o, Pose2D(0, 0, 0))
    dt = 0.1
    for _ in range(steps):
        prev = (base.v, base.vy, base.w)
        pose, nv, nvy, nw = base.propose(VelocityCommand(v, w, vy), dt)
        assert -o.max_reverse - 1e-12 <= nv <= o.max_speed + 1e-12
        assert abs(nw) <= o.max_yaw_rate + 1e-12
        assert abs(nv - prev[0]) <= o.max_accel * dt + 1e-12
        assert abs(nw - prev[2]) <= o.max_yaw_accel * dt + 1e-12
        assert abs(nvy) <= (o.max_lateral + 1e-12 if holo else 0.0)
        base.accept(pose, nv, nvy, nw)


def test_reaches_top_speed_after_the_acceleration_time() -> None:
    base = RobotBase(RobotOptions(), Pose2D(0, 0, 0))
    for _ in range(7):
        base.accept(*base.propose(VelocityCommand(5.0, 0.0), 0.1))
    assert base.v == pytest.approx(0.7)
    for _ in range(5):
        base.accept(*base.propose(VelocityCommand(5.0, 0.0), 0.1))
    assert base.v == pytest.approx(0.8)


def test_arc_integration_is_exact() -> None:
    # A full circle of radius v / w comes back to the start.
    p = Pose2D(1.0, 2.0, 0.3)
    w = 0.5
    steps = 100
    dt = 2 * math.pi / w / steps
    for _ in range(steps):
        p = integrate(p, 0.4, 0.0, w, dt)
    assert (p.x, p.y) == pytest.approx((1.0, 2.0), abs=1e-9)
    q = integrate(Pose2D(0, 0, 0), 0.4, 0.0, w, math.pi / w)  # half circle: 2r to the left
    assert (q.x, q.y, abs(q.theta)) == pytest.approx((0.0, 1.6, math.pi), abs=1e-9)


def test_holonomic_mode_moves_sideways_only_when_enabled() -> None:
    side = VelocityCommand(0.0, 0.0, 0.4)
    for holo, expect_y in ((False, 0.0), (True, 0.4 * 2.0 - 0.5 * 1.0 * 0.4**2)):
        sim = Simulator(
            "walking-talk", SimConfig(robot=RobotOptions(holonomic=holo), camera_rate=0)
        )
        for _ in range(20):
            sim.step(side)
        assert sim.robot_pose.y == pytest.approx(expect_y, abs=0.02)
        assert sim.robot_pose.x == pytest.approx(0.0, abs=1e-9)


def test_odometry_tracks_the_true_pose_closely_and_is_still_at_rest() -> None:
    rng = np.random.default_rng(3)
    odo = Odometry(OdometryOptions(), Pose2D(0, 0, 0), rng)
    truth = Pose2D(0, 0, 0)
    for _ in range(300):
        truth = integrate(truth, 0.8, 0.0, 0.2, 0.1)
        odo.update(0.8, 0.0, 0.2, 0.1)
    assert odo.pose.distance_to(truth.xy) < 0.05
    before = odo.pose
    odo.update(0.0, 0.0, 0.0, 0.1)
    assert odo.pose == before and odo.measured == (0.0, 0.0)


def wall_ahead() -> Simulator:
    doc = corridor(walls=[*corridor()["walls"], {"from": [2.0, -2.0], "to": [2.0, 2.0]}])
    return Simulator(parse_scenario(doc), NO_CAMERA, seed=0)


def test_driving_into_a_wall_is_refused_and_counted_once() -> None:
    sim = wall_ahead()
    touched = []
    for _ in range(60):
        _, _, _, _, info = sim.step(VelocityCommand(0.8, 0.0))
        touched.append(info["collision"])
    # The front (0.55 m ahead of the centre) stops at the wall: centre short of 1.45 m.
    assert 1.3 < sim.robot_pose.x <= 1.45 + 1e-9
    assert any(touched)
    assert sim.collisions == 1  # one contact event however long it is pushed
    # Backing off ends the contact; driving in again is a second event.
    for _ in range(10):
        sim.step(VelocityCommand(-0.4, 0.0))
    for _ in range(20):
        sim.step(VelocityCommand(0.8, 0.0))
    assert sim.collisions == 2


def test_a_person_walking_into_the_stopped_robot_is_a_collision() -> None:
    doc = corridor(people=[{"id": 1, "activity": "walking", "position": [5, 0], "speed": 1.0,
                            "waypoints": [[-2, 0]]}])  # fmt: skip
    sim = Simulator(parse_scenario(doc), NO_CAMERA, seed=0)
    hits = [sim.step(VelocityCommand.stop())[4]["collision"] for _ in range(60)]
    assert any(hits) and sim.collisions == 1
    sample = sim.episode_sample()
    assert isinstance(sample.collision, bool)


def test_nobody_up_a_ladder_can_be_touched() -> None:
    doc = corridor(people=[{"id": 1, "activity": "wiping", "position": [1.0, 0.0],
                            "heading_deg": 0, "elevation": 1.0}])  # fmt: skip
    sim = Simulator(parse_scenario(doc), NO_CAMERA, seed=0)
    for _ in range(20):
        sim.step(VelocityCommand(0.5, 0.0))
    assert sim.collisions == 0 and sim.robot_pose.x > 0.8
