"""The LiDAR: ranges against known geometry, and the shared-azimuth cast equals the plain one."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from navcore.types import VelocityCommand
from navcore.world import Simulator, parse_scenario
from navcore.world.lidar import Columns, Lidar, LidarOptions, reference_ranges
from tests.world.conftest import corridor

LIDAR = Lidar(LidarOptions())


def test_scan_geometry_defaults() -> None:
    assert LIDAR.n_az == 1800 and len(LIDAR.elevation) == 16
    assert math.degrees(LIDAR.elevation[0]) == pytest.approx(-15)
    assert math.degrees(LIDAR.elevation[-1]) == pytest.approx(15)


def test_wall_at_a_known_range() -> None:
    cols = Columns(segments=np.array([[[5.0, -10.0], [5.0, 10.0]]]), segment_z=np.array([[0, 3.0]]))
    t = LIDAR.ranges(cols)
    # Straight ahead every beam that reaches the wall before the floor meets it at 5 m.
    reach = LIDAR.floor_t > 5.0
    assert t[reach, 0] == pytest.approx(5.0)
    # At azimuth 30 deg the wall is 5 / cos 30 away (horizontally).
    k = round(30 / 0.2)
    far = LIDAR.floor_t > 5.0 / math.cos(math.radians(30))
    assert t[far, k] == pytest.approx(5.0 / math.cos(math.radians(30)))
    # Low beams hit the floor first, at height / tan(-elevation).
    low = ~reach
    assert t[low, 0] == pytest.approx(0.7 / np.tan(-LIDAR.elevation[low]))
    # Behind the sensor there is only the floor.
    assert t[:, 900] == pytest.approx(LIDAR.floor_t)


def test_person_cylinder_and_a_person_up_high() -> None:
    cols = Columns(
        cyl_center=np.array([[4.0, 0.0], [0.0, 3.0]]),
        cyl_radius=np.array([0.2, 0.2]),
        cyl_z=np.array([[0.0, 1.7], [1.0, 2.7]]),
    )
    t = LIDAR.ranges(cols)
    z_at = 0.7 + 3.8 * np.tan(LIDAR.elevation)
    body = (z_at >= 0) & (z_at <= 1.7)
    assert t[body, 0] == pytest.approx(3.8)  # the near surface of the body
    # The elevated person (feet at 1 m) is missed by beams passing below 1 m at 2.8 m.
    k = round(90 / 0.2)
    z_up = 0.7 + 2.8 * np.tan(LIDAR.elevation)
    above = (z_up >= 1.0) & (z_up <= 2.7)
    assert t[above, k] == pytest.approx(2.8)
    assert np.all(t[~above, k] != pytest.approx(2.8))


def test_box_top_is_hit_from_above() -> None:
    # A 0.3 m high box 1.5 m ahead: the lowest beams that pass over its near edge come down
    # onto its top face, at the distance where they cross z = 0.3.
    cols = Columns(box_center=np.array([[2.0, 0.0]]), box_half=np.array([[0.5, 0.5]]),
                   box_yaw=np.zeros(1), box_z=np.array([[0.0, 0.3]]))  # fmt: skip
    t = LIDAR.ranges(cols)
    e = LIDAR.elevation
    z_top = (0.3 - 0.7) / np.tan(e)
    top = (e < 0) & (z_top >= 1.5) & (z_top <= 2.5)
    assert top.any()
    assert t[top, 0] == pytest.approx(z_top[top])


def _random_columns(seed: int) -> Columns:
    rng = np.random.default_rng(seed)
    segs = rng.uniform(-12, 12, size=(6, 2, 2))
    return Columns(
        segments=segs,
        segment_z=np.sort(rng.uniform(0, 3, size=(6, 2)), axis=1),
        box_center=rng.uniform(-8, 8, size=(4, 2)),
        box_half=rng.uniform(0.1, 1.0, size=(4, 2)),
        box_yaw=rng.uniform(-3, 3, size=4),
        box_z=np.sort(rng.uniform(0, 2.5, size=(4, 2)), axis=1),
        cyl_center=rng.uniform(-10, 10, size=(8, 2)),
        cyl_radius=np.full(8, 0.2),
        cyl_z=np.sort(rng.uniform(0, 3, size=(8, 2)), axis=1),
    )


@given(seed=st.integers(0, 10_000))
@settings(max_examples=15, deadline=None)
def test_shared_azimuth_cast_equals_the_plain_cast(seed: int) -> None:
    cols = _random_columns(seed)
    fast, ref = LIDAR.ranges(cols), reference_ranges(LIDAR, cols)
    both = np.isfinite(fast) & np.isfinite(ref)
    # Rays that graze a primitive's edge may differ; that is at most a handful.
    assert np.count_nonzero(np.isfinite(fast) != np.isfinite(ref)) <= 4
    assert np.abs(fast[both] - ref[both]).max() < 1e-6 or (
        np.count_nonzero(np.abs(fast[both] - ref[both]) > 1e-6) <= 4
    )


def test_points_are_in_the_lidar_frame_with_noise_from_the_seed() -> None:
    cols = Columns(segments=np.array([[[5.0, -10.0], [5.0, 10.0]]]), segment_z=np.array([[0, 3.0]]))
    t = LIDAR.ranges(cols)
    exact = LIDAR.points(t, None)
    a = LIDAR.points(t, np.random.default_rng(0))
    b = LIDAR.points(t, np.random.default_rng(0))
    assert exact.dtype == np.float32 and exact.shape[1] == 3
    assert np.array_equal(a, b)
    err = np.linalg.norm(a, axis=1) - np.linalg.norm(exact, axis=1)
    assert 0.005 < err.std() < 0.02  # range noise 0.01 m
    wall = np.abs(exact[:, 0] - 5.0) < 1e-3
    assert wall.sum() > 1000


def test_simulator_scan_sees_the_robot_relative_wall() -> None:
    doc = corridor(walls=[*corridor()["walls"], {"from": [3.0, -2.0], "to": [3.0, 2.0]}])
    sim = Simulator(parse_scenario(doc), {"camera_rate": 0.0}, seed=0)
    for _ in range(20):
        sim.step(VelocityCommand(0.0, 1.0))  # turn left about 1.8 rad
    pts = sim.scan(noise=False).astype(np.float64)
    T = sim.lidar.T_robot_lidar
    p_map = sim.robot_pose.transform_points(pts[:, :2] + T[:2, 3])
    hits = (pts[:, 2] + 0.7 > 0.1) & (np.abs(p_map[:, 1]) < 1.9) & (p_map[:, 0] < 3.5)
    hits &= p_map[:, 0] > 2.5
    assert hits.sum() > 100
    assert p_map[hits, 0] == pytest.approx(3.0, abs=1e-6)


def test_points_without_noise_are_the_rays_in_range_in_beam_order() -> None:
    cols = _random_columns(3)
    t = LIDAR.ranges(cols)
    pts = LIDAR.points(t, None)
    # Direct: every (beam, azimuth) ray in range, beam by beam, at its range along its
    # direction.
    e, a = LIDAR.elevation[:, None], LIDAR.azimuth[None, :]
    r = t / np.cos(e)
    dirs = np.stack(
        np.broadcast_arrays(np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)), -1
    )
    keep = (r <= LIDAR.options.max_range) & (r >= LIDAR.options.min_range)
    expected = r[keep][:, None] * dirs[keep]
    assert len(pts) == keep.sum() > 1000
    np.testing.assert_allclose(pts, expected, rtol=1e-5, atol=1e-5)


def test_range_noise_differs_per_ray_and_per_scan() -> None:
    cols = Columns(segments=np.array([[[5.0, -10.0], [5.0, 10.0]]]), segment_z=np.array([[0, 3.0]]))
    t = LIDAR.ranges(cols)
    exact = np.linalg.norm(LIDAR.points(t, None), axis=1)
    rng = np.random.default_rng(1)
    a = np.linalg.norm(LIDAR.points(t, rng), axis=1) - exact
    b = np.linalg.norm(LIDAR.points(t, rng), axis=1) - exact
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.05  # the next scan has other noise
    assert abs(np.corrcoef(a[:-1], a[1:])[0, 1]) < 0.05  # neighbouring rays too
    assert abs(a.mean()) < 0.002 and np.abs(a).max() < 0.07


def test_cast_inside_a_closed_room_with_people_equals_the_plain_cast() -> None:
    # Every azimuth meets a wall: the nearest-hit reduction covers all of them at once.
    room = np.array([[[-6.0, -4.0], [7.0, -4.0]], [[7.0, -4.0], [7.0, 5.0]],
                     [[7.0, 5.0], [-6.0, 5.0]], [[-6.0, 5.0], [-6.0, -4.0]]])  # fmt: skip
    rng = np.random.default_rng(2)
    cols = Columns(
        segments=room,
        segment_z=np.array([[0.0, 3.0], [0.0, 0.9], [0.0, 3.0], [0.2, 2.0]]),
        box_center=np.array([[2.0, 1.0]]), box_half=np.array([[0.4, 0.3]]),
        box_yaw=np.array([0.3]), box_z=np.array([[0.0, 1.2]]),
        cyl_center=rng.uniform(-3, 3, size=(10, 2)), cyl_radius=np.full(10, 0.2),
        cyl_z=np.sort(rng.uniform(0, 2, size=(10, 2)), axis=1),
    )  # fmt: skip
    fast, ref = LIDAR.ranges(cols), reference_ranges(LIDAR, cols)
    assert np.isfinite(fast).mean() > 0.5
    assert np.count_nonzero(np.isfinite(fast) != np.isfinite(ref)) <= 4
    both = np.isfinite(fast) & np.isfinite(ref)
    assert np.count_nonzero(np.abs(fast[both] - ref[both]) > 1e-6) <= 4


def test_a_table_top_overhead_is_hit_from_below() -> None:
    # The sensor (0.7 m up) under a square table top and under a round one (0.9 to 1.0 m):
    # the rising beams hit their undersides, whatever the azimuth.
    square = Columns(
        box_center=np.array([[0.2, 0.1]]), box_half=np.array([[1.2, 1.0]]),
        box_yaw=np.array([0.4]), box_z=np.array([[0.9, 1.0]]),
    )  # fmt: skip
    round_ = Columns(cyl_center=np.array([[0.05, 0.0]]), cyl_radius=np.array([1.2]),
                     cyl_z=np.array([[0.9, 1.0]]))  # fmt: skip
    for cols in (square, round_):
        fast, ref = LIDAR.ranges(cols), reference_ranges(LIDAR, cols)
        assert np.isfinite(fast[-1]).all()  # the top beam reaches 0.9 m within 0.75 m
        assert (np.isfinite(fast) == np.isfinite(ref)).all()
        hit = np.isfinite(ref)
        assert np.abs(fast[hit] - ref[hit]).max() < 1e-9
