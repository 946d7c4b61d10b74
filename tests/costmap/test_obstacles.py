"""Obstacle grid from a point cloud: placement, height band, non-finite points, windows."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.costmap import GridSpec, obstacle_grid
from navcore.types import Pose2D


def sensor_pose() -> np.ndarray:
    """T_map_sensor of a LiDAR 0.5 m up on a robot at (1, 2) facing +y."""
    T = Pose2D(1.0, 2.0, np.pi / 2).matrix4()
    T[2, 3] = 0.5
    return T


def to_sensor(p_map: np.ndarray, T_map_sensor: np.ndarray) -> np.ndarray:
    p = np.c_[p_map, np.ones(len(p_map))] @ np.linalg.inv(T_map_sensor).T
    return p[:, :3].astype(np.float32)


def wall_points(x: float, y0: float, y1: float, z0: float = 0.0, z1: float = 2.0) -> np.ndarray:
    ys, zs = np.meshgrid(np.arange(y0, y1, 0.02), np.arange(z0, z1, 0.05))
    return np.c_[np.full(ys.size, x), ys.ravel(), zs.ravel()]


SPEC = GridSpec(origin=(-5.0, -5.0), resolution=0.1, shape=(100, 100))


def test_wall_becomes_occupied_cells_at_its_place() -> None:
    T = sensor_pose()
    pts = to_sensor(wall_points(3.05, -1.0, 1.0), T)
    occ = obstacle_grid(pts, T, SPEC)
    rows, cols = np.nonzero(occ)
    assert set(cols.tolist()) == {80}  # x = 3.05 lies in [3.0, 3.1)
    assert rows.min() == 40 and rows.max() == 59  # y in [-1.0, 1.0)
    assert occ.sum() == 20


def test_floor_and_points_above_the_band_are_not_obstacles() -> None:
    T = sensor_pose()
    rng = np.random.default_rng(0)
    floor = np.c_[rng.uniform(-4, 4, (5000, 2)), rng.normal(0.0, 0.02, 5000)]
    ceiling = np.c_[rng.uniform(-4, 4, (5000, 2)), rng.uniform(1.85, 3.0, 5000)]
    occ = obstacle_grid(to_sensor(np.vstack([floor, ceiling]), T), T, SPEC)
    assert not occ.any()
    # The band is inclusive at both ends: 0.1 m and 1.8 m are obstacles, 0.09 and 1.81 not.
    edge = np.array([[0.05, 0.05, 0.1], [1.05, 0.05, 1.8], [2.05, 0.05, 0.09], [3.05, 0.05, 1.81]])
    occ = obstacle_grid(edge.astype(np.float32), np.eye(4), SPEC)
    assert set(zip(*np.nonzero(occ), strict=True)) == {(50, 50), (50, 60)}


def test_band_is_measured_from_the_floor_height() -> None:
    p = np.array([[0.05, 0.05, 1.05]], dtype=np.float32)  # 0.05 m above a floor at 1.0 m
    assert not obstacle_grid(p, np.eye(4), SPEC, floor_z=1.0).any()
    assert obstacle_grid(p, np.eye(4), SPEC, floor_z=0.0).any()


def test_nan_and_inf_points_are_dropped() -> None:
    T = sensor_pose()
    pts = to_sensor(wall_points(3.05, -1.0, 1.0), T)
    bad = np.array(
        [
            [np.nan, 0, 0],
            [0, np.inf, 0],
            [0, 0, -np.inf],
            [np.inf, np.nan, 1.0],
            [1.0, 1.0, np.nan],
        ],
        dtype=np.float32,
    )
    mixed = np.vstack([bad, pts, bad])
    with np.errstate(all="raise"):  # no warnings from casting NaN to int either
        occ = obstacle_grid(mixed, T, SPEC)
    np.testing.assert_array_equal(occ, obstacle_grid(pts, T, SPEC))


def test_empty_cloud_gives_free_grid() -> None:
    occ = obstacle_grid(np.zeros((0, 3), dtype=np.float32), np.eye(4), SPEC)
    assert occ.shape == (100, 100) and not occ.any()


def test_points_outside_the_window_are_dropped() -> None:
    p = np.array([[-5.01, 0, 1], [4.99, 0, 1], [5.0, 0, 1], [0, 5.0, 1]], dtype=np.float32)
    occ = obstacle_grid(p, np.eye(4), SPEC)
    assert occ.sum() == 1 and occ[50, 99]


def test_rolling_window_is_centred_and_snapped() -> None:
    spec = GridSpec.rolling(np.array([0.3, -1.27]), 20.0, 0.1)
    assert spec.shape == (200, 200)
    assert spec.origin == pytest.approx((0.3 - 10.0, -1.3 - 10.0))
    # The robot's cell is the middle one.
    col = int((0.3 - spec.origin[0]) / 0.1 + 1e-9)
    row = int((-1.27 - spec.origin[1]) / 0.1)
    assert (row, col) == (100, 100)


def test_fixed_window_covers_the_bounds() -> None:
    spec = GridSpec.fixed((-2.0, 13.0, -4.0, 4.05), 0.1)
    assert spec.origin == (-2.0, -4.0)
    assert spec.shape == (81, 150)
    with pytest.raises(ValueError):
        GridSpec.fixed((1.0, 0.0, 0.0, 1.0), 0.1)


def test_bad_transform_is_refused() -> None:
    with pytest.raises(ValueError):
        obstacle_grid(np.zeros((3, 3), dtype=np.float32), np.eye(3), SPEC)


def reference_grid(
    points: np.ndarray, T_map_sensor: np.ndarray, spec: GridSpec, z_min: float, z_max: float
) -> np.ndarray:
    """The grid by its definition: finite points, all transformed, the band kept."""
    from navcore.costmap.obstacles import points_to_map

    p = points[np.isfinite(points).all(axis=1)]
    p_map = points_to_map(p, T_map_sensor)
    band = (p_map[:, 2] >= z_min) & (p_map[:, 2] <= z_max)
    occ = np.zeros(spec.shape[0] * spec.shape[1], dtype=bool)
    occ[spec.flat_indices(p_map[band, 0], p_map[band, 1])] = True
    return occ.reshape(spec.shape)


@pytest.mark.parametrize("tilt", [0.0, 0.05])
def test_grid_equals_transforming_every_finite_point(tilt: float) -> None:
    # Level sensors take the shortcut (height from z alone, only band points moved);
    # a tilted one the general path. Both must mark exactly the cells of the definition.
    rng = np.random.default_rng(3)
    T = sensor_pose()
    c, s = np.cos(tilt), np.sin(tilt)
    T[:3, :3] = T[:3, :3] @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    pts = rng.uniform([-6, -6, -0.7], [6, 6, 2.0], (20000, 3)).astype(np.float32)
    # points exactly on the band's edges and on cell boundaries, and non-finite rows
    pts[:200, 2] = np.float32(0.1 - 0.5)
    pts[200:400, 2] = np.float32(1.8 - 0.5)
    pts[400:600, :2] = np.round(pts[400:600, :2], 1)
    pts[600:610] = np.nan
    pts[610:620, 0] = np.inf
    pts[620:630, 1] = -np.inf
    pts[630:640, 2] = np.nan
    got = obstacle_grid(pts, T, SPEC, z_min=0.1, z_max=1.8)
    want = reference_grid(pts, T, SPEC, 0.1, 1.8)
    assert want.sum() > 1000
    assert np.array_equal(got, want)
