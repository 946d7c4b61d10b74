"""The "orca" controller end to end on a simple unicycle simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from navcore.control import CONTROLLERS, Controller, OrcaController, OrcaOptions, RobotState
from navcore.control.base import ARRIVED, BLOCKED, RECOVERING
from navcore.errors import ConfigError
from navcore.metrics.social import person_gaps
from navcore.types import HumanState, Pose2D, VelocityCommand

DT = 0.1


def person(pid: int, xy, v=(0.0, 0.0)) -> HumanState:
    return HumanState(pid, np.array(xy, float), np.array(v, float), 0.0, True)


def step(pose: Pose2D, cmd: VelocityCommand) -> Pose2D:
    th = pose.theta + cmd.w * DT
    vx = cmd.v * math.cos(pose.theta) - cmd.vy * math.sin(pose.theta)
    vy = cmd.v * math.sin(pose.theta) + cmd.vy * math.cos(pose.theta)
    return Pose2D(pose.x + vx * DT, pose.y + vy * DT, th)


def drive(ctrl, path, *, steps, people_at=None, obstacles=np.zeros((0, 2, 2)), start=None):
    """Run the controller on a kinematic robot; people_at(t) -> list[HumanState]."""
    pose = start or Pose2D(0.0, 0.0, 0.0)
    cmd = VelocityCommand()
    log = []
    for k in range(steps):
        t = k * DT
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        vel = np.array([cmd.v * c - cmd.vy * s, cmd.v * s + cmd.vy * c])
        state = RobotState(pose, vel, cmd.w)
        people = people_at(t) if people_at else []
        out = ctrl.compute(state, path, people, obstacles, stamp=t)
        log.append((pose, out, people))
        cmd = out.command
        pose = step(pose, cmd)
    return pose, log


def test_registry_builds_the_orca_controller():
    ctrl = CONTROLLERS.build({"plugin": "orca", "lookahead": 2.0, "responsibility": "half"})
    assert isinstance(ctrl, OrcaController) and isinstance(ctrl, Controller)
    assert ctrl.options.lookahead == 2.0
    with pytest.raises(ConfigError, match="unknown parameter"):
        CONTROLLERS.build({"plugin": "orca", "look_ahead": 2.0})
    with pytest.raises(ConfigError, match="responsibility"):
        CONTROLLERS.build({"plugin": "orca", "responsibility": "selfish"})


def test_follows_an_l_shaped_path_to_the_goal():
    path = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])
    ctrl = OrcaController()
    pose, log = drive(ctrl, path, steps=300)
    assert math.hypot(pose.x - 4.0, pose.y - 4.0) <= 0.25
    assert log[-1][1].status == ARRIVED and log[-1][1].recovery is None
    assert all(abs(o.command.v) <= 0.8 + 1e-9 and abs(o.command.w) <= 1.0 + 1e-9 for _, o, _ in log)
    assert all(o.recovery is None for _, o, _ in log)
    assert np.allclose(log[0][1].subgoal, [1.5, 0.0])  # 1.5 m look-ahead


def test_passes_a_person_walking_towards_it_without_contact():
    path = np.array([[0.0, 0.0], [10.0, 0.0]])

    def people_at(t):
        return [person(1, (9.0 - 1.0 * t, 0.05), (-1.0, 0.0))]

    pose, log = drive(OrcaController(), path, steps=200, people_at=people_at)
    gaps = [
        person_gaps(np.array([p.x, p.y, p.theta]), ppl[0].position[None], length=1.1,
                    width=0.5, radius=0.2)[0][0]
        for p, _, ppl in log
    ]  # fmt: skip
    assert min(gaps) > 0.0
    assert pose.x > 9.0  # and still got there


def test_crossing_person_is_avoided():
    path = np.array([[0.0, 0.0], [10.0, 0.0]])

    def people_at(t):
        return [person(1, (4.0, -4.0 + 0.8 * t), (0.0, 0.8))]

    _, log = drive(OrcaController(), path, steps=200, people_at=people_at)
    gaps = [
        person_gaps(np.array([p.x, p.y, p.theta]), ppl[0].position[None], length=1.1,
                    width=0.5, radius=0.2)[0][0]
        for p, _, ppl in log
    ]  # fmt: skip
    assert min(gaps) > 0.0


def test_blocked_by_a_wall_runs_wait_rotate_back_up_in_order():
    path = np.array([[0.0, 0.0], [6.0, 0.0]])
    wall = np.array([[[2.0, -5.0], [2.0, 5.0]]])
    _, log = drive(OrcaController(), path, steps=400, obstacles=wall)
    order = []
    for _, out, _ in log:
        if out.recovery and (not order or order[-1] != out.recovery):
            order.append(out.recovery)
        if out.recovery:
            assert out.status in (RECOVERING, BLOCKED)
    assert order[:3] == ["wait", "rotate", "back_up"]
    assert all(p.x <= 2.0 - 0.61 + 1e-6 for p, _, _ in log)  # the nose (0.55 m) never hits


def test_back_up_is_refused_with_something_behind():
    opts = OrcaOptions(progress_window=1.0, wait_time=0.2, rotate_angle=0.1)
    ctrl = OrcaController(opts)
    path = np.array([[0.0, 0.0], [6.0, 0.0]])
    walls = np.array([[[0.7, -5.0], [0.7, 5.0]], [[-1.1, -5.0], [-1.1, 5.0]]])
    statuses = []
    for k in range(60):  # the robot does not move (kinematics left out on purpose)
        out = ctrl.compute(RobotState(Pose2D(0, 0, 0)), path, [], walls, stamp=k * DT)
        statuses.append((out.recovery, out.status))
        if out.recovery == "back_up":
            assert out.status == BLOCKED and out.command.v == 0.0
    assert ("back_up", BLOCKED) in statuses


def test_holonomic_robot_moves_sideways_without_turning_first():
    ctrl = OrcaController(OrcaOptions(holonomic=True, max_accel=10.0))
    path = np.array([[0.0, 0.0], [0.0, 5.0]])
    out = ctrl.compute(RobotState(Pose2D(0, 0, 0)), path, [], np.zeros((0, 2, 2)), stamp=0.0)
    assert out.command.vy > 0.5 and abs(out.command.v) < 1e-9


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-3, 3), st.floats(-3, 3), st.floats(-math.pi, math.pi),
    st.floats(-0.3, 0.8), st.floats(-1.0, 1.0), st.lists(
        st.tuples(st.floats(-4, 4), st.floats(-4, 4), st.floats(-1, 1), st.floats(-1, 1)),
        max_size=6,
    ),
)  # fmt: skip
def test_commands_respect_the_limits(x, y, theta, v, w, crowd):
    ctrl = OrcaController()
    pose = Pose2D(x, y, theta)
    state = RobotState(pose, v * np.array([math.cos(theta), math.sin(theta)]), w)
    people = [person(i, (px, py), (vx, vy)) for i, (px, py, vx, vy) in enumerate(crowd)]
    out = ctrl.compute(state, np.array([[0.0, 0.0], [5.0, 1.0]]), people, np.zeros((0, 2, 2)),
                       stamp=0.0)  # fmt: skip
    assert np.linalg.norm(out.velocity) <= 0.8 + 1e-9
    assert -0.3 - 1e-9 <= out.command.v <= 0.8 + 1e-9 and abs(out.command.w) <= 1.0 + 1e-9
    assert abs(out.command.v - v) <= 0.1 + 1e-9 and abs(out.command.w - w) <= 0.2 + 1e-9


def test_robot_state_from_odometry():
    s = RobotState.from_odometry(Pose2D(1.0, 2.0, math.pi / 2), (0.5, 0.2))
    np.testing.assert_allclose(s.velocity, [0.0, 0.5], atol=1e-12)
    assert s.forward_speed == pytest.approx(0.5) and s.yaw_rate == 0.2


def test_backs_away_from_someone_standing_too_close_ahead():
    # A person 0.8 m ahead of the centre is inside ORCA's reach of the 0.55 m nose: ORCA
    # asks to move straight back. The robot reverses (the guard clears it) instead of
    # trying to turn round where its corners cannot swing.
    path = np.array([[0.0, 0.0], [10.0, 0.0]])

    def people_at(t):
        return [person(1, (0.8, 0.02))]

    pose, log = drive(OrcaController(), path, steps=20, people_at=people_at)
    assert log[0][1].command.v < 0.0 and log[0][1].status == "following"
    assert pose.x < -0.04
    turning, tlog = drive(
        OrcaController(OrcaOptions(reverse_threshold=0.0)), path, steps=20, people_at=people_at
    )
    assert tlog[0][1].status == "rotating" and turning.x == 0.0
