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


def _visible_one_by_one(detector, people, camera, T_camera_map):
    """visible_boxes without depth, projecting person by person (the definition)."""
    from navcore.perception.camera import transform_points
    from navcore.perception.detect_sim import _ANGLES, _geometric_visibility

    o, projected = detector.options, []
    for p in people:
        c = transform_points(
            T_camera_map, np.array([[*p.position, p.elevation + 0.55 * p.height]])
        )[0]
        if c[2] > o.max_range:
            continue
        ring = np.stack(
            [
                p.position[0] + p.radius * np.cos(_ANGLES),
                p.position[1] + p.radius * np.sin(_ANGLES),
            ],
            axis=1,
        )
        z0, z1 = p.elevation, p.elevation + p.height
        body = np.concatenate(
            [np.c_[ring, np.full(len(ring), z0)], np.c_[ring, np.full(len(ring), z1)]]
        )
        uv, front = camera.project_unclipped(transform_points(T_camera_map, body))
        if not front.all():
            continue
        full = np.array([uv[:, 0].min(), uv[:, 1].min(), uv[:, 0].max(), uv[:, 1].max()])
        cut = np.clip(full, 0.0, [camera.width, camera.height, camera.width, camera.height])
        area = (full[2] - full[0]) * (full[3] - full[1])
        cut_area = max(cut[2] - cut[0], 0.0) * max(cut[3] - cut[1], 0.0)
        if area <= 0 or cut_area / area < o.min_in_frame or full[3] - full[1] < o.min_box_height:
            continue
        projected.append((p, full, cut, float(c[2])))
    projected.sort(key=lambda item: item[3])
    out = []
    for i, (p, _full, cut, _z) in enumerate(projected):
        box, vis = _geometric_visibility(cut, [q[2] for q in projected[:i]])
        if vis >= o.min_visible and box[3] - box[1] >= o.min_box_height * 0.5:
            out.append((p, box, vis))
    return out


def test_visible_boxes_project_everyone_at_once_as_one_by_one():
    # People all around the robot (behind, beside, far, near, hiding each other): the
    # batched projection must give exactly the boxes of projecting them one by one.
    from navcore.perception.camera import invert_transform

    rng = np.random.default_rng(4)
    detector = SimDetector(EXACT)
    cam = SyntheticScene().frame(ROBOT).camera
    T_cam_map = invert_transform(ROBOT.matrix4() @ cam.T_robot_camera)
    xy = rng.uniform(-12.0, 12.0, (40, 2))
    people = tuple(
        dataclasses.replace(person(i, float(x), float(y)), radius=float(rng.uniform(0.15, 0.3)))
        for i, (x, y) in enumerate(xy)
    )
    got = detector.visible_boxes(people, cam, T_cam_map, None)
    want = _visible_one_by_one(detector, people, cam, T_cam_map)
    assert 3 <= len(want) < len(people)
    assert [p.id for p, _, _ in got] == [p.id for p, _, _ in want]
    for (_, box, vis), (_, box_w, vis_w) in zip(got, want, strict=True):
        np.testing.assert_array_equal(box, box_w)
        assert vis == vis_w
    assert detector.visible_boxes((), cam, T_cam_map, None) == []
