from __future__ import annotations

import math

import numpy as np
import pytest

from navcore.perception.camera import (
    PinholeCamera,
    camera_mount,
    invert_transform,
    project_world,
    transform_points,
)
from navcore.perception.registration import DepthRegistrar, RegistrationOptions
from navcore.perception.synthetic import SyntheticScene, Wall, lidar_mount, person
from navcore.types import Pose2D

CAM = PinholeCamera.from_fov(320, 240, 90.0)
T_RL = lidar_mount(0.5)


def body_box(p, robot: Pose2D, camera=CAM) -> np.ndarray:
    """The projected bounding box of a person's body cylinder (no noise)."""
    ang = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    ring = np.c_[p.position[0] + p.radius * np.cos(ang), p.position[1] + p.radius * np.sin(ang)]
    pts = np.r_[
        np.c_[ring, np.full(24, p.elevation)], np.c_[ring, np.full(24, p.elevation + p.height)]
    ]
    uv, _, _ = project_world(camera, robot.matrix4(), pts)
    return np.array([uv[:, 0].min(), uv[:, 1].min(), uv[:, 0].max(), uv[:, 1].max()])


def test_box_over_a_person_in_front_of_a_wall_gives_the_persons_depth():
    robot = Pose2D(0.0, 0.0, 0.0)
    p = person(1, 3.0, 0.0)
    wall = Wall((3.6, -4.0), (3.6, 4.0))
    scene = SyntheticScene((p,), (wall,))
    pts = scene.lidar(robot, T_RL)
    box = body_box(p, robot)
    # a generous box (a detector's box is rarely tight): the wall shows on both sides
    box = box + np.array([-15.0, -5.0, 15.0, 5.0])
    reg = DepthRegistrar().register(pts, T_RL, CAM, box[None], robot.matrix4())
    assert reg.ok[0]
    assert np.hypot(*(reg.p_map[0, :2] - p.position)) < 0.06
    assert reg.num_dominant[0] < reg.num_points[0]  # the wall was in the box, and lost
    # the same box without the person: the wall (3.6 m) would be the answer
    reg_wall = DepthRegistrar().register(
        SyntheticScene((), (wall,)).lidar(robot, T_RL), T_RL, CAM, box[None], robot.matrix4()
    )
    assert reg_wall.ok[0] and reg_wall.p_map[0, 0] > 3.55


def test_no_points_in_a_box_means_no_position():
    robot = Pose2D(0.0, 0.0, 0.0)
    pts = SyntheticScene((person(1, 3.0, 0.0),)).lidar(robot, T_RL)
    # a box up in the sky (nothing there) and one over the person
    boxes = np.array([[10.0, 0.0, 40.0, 20.0], body_box(person(1, 3.0, 0.0), robot)])
    reg = DepthRegistrar().register(pts, T_RL, CAM, boxes, robot.matrix4())
    assert reg.ok.tolist() == [False, True]
    assert np.isnan(reg.p_map[0]).all() and np.isnan(reg.depth[0])
    assert reg.num_points[0] == 0
    empty = DepthRegistrar().register(np.zeros((0, 3)), T_RL, CAM, boxes, robot.matrix4())
    assert not empty.ok.any()


def test_fewer_than_three_points_means_no_position():
    robot = Pose2D(0.0, 0.0, 0.0)
    p_robot = np.array([[3.0, 0.0, 1.0], [3.0, 0.05, 1.1]])
    p_lidar = transform_points(invert_transform(T_RL), p_robot)
    box = body_box(person(1, 3.0, 0.0), robot)
    reg = DepthRegistrar().register(p_lidar, T_RL, CAM, box[None], robot.matrix4())
    assert reg.num_points[0] == 2 and not reg.ok[0]
    three = np.r_[p_lidar, p_lidar[:1] + np.array([0.0, 0.02, 0.0])]
    assert DepthRegistrar().register(three, T_RL, CAM, box[None], robot.matrix4()).ok[0]


