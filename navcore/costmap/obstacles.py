"""Obstacle layer: a point cloud projected onto the ground plane.

As in the paper (and Navigation2's obstacle layer without ray clearing), every point is
moved into the map frame, and a cell is occupied when at least one point lies inside a
height band above the floor: the floor itself (below ``z_min``) and overhangs above
``z_max`` (ceilings, signs) are not obstacles, a person's legs, torso and head are.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from navcore.costmap.grid import GridSpec
from navcore.types import FloatArray

BoolArray = npt.NDArray[np.bool_]


def points_to_map(points: FloatArray, T_map_sensor: FloatArray) -> FloatArray:
    """(N, 3) sensor-frame points -> (N, 3) float32 map-frame points [m].

    NaN/inf rows stay non-finite (the matrix product propagates them); callers drop them.
    """
    p = np.asarray(points)
    T = np.asarray(T_map_sensor, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must be (N, 3), got {p.shape}")
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"T_map_sensor must be a finite (4, 4) transform, got shape {T.shape}")
    R = T[:3, :3].astype(np.float32)
    t = T[:3, 3].astype(np.float32)
    return p.astype(np.float32, copy=False) @ R.T + t


def obstacle_grid(
    points: FloatArray,
    T_map_sensor: FloatArray,
    spec: GridSpec,
    *,
    z_min: float = 0.1,
    z_max: float = 1.8,
    floor_z: float = 0.0,
    max_range: float | None = None,
) -> BoolArray:
    """Occupancy of each cell: (H, W) bool, True where a point lies in the height band.

    Args:
        points: (N, 3) points in the sensor frame [m]; non-finite rows are ignored.
        T_map_sensor: (4, 4) sensor -> map transform.
        spec: the grid to fill.
        z_min, z_max: height band above the floor, inclusive [m].
        floor_z: height of the floor in the map frame [m].
        max_range: if given, points farther than this from the sensor, measured in its
            horizontal plane, may be left out [m] (a level sensor drops them before they
            are transformed; the cells of the points within it are exactly those of the
            whole cloud).
    """
    if not z_max > z_min:
        raise ValueError(f"height band needs z_max > z_min, got [{z_min}, {z_max}]")
    h, w = spec.shape
    occupied = np.zeros(h * w, dtype=np.bool_)
    if len(points) == 0:
        return occupied.reshape(h, w)
    p = np.asarray(points)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must be (N, 3), got {p.shape}")
    T = np.asarray(T_map_sensor, dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"T_map_sensor must be a finite (4, 4) transform, got shape {T.shape}")
    # Non-finite rows need no filtering: they stay non-finite through the transform, fail
    # the height band (NaN compares False) or the grid bounds (inf), and are dropped there.
    R = T[:3, :3].astype(np.float32)
    t = T[:3, 3].astype(np.float32)
    # The same product as points_to_map, with numpy's fast paths: a contiguous R^T, rows
    # picked by np.compress, and the offset added to the two columns the grid needs.
    Rt = np.ascontiguousarray(R.T)
    p = p.astype(np.float32, copy=False)
    lo, hi = floor_z + z_min, floor_z + z_max
    if R[2, 0] == 0.0 and R[2, 1] == 0.0 and R[2, 2] == 1.0:
        # A level sensor (the usual mounting): a point's height is its z plus the mount
        # height, exactly the matrix row's value (0 * x + 0 * y + 1 * z). Only the points
        # in the band are transformed.
        z = p[:, 2] + t[2]
        band = (z >= lo) & (z <= hi)
        if max_range is not None:
            px, py = p[:, 0], p[:, 1]
            band &= px * px + py * py <= np.float32(max_range) ** 2
        with np.errstate(invalid="ignore"):  # inf * 0 in a non-finite row
            p_map = np.compress(band, p, axis=0) @ Rt
        x, y = p_map[:, 0] + t[0], p_map[:, 1] + t[1]
    else:
        with np.errstate(invalid="ignore"):
            p_map = p @ Rt
        z = p_map[:, 2] + t[2]
        band = (z >= lo) & (z <= hi)
        x, y = p_map[band, 0] + t[0], p_map[band, 1] + t[1]
    occupied[spec.flat_indices(x, y)] = True
    return occupied.reshape(h, w)
