from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from navcore.perception.camera import (
    FisheyeCamera,
    PinholeCamera,
    T_camera_lidar,
    backproject_depth,
    camera_mount,
    invert_transform,
    optical_axis_yaw,
    project_lidar,
    project_world,
    transform_points,
)
from navcore.perception.synthetic import lidar_mount
from navcore.types import Pose2D

FISHEYE = FisheyeCamera(D=(-0.02, 0.004, -0.001, 0.0002), fx=210.0, fy=205.0, cx=318.0, cy=242.0)
PINHOLE = PinholeCamera(fx=300.0, fy=310.0, cx=322.0, cy=236.0)

pixel = st.tuples(st.floats(0.5, 639.5), st.floats(0.5, 479.5))


@given(pixel, st.floats(0.2, 40.0))
def test_pinhole_round_trip(uv, depth):
    ray = PINHOLE.backproject(np.array([uv]))
    p = backproject_depth(PINHOLE, np.array([uv]), np.array([depth]))
    assert np.allclose(np.linalg.norm(ray, axis=1), 1.0)
    assert math.isclose(p[0, 2], depth, rel_tol=1e-9)
    back, ok = PINHOLE.project(p)
    assert ok[0]
    assert np.allclose(back[0], uv, atol=1e-6)


@given(pixel, st.floats(0.2, 40.0))
def test_fisheye_round_trip(uv, dist):
    ray = FISHEYE.backproject(np.array([uv]))
    z = ray[0, 2] * dist
    if abs(z - FISHEYE.min_depth) < 1e-6:
        return  # on the near plane: either answer is right
    if z < FISHEYE.min_depth:  # the pixel looks back beyond 90 deg: never projected
        _, ok = FISHEYE.project(ray * dist)
        assert not ok[0]
        return
    back, ok = FISHEYE.project(ray * dist)
    assert ok[0]
    assert np.allclose(back[0], uv, atol=1e-5)


@settings(max_examples=50)
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi), st.floats(-0.3, 0.3))
def test_world_projection_round_trip_through_robot_pose(x, y, theta, pitch):
    cam = PinholeCamera(T_robot_camera=camera_mount(height=1.1, forward=0.2, pitch=pitch))
    T_map_robot = Pose2D(x, y, theta).matrix4()
    uv = np.array([[100.0, 80.0], [320.0, 240.0], [600.0, 400.0]])
    p_cam = backproject_depth(cam, uv, np.array([2.0, 5.0, 9.0]))
    p_map = transform_points(T_map_robot @ cam.T_robot_camera, p_cam)
    back, ok, z = project_world(cam, T_map_robot, p_map)
    assert ok.all()
    assert np.allclose(back, uv, atol=1e-6)
    assert np.allclose(z, [2.0, 5.0, 9.0])


@pytest.mark.parametrize("camera", [PINHOLE, FISHEYE], ids=["pinhole", "fisheye"])
def test_points_behind_the_camera_are_never_projected(camera):
    p = np.array([[0.0, 0.0, -1.0], [0.5, 0.2, -0.01], [0.1, 0.0, 0.0], [3.0, 0.0, 0.01]])
    uv, ok = camera.project(p)
    assert not ok.any()
    assert np.isnan(uv).all()
    uv, front = camera.project_unclipped(p)
    assert not front.any()
    assert np.isnan(uv).all()


def test_pinhole_unclipped_keeps_pixels_outside_the_image():
    _, ok = PINHOLE.project(np.array([[10.0, 0.0, 1.0]]))
    assert not ok[0]
    uv2, front = PINHOLE.project_unclipped(np.array([[10.0, 0.0, 1.0]]))
    assert front[0] and uv2[0, 0] > PINHOLE.width


def test_pinhole_agrees_with_cv2_project_points():
    rng = np.random.default_rng(3)
    p = np.c_[rng.uniform(-3, 3, 200), rng.uniform(-2, 2, 200), rng.uniform(0.5, 20, 200)]
    ours, _ = PINHOLE.project_unclipped(p)
    ref, _ = cv2.projectPoints(p.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), PINHOLE.K, None)
    assert np.allclose(ours, ref.reshape(-1, 2), atol=1e-6)


def test_fisheye_agrees_with_cv2_fisheye_project_points():
    rng = np.random.default_rng(4)
    # Directions up to 80 deg off the axis: where the fisheye model is used.
    theta = rng.uniform(0, math.radians(80), 300)
    phi = rng.uniform(-math.pi, math.pi, 300)
    r = rng.uniform(0.3, 15, 300)
    p = np.c_[np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)] * r[:, None]
    ours, front = FISHEYE.project_unclipped(p)
    assert front.all()
    ref, _ = cv2.fisheye.projectPoints(
        p.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), FISHEYE.K, np.array(FISHEYE.D)
    )
    assert np.allclose(ours, ref.reshape(-1, 2), atol=1e-6)


