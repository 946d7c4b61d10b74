from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from navcore.errors import ConfigError
from navcore.perception import DETECTORS
from navcore.perception.detect_sim import SimDetector, SimDetectorOptions
from navcore.perception.synthetic import SyntheticScene, Wall, person
from navcore.types import Pose2D

EXACT = SimDetectorOptions(
    box_noise_px=0.0, box_noise_rel=0.0, miss_rate=0.0, false_positive_rate=0.0
)
ROBOT = Pose2D(0.0, 0.0, 0.0)


def detect(scene, *, options=EXACT, with_depth=True, robot=ROBOT):
    return SimDetector(options).detect(scene.frame(robot, with_depth=with_depth))


def test_boxes_the_visible_person_with_a_plausible_box():
    (d,) = detect(SyntheticScene((person(1, 4.0, 0.5),)))
    cam_height = 240
    x0, y0, x1, y1 = d.box
    assert x1 < 160  # the person is to the robot's left: image left half
    assert 0 <= y0 < 120 < y1 <= cam_height
    assert 0.2 < (x1 - x0) / (y1 - y0) < 0.4  # a standing body
    assert 0.5 < d.score <= 1.0


@pytest.mark.parametrize("with_depth", [True, False], ids=["depth", "geometric"])
def test_person_hidden_behind_a_nearer_one_is_not_detected(with_depth):
    scene = SyntheticScene((person(1, 3.0, 0.0), person(2, 6.0, 0.0)))
    dets = detect(scene, with_depth=with_depth)
    assert len(dets) == 1


@pytest.mark.parametrize("with_depth", [True, False], ids=["depth", "geometric"])
def test_partly_hidden_person_gets_a_shrunk_box_and_lower_score(with_depth):
    alone = detect(SyntheticScene((person(2, 6.0, 0.3),)), with_depth=with_depth)[0]
    # a nearer person covers the right part of the far one
    scene = SyntheticScene((person(1, 3.0, -0.05), person(2, 6.0, 0.3)))
    dets = detect(scene, with_depth=with_depth)
    assert len(dets) == 2
    far = min(dets, key=lambda d: d.box[3] - d.box[1])
    assert far.box[2] - far.box[0] < 0.8 * (alone.box[2] - alone.box[0])
    assert far.box[0] == pytest.approx(alone.box[0], abs=1.5)  # its left edge is still seen
    assert far.score < alone.score


def test_person_behind_a_wall_is_not_detected_with_depth():
    scene = SyntheticScene((person(1, 5.0, 0.0),), (Wall((4.0, -2.0), (4.0, 2.0), 2.5),))
    assert detect(scene) == []


def test_box_is_cut_at_the_image_edge_and_people_behind_are_ignored():
    # 90 deg FOV: a person at 45 deg is half in the image
    scene = SyntheticScene((person(1, 3.0, 2.6), person(2, -3.0, 0.0)))
    (d,) = detect(scene)
    assert d.box[0] == 0.0 and d.box[2] > 0.0


def test_facing_is_in_the_camera_ground_plane():
    opts = SimDetectorOptions(**{**EXACT.__dict__, "facing_std": 0.0})
    robot = Pose2D(0.0, 0.0, 0.5)  # the camera looks along yaw 0.5 in the map
    xy = robot.transform_points(np.array([[4.0, 0.0]]))[0]
    scene = SyntheticScene((person(1, *xy, heading=0.5 + 0.3),))
    (d,) = detect(scene, options=opts, robot=robot)
    assert d.facing == pytest.approx(0.3)  # turned 0.3 rad to the camera's left
    assert d.facing_std == 0.0


def test_noise_misses_and_false_positives_are_seeded():
    scene = SyntheticScene(tuple(person(i, 4.0 + i, -2.0 + 1.0 * i) for i in range(4)))
    frame = scene.frame(ROBOT)
    noisy = SimDetectorOptions(miss_rate=0.2, false_positive_rate=1.0, box_noise_px=3.0)
    a, b = (SimDetector(noisy, seed=7).detect(frame) for _ in range(2))
    assert [d.box.tolist() for d in a] == [d.box.tolist() for d in b]
    det = SimDetector(noisy, seed=7)
    counts = [len(det.detect(frame)) for _ in range(200)]
    exact = len(SimDetector(EXACT).detect(frame))
    # mean = true positives (1 - miss) + false positives
    assert abs(np.mean(counts) - (exact * 0.8 + 1.0)) < 0.3
    for d in det.detect(frame):
        assert d.box[0] <= d.box[2] and d.box[1] <= d.box[3]
        assert d.box[0] >= 0 and d.box[2] <= 320 and 0 < d.score < 1


def test_needs_truth_on_camera_frames_and_nothing_without_image():
    frame = SyntheticScene((person(1, 4.0, 0.0),)).frame(ROBOT)
    with pytest.raises(ConfigError):
        SimDetector().detect(dataclasses.replace(frame, truth=None))
    assert SimDetector().detect(dataclasses.replace(frame, image=None, camera=None)) == []


def test_registry_builds_with_options():
    det = DETECTORS.build({"plugin": "sim", "miss_rate": 0.5, "seed": 3})
    assert isinstance(det, SimDetector) and det.options.miss_rate == 0.5
    with pytest.raises(ConfigError):
        DETECTORS.build({"plugin": "sim", "bogus": 1})
    assert math.isfinite(det.options.facing_std)