def test_position_goes_to_the_map_frame_with_odometry_and_keeps_height():
    robot = Pose2D(2.0, -1.0, 0.7)
    on_ladder = person(1, 0.0, 0.0, elevation=0.8)
    # put the person 4 m ahead of the robot
    xy = robot.transform_points(np.array([[4.0, 0.3]]))[0]
    on_ladder = person(1, *xy, elevation=0.8)
    floor = person(2, *robot.transform_points(np.array([[4.0, -1.2]]))[0])
    scene = SyntheticScene((on_ladder, floor))
    T_rl = lidar_mount(1.0)  # a higher LiDAR sees the raised body
    pts = scene.lidar(robot, T_rl, rings=32, vfov_deg=(-25.0, 25.0))
    boxes = np.array([body_box(on_ladder, robot), body_box(floor, robot)])
    reg = DepthRegistrar().register(pts, T_rl, CAM, boxes, robot.matrix4())
    assert reg.ok.all()
    assert np.hypot(*(reg.p_map[0, :2] - on_ladder.position)) < 0.08
    assert np.hypot(*(reg.p_map[1, :2] - floor.position)) < 0.08
    assert reg.p_map[0, 2] > reg.p_map[1, 2] + 0.5  # the ladder person is higher


def test_floor_returns_are_not_a_person():
    robot = Pose2D(0.0, 0.0, 0.0)
    pts = SyntheticScene(()).lidar(robot, T_RL)  # only the floor
    box = np.array([[100.0, 120.0, 220.0, 240.0]])  # the lower image half
    reg = DepthRegistrar().register(pts, T_RL, CAM, box, robot.matrix4())
    assert not reg.ok[0]
    loose = DepthRegistrar(RegistrationOptions(min_height=-1.0))
    assert loose.register(pts, T_RL, CAM, box, robot.matrix4()).ok[0]


def test_surface_offset_default_and_validation():
    o = RegistrationOptions(box_shrink_x=1.0 - 1e-12)
    assert math.isclose(o.offset, math.pi / 4 * 0.2, rel_tol=1e-4)
    assert RegistrationOptions(surface_offset=0.0).offset == 0.0
    with pytest.raises(ValueError):
        RegistrationOptions(box_shrink_x=0.0)


def test_far_box_overlapping_a_nearer_person_never_gets_the_nearer_body():
    robot = Pose2D(0.0, 0.0, 0.0)
    near, far = person(1, 3.0, 0.0), person(2, 6.0, 0.35)  # far one half hidden
    scene = SyntheticScene((near, far))
    pts = scene.lidar(robot, T_RL, noise_std=0.0)
    # the far box is over the whole far body, most of it hidden behind the near one
    b_near, b_far = body_box(near, robot), body_box(far, robot)
    reg = DepthRegistrar().register(pts, T_RL, CAM, np.array([b_far, b_near]), robot.matrix4())
    assert reg.ok[1] and np.hypot(*(reg.p_map[1, :2] - near.position)) < 0.08
    assert reg.ok[0] and np.hypot(*(reg.p_map[0, :2] - far.position)) < 0.15
    # the same far box alone (no near box to claim the returns) takes the near body
    alone = DepthRegistrar().register(pts, T_RL, CAM, b_far[None], robot.matrix4())
    assert np.hypot(*(alone.p_map[0, :2] - near.position)) < 0.3


def test_two_boxes_on_one_body_give_one_position():
    robot = Pose2D(0.0, 0.0, 0.0)
    p = person(1, 4.0, 0.0)
    pts = SyntheticScene((p,)).lidar(robot, T_RL)
    b = body_box(p, robot)
    reg = DepthRegistrar().register(
        pts, T_RL, CAM, np.array([b, b + np.array([1.0, 0.0, 1.0, 0.0])]), robot.matrix4()
    )
    assert reg.ok.sum() == 1


