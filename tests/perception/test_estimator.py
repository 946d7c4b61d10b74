from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from navcore.errors import ConfigError
from navcore.perception import PERCEPTION, SensorsEstimator, SensorsEstimatorOptions
from navcore.perception.estimator import GroundTruthEstimator
from navcore.perception.synthetic import MovingCrowd, person
from navcore.types import HumanState, Pose2D

ROBOT = Pose2D(0.0, 0.0, 0.0)


def run(estimator, crowd, ticks, *, camera_every=2, robot=ROBOT, frame_edit=None):
    """Tick at 10 Hz, a camera frame every ``camera_every`` ticks; yields (t, states)."""
    rng = np.random.default_rng(0)
    for k in range(ticks):
        t = 0.1 * k
        frame = crowd.at(t).frame(robot, stamp=t, with_image=k % camera_every == 0, rng=rng)
        if frame_edit is not None:
            frame = frame_edit(frame)
        yield t, frame, estimator.update(frame)


def test_walker_is_tracked_with_position_and_velocity_at_the_tick_rate():
    crowd = MovingCrowd((person(1, 3.0, 1.5, vx=0.2, vy=-1.0), person(2, 6.0, -1.0)))
    est = PERCEPTION.build("sensors", seed=1)
    n_states = []
    for t, frame, states in run(est, crowd, 30):
        n_states.append(len(states))
        if t < 1.5:
            continue
        truth = {p.id: p for p in frame.truth.people}
        assert len(states) == 2
        by_pos = sorted(states, key=lambda s: s.position[0])
        walker, stander = truth[1], truth[2]
        assert np.hypot(*(by_pos[0].position - walker.position)) < 0.15
        assert np.hypot(*(by_pos[1].position - stander.position)) < 0.15
        assert np.linalg.norm(by_pos[0].velocity - walker.velocity) < 0.3
        assert by_pos[0].dynamic and by_pos[1].speed < 0.25
        assert 0.3 < by_pos[0].z < 1.5
    assert all(n == 2 for n in n_states[4:])  # also on ticks without a camera image


def test_id_survives_a_five_frame_occlusion():
    # person 1 walks; it disappears from view for 5 camera frames (1 s at 5 Hz)
    crowd = MovingCrowd((person(1, 4.0, 1.0, vy=-0.5),), hidden={1: (1.0, 2.0)})
    est = SensorsEstimator()
    ids = set()
    for t, _, states in run(est, crowd, 40):
        if t < 0.3 or 1.0 <= t < 2.2:
            continue
        assert len(states) == 1
        ids.add(states[0].id)
    assert len(ids) == 1


def test_no_lidar_points_in_the_box_yields_no_state():
    crowd = MovingCrowd((person(1, 4.0, 0.0),))
    est = SensorsEstimator()

    def no_points(frame):
        return dataclasses.replace(frame, points=np.zeros((0, 3), np.float32))

    for _, _, states in run(est, crowd, 10, frame_edit=no_points):
        assert states == ()
    assert est.last_detections  # the person was detected all along


def test_registry_nested_options_and_errors():
    est = PERCEPTION.build(
        {
            "plugin": "sensors",
            "detector": {"plugin": "sim", "miss_rate": 0.0},
            "tracker": {"track_buffer": 10},
            "states": {"max_speed": 2.0},
        }
    )
    assert est.tracker.options.track_buffer == 10 and est.builder.options.max_speed == 2.0
    with pytest.raises(ConfigError):
        PERCEPTION.build({"plugin": "sensors", "tracker": {"nope": 1}})


def test_reset_forgets_tracks():
    crowd = MovingCrowd((person(1, 4.0, 0.0),))
    est = SensorsEstimator()
    *_, (_, _, states) = run(est, crowd, 6)
    assert states
    est.reset()
    assert est.update(crowd.at(0.0).frame(ROBOT, with_image=False)) == ()


def test_ground_truth_estimator_reports_truth_with_facing_and_height():
    crowd = MovingCrowd(
        (
            person(1, 3.0, 1.0, vx=1.0, heading=0.3),
            person(2, 5.0, -1.0, elevation=0.8),
            person(3, 30.0, 0.0),
        )
    )
    est = GroundTruthEstimator(PERCEPTION.options_type("ground_truth")(max_range=10.0))
    for k in range(5):
        frame = crowd.at(0.1 * k).frame(ROBOT, stamp=0.1 * k, with_image=False)
        states = est.update(frame)
    assert [s.id for s in states] == [1, 2]
    s1, s2 = states
    assert isinstance(s1, HumanState) and s1.dynamic
    assert np.allclose(s1.position, [3.4, 1.0]) and np.allclose(s1.velocity, [1.0, 0.0])
    assert s1.facing == pytest.approx(0.3) and s1.history.shape == (5, 2)
    assert s2.z > s1.z + 0.7
    with pytest.raises(ConfigError):
        est.update(dataclasses.replace(frame, truth=None))


def test_ground_truth_visible_only_uses_the_camera_view():
    crowd = MovingCrowd((person(1, 4.0, 0.0), person(2, -4.0, 0.0)))
    est = PERCEPTION.build({"plugin": "ground_truth", "visible_only": True})
    states = est.update(crowd.at(0.0).frame(ROBOT))
    assert [s.id for s in states] == [1]
    assert math.isclose(states[0].position_std, 0.01)


def test_ids_hold_while_the_robot_turns_in_place():
    """Five people side by side; the robot turns at 0.6 rad/s with a 5 Hz camera, so
    their boxes slide about 40 px between frames: camera-motion compensation keeps IDs."""
    crowd = MovingCrowd(tuple(person(i, 6.0, -1.6 + 0.8 * i) for i in range(5)))
    est = SensorsEstimator(
        SensorsEstimatorOptions(
            detector={"plugin": "sim", "miss_rate": 0.0, "false_positive_rate": 0.0}
        )
    )
    seen: set[int] = set()
    rng = np.random.default_rng(0)
    for k in range(16):
        t = 0.1 * k
        robot = Pose2D(0.0, 0.0, -0.4 + 0.6 * t)
        frame = crowd.at(t).frame(robot, stamp=t, with_image=k % 2 == 0, rng=rng)
        states = est.update(frame)
        seen |= {s.id for s in states}
        for s in states:
            nearest = min(np.hypot(*(s.position - p.position)) for p in frame.truth.people)
            assert nearest < 0.2
    assert len(seen) == 5