def test_fisheye_backproject_agrees_with_cv2_undistort():
    # Pixels within about 80 deg of the axis (the corners of this lens look backwards).
    uv = np.array([[60.0, 150.0], [318.0, 242.0], [560.0, 400.0], [200.0, 300.0]])
    rays = FISHEYE.backproject(uv)
    und = cv2.fisheye.undistortPoints(uv.reshape(-1, 1, 2), FISHEYE.K, np.array(FISHEYE.D))
    ref = np.c_[und.reshape(-1, 2), np.ones(len(uv))]
    ref /= np.linalg.norm(ref, axis=1, keepdims=True)
    assert np.allclose(rays, ref, atol=1e-6)


def test_lidar_to_camera_goes_through_the_robot_frame():
    cam = PinholeCamera(T_robot_camera=camera_mount(height=1.0, forward=0.3))
    T_rl = lidar_mount(height=0.5, forward=-0.1)
    # A point 4 m ahead of the robot at camera height: the image centre, depth 3.7 m.
    p_robot = np.array([[4.0, 0.0, 1.0]])
    p_lidar = transform_points(invert_transform(T_rl), p_robot)
    uv, ok, p_cam = project_lidar(cam, T_rl, p_lidar)
    assert ok[0]
    assert np.allclose(uv[0], [cam.cx, cam.cy])
    assert np.isclose(p_cam[0, 2], 3.7)
    assert np.allclose(T_camera_lidar(cam, T_rl) @ [*p_lidar[0], 1.0], [*p_cam[0], 1.0])
    # A point behind the robot is dropped.
    _, ok, _ = project_lidar(cam, T_rl, np.array([[-3.0, 0.0, 0.5]]))
    assert not ok[0]


def test_camera_mount_axes_and_pitch():
    T = camera_mount(height=1.2, forward=0.3, pitch=0.2)
    forward = T[:3, :3] @ [0, 0, 1]  # optical axis in the robot frame
    assert forward[0] > 0 and forward[2] < 0  # looks ahead and down
    assert np.allclose(T[:3, :3] @ [1, 0, 0], [0, -1, 0])  # image x is the robot's right
    assert math.isclose(
        optical_axis_yaw(PinholeCamera(T_robot_camera=T), Pose2D(0, 0, 1.0).matrix4()), 1.0
    )


@pytest.mark.parametrize("n", [0, 1, 5, 20000])
def test_transform_points_equals_the_plain_matrix_product(n: int) -> None:
    # The fast path (contiguous R^T, column-wise offset) must give p @ R.T + t. Exactly on
    # most machines; some BLAS kernels round the last bit differently for a contiguous and
    # a transposed R (seen on an AMD EPYC), hence the tolerance of a few ulps.
    rng = np.random.default_rng(n)
    T = Pose2D(1.5, -2.0, 0.7).matrix4() @ camera_mount()
    p = rng.normal(0.0, 5.0, (n, 3))

    def same(got: np.ndarray, want: np.ndarray) -> None:
        assert got.shape == want.shape and got.dtype == np.float64
        np.testing.assert_allclose(got, want, rtol=1e-15, atol=1e-13)

    same(transform_points(T, p), p @ T[:3, :3].T + T[:3, 3])
    p32 = p.astype(np.float32)
    same(transform_points(T, p32), p32.astype(np.float64) @ T[:3, :3].T + T[:3, 3])
    one = rng.normal(size=3)
    same(transform_points(T, one), one @ T[:3, :3].T + T[:3, 3])


@pytest.mark.parametrize("n", [0, 1, 3, 16])
def test_few_points_project_and_transform_like_many(n: int) -> None:
    # A few points go through Python floats (projection) and one broadcast add (transform);
    # the values are those of the array paths taken for many points.
    from navcore.perception.camera import transform_points

    rng = np.random.default_rng(n)
    cam = PinholeCamera()
    T = Pose2D(1.5, -2.0, 0.7).matrix4() @ camera_mount()
    p = rng.normal(0.0, 3.0, (n, 3))
    filler = np.tile([[0.5, -0.5, 4.0]], (40, 1))
    many = np.concatenate([p, filler])
    uv, ok = cam.project_unclipped(p)
    uv_many, ok_many = cam.project_unclipped(many)
    np.testing.assert_array_equal(uv, uv_many[:n])
    np.testing.assert_array_equal(ok, ok_many[:n])
    np.testing.assert_array_equal(transform_points(T, p), transform_points(T, many)[:n])