def test_track_prior_picks_the_persons_cluster_over_a_bigger_one():
    robot = Pose2D(0.0, 0.0, 0.0)
    p = person(1, 3.0, 0.0)
    wall = Wall((3.6, -4.0), (3.6, 4.0))
    pts = SyntheticScene((p,), (wall,)).lidar(robot, T_RL)
    box = body_box(p, robot) + np.array([-40.0, 0.0, 40.0, 0.0])  # mostly wall
    plain = DepthRegistrar().register(pts, T_RL, CAM, box[None], robot.matrix4())
    assert plain.p_map[0, 0] > 3.5  # the wall wins the vote
    prior = np.array([2.8 - 0.3])  # the track's predicted surface depth (camera 0.3 m ahead)
    reg = DepthRegistrar().register(pts, T_RL, CAM, box[None], robot.matrix4(), prior_depth=prior)
    assert abs(reg.p_map[0, 0] - 3.0) < 0.1


def test_box_cut_at_the_image_edge_is_extended_past_it():
    robot = Pose2D(0.0, 0.0, 0.0)
    # 90 deg camera 0.3 m ahead: a person 2.7 m ahead and 2.8 m left is half outside
    p = person(1, 3.0, 2.75)
    pts = SyntheticScene((p,)).lidar(robot, T_RL, noise_std=0.0)
    cut = body_box(p, robot)
    cut[0] = max(cut[0], 0.0)
    assert body_box(p, robot)[0] < 0 < cut[2]
    ext = DepthRegistrar().register(pts, T_RL, CAM, cut[None], robot.matrix4())
    plain = DepthRegistrar(RegistrationOptions(edge_margin=-1.0)).register(
        pts, T_RL, CAM, cut[None], robot.matrix4()
    )
    err_ext = np.hypot(*(ext.p_map[0, :2] - p.position))
    err_plain = np.hypot(*(plain.p_map[0, :2] - p.position))
    assert err_ext < 0.08 and err_ext < err_plain


def test_a_tilted_lidar_gives_the_same_positions_as_a_level_one():
    """The general (non-level) transform path agrees with the level fast path."""
    robot = Pose2D(1.0, 0.5, 0.3)
    people = (person(1, 4.0, 0.8), person(2, 6.0, -0.7, elevation=0.5))
    wall = Wall((9.0, -5.0), (9.0, 5.0))
    people = tuple(
        person(p.id, *robot.transform_points(np.array([p.position]))[0], elevation=p.elevation)
        for p in people
    )
    pts = SyntheticScene(people, (wall,)).lidar(robot, T_RL)  # in the level LiDAR's frame
    boxes = np.array([body_box(p, robot) for p in people])
    level = DepthRegistrar().register(pts, T_RL, CAM, boxes, robot.matrix4())
    a = math.radians(4.0)
    tilt = np.eye(4)
    tilt[:3, :3] = [
        [math.cos(a), 0.0, math.sin(a)],
        [0.0, 1.0, 0.0],
        [-math.sin(a), 0.0, math.cos(a)],
    ]
    T_tilted = T_RL @ tilt
    pts_tilted = transform_points(invert_transform(T_tilted) @ T_RL, pts)  # same returns
    tilted = DepthRegistrar().register(pts_tilted, T_tilted, CAM, boxes, robot.matrix4())
    assert level.ok.all()
    np.testing.assert_array_equal(tilted.ok, level.ok)
    np.testing.assert_allclose(tilted.p_map, level.p_map, atol=1e-9)
    np.testing.assert_array_equal(tilted.num_points, level.num_points)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("n", [300, 4000])
def test_points_in_boxes_equals_a_test_of_every_point(seed: int, n: int) -> None:
    # Both lookups (every pixel against every box for a few pixels; the column-sorted runs
    # of the bins some box reaches for many) find exactly the pixels a plain test of every
    # pixel against every box finds, box after box.
    from navcore.perception.registration import _points_in_boxes

    rng = np.random.default_rng(seed)
    width = 320
    uv = np.c_[rng.uniform(-2 * width, 3 * width, n), rng.uniform(-50, 300, n)]
    uv[:50, 0] = np.round(uv[:50, 0])  # pixels on box edges
    x0 = rng.uniform(-100, width, 6)
    y0 = rng.uniform(0, 200, 6)
    boxes = np.c_[x0, y0, x0 + rng.uniform(0, 120, 6), y0 + rng.uniform(0, 120, 6)]
    boxes[0, 0] = uv[0, 0]
    boxes[1] = np.nan  # holds nothing
    idx, counts = _points_in_boxes(uv, width, boxes)
    want = [
        np.flatnonzero(
            (uv[:, 0] >= b[0]) & (uv[:, 0] <= b[2]) & (uv[:, 1] >= b[1]) & (uv[:, 1] <= b[3])
        )
        for b in boxes
    ]
    assert counts.tolist() == [len(w) for w in want]
    got = np.split(idx, np.cumsum(counts)[:-1])
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(np.sort(g), w)


@pytest.mark.parametrize("seed", range(3))
def test_registration_equals_that_of_every_point_and_the_column_index(seed, monkeypatch):
    # The pinhole column pre-selection and the every-pair box test are shortcuts: without
    # them (every point transformed, the boxes looked up in the column index) the
    # registration is the same to the bit.
    import navcore.perception.registration as registration

    rng = np.random.default_rng(seed)
    robot = Pose2D(0.0, 0.0, 0.0)
    people = tuple(person(i, rng.uniform(2.0, 7.0), rng.uniform(-2.0, 2.0)) for i in range(4))
    scene = SyntheticScene(people, (Wall((8.0, -6.0), (8.0, 6.0)),))
    pts = scene.lidar(robot, T_RL)
    boxes = np.array([body_box(p, robot) for p in people]) + rng.normal(0.0, 3.0, (4, 4))
    prior = np.array([np.nan, 3.0, np.nan, 5.0])
    fast = DepthRegistrar().register(pts, T_RL, CAM, boxes, robot.matrix4(), prior)
    monkeypatch.setattr(registration, "_in_pinhole_columns", lambda p, *_: np.arange(len(p)))
    monkeypatch.setattr(registration, "_DENSE_TESTS", 0)
    plain = DepthRegistrar().register(pts, T_RL, CAM, boxes, robot.matrix4(), prior)
    assert fast.ok.any()
    for name in ("ok", "p_robot", "p_map", "num_points", "num_dominant", "depth"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(plain, name))


def test_points_at_the_depth_limits_are_registered_exactly_as_the_limits_say() -> None:
    # The depth pre-selection (one row of the transform, with a slack) keeps every point
    # the exact test on the transformed points keeps: a box on returns at exactly
    # max_depth registers; the same returns 1 mm further do not.
    opts = RegistrationOptions(max_depth=6.0, surface_offset=0.0)
    reg = DepthRegistrar(opts)
    cam = PinholeCamera(160, 120, 80.0, 80.0, 80.0, 60.0, camera_mount(height=1.0, forward=0.0))
    T_rl = np.eye(4)  # LiDAR at the floor below the camera, level
    ys, zs = np.meshgrid(np.linspace(-0.2, 0.2, 5), np.linspace(0.8, 1.4, 5))
    for depth, registered in ((6.0, True), (6.001, False)):
        pts = np.c_[np.full(ys.size, depth), ys.ravel(), zs.ravel()]
        uv, ok, z = project_world(cam, np.eye(4), pts)
        assert ok.all() and (z == depth).all()
        box = np.array([[uv[:, 0].min() - 5, uv[:, 1].min() - 5, uv[:, 0].max() + 5, 120.0]])
        out = reg.register(pts, T_rl, cam, box, np.eye(4))
        assert bool(out.ok[0]) == registered
