"""Pure helpers for the 3D view: rotations, the click ray on the floor, colour-mapped
costmap layers, and polylines as line segments.

No viser here, so the maths is tested on its own. Frames: the map frame is viser's world
frame (x forward at the start, y left, z up); heights [m] above the floor (z = 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
UInt8Array = npt.NDArray[np.uint8]


class NoFloorHit(ValueError):
    """A click ray that never meets the floor (parallel to it or pointing up)."""


def yaw_wxyz(theta: float) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) of a rotation by ``theta`` [rad] about +z."""
    return (math.cos(theta / 2.0), 0.0, 0.0, math.sin(theta / 2.0))


def ray_floor(
    origin: Sequence[float], direction: Sequence[float], *, floor: float = 0.0
) -> FloatArray:
    """(2,) map point where the ray ``origin + t * direction`` (t > 0) meets z = ``floor``.

    Raises ``NoFloorHit`` when the ray is parallel to the floor or points away from it.
    """
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    d = np.asarray(direction, dtype=np.float64).reshape(3)
    if not (np.all(np.isfinite(o)) and np.all(np.isfinite(d))):
        raise NoFloorHit("the click ray is not finite")
    if abs(d[2]) < 1e-9:
        raise NoFloorHit("the click ray runs parallel to the floor")
    t = (floor - o[2]) / d[2]
    if t <= 0.0:
        raise NoFloorHit("the click ray points away from the floor (click below the horizon)")
    hit = o + t * d
    return hit[:2].copy()


def downsize(layer: npt.ArrayLike, max_side: int) -> FloatArray:
    """(H, W) layer reduced so that its longer side is at most ``max_side`` cells.

    Uses the maximum over each block (so a thin wall or a lethal cell never disappears).
    """
    a = np.asarray(layer, dtype=np.float32)
    if a.ndim != 2:
        raise ValueError(f"expected an (H, W) layer, got shape {a.shape}")
    if max_side < 1:
        raise ValueError("max_side must be >= 1")
    h, w = a.shape
    k = max(1, math.ceil(max(h, w) / max_side))
    if k == 1:
        return a.astype(np.float64)
    hp, wp = math.ceil(h / k) * k, math.ceil(w / k) * k
    padded = np.zeros((hp, wp), dtype=np.float32)
    padded[:h, :w] = a
    return padded.reshape(hp // k, k, wp // k, k).max(axis=(1, 3)).astype(np.float64)


def paste_max(
    layer: npt.ArrayLike,
    origin: Sequence[float],
    resolution: float,
    canvas_origin: Sequence[float],
    canvas_cell: float,
    canvas_shape: tuple[int, int],
) -> FloatArray:
    """A costmap layer laid onto a fixed grid (the canvas): each canvas cell holds the
    maximum of the layer cells whose centres fall in it (0 where none does).

    layer: (H, W) costs, row 0 at the smallest y; origin: map (x, y) of its cell (0, 0)'s
    outer corner [m]; the canvas likewise, with ``canvas_shape`` (rows, cols) of
    ``canvas_cell`` [m]. Used so that a rolling costmap window is drawn on a still image.
    """
    a = np.asarray(layer, dtype=np.float64)
    h, w = canvas_shape
    rows, cols = np.indices(a.shape)
    x = origin[0] + (cols + 0.5) * resolution
    y = origin[1] + (rows + 0.5) * resolution
    c = np.floor((x - canvas_origin[0]) / canvas_cell).astype(np.int64)
    r = np.floor((y - canvas_origin[1]) / canvas_cell).astype(np.int64)
    keep = (r >= 0) & (r < h) & (c >= 0) & (c < w) & (a > 0.0)
    out = np.zeros((h, w), dtype=np.float64)
    np.maximum.at(out, (r[keep], c[keep]), a[keep])
    return out


def colorize(layer: npt.ArrayLike, *, alpha: int = 210) -> UInt8Array:
    """(H, W) costs in [0, 1] -> (H, W, 4) RGBA: inferno colours, free cells transparent.

    Opacity grows with the cost (``alpha`` * sqrt(cost)): inferno's low end is near black,
    which on a light floor would read as an obstacle.

    Rows stay in the costmap's order (row 0 at the smallest y), which is how viser lays an
    image on its local x-y plane.
    """
    a = np.nan_to_num(np.asarray(layer, dtype=np.float64), nan=0.0)
    a = np.clip(a, 0.0, 1.0)
    grey = np.round(a * 255.0).astype(np.uint8)
    bgr = cv2.applyColorMap(grey, cv2.COLORMAP_INFERNO)
    rgba = np.empty((*a.shape, 4), dtype=np.uint8)
    rgba[..., :3] = bgr[..., ::-1]
    rgba[..., 3] = np.where(a > 1e-3, np.round(alpha * np.sqrt(a)), 0).astype(np.uint8)
    return rgba


def polyline_segments(points: npt.ArrayLike, z: float = 0.0) -> npt.NDArray[np.float32]:
    """(M, 2) polyline -> (M - 1, 2, 3) segments at height ``z`` (empty for M < 2)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) < 2:
        return np.zeros((0, 2, 3), dtype=np.float32)
    p3 = np.concatenate([p, np.full((len(p), 1), z)], axis=1)
    return np.stack([p3[:-1], p3[1:]], axis=1).astype(np.float32)


def sample_segments(
    samples: npt.ArrayLike, current: npt.ArrayLike, z: float = 0.02
) -> npt.NDArray[np.float32]:
    """Predicted samples (N, S, T, 2) from current positions (N, 2) -> (N*S*T, 2, 3)."""
    s = np.asarray(samples, dtype=np.float64)
    c = np.asarray(current, dtype=np.float64).reshape(-1, 2)
    if s.ndim != 4 or s.shape[0] == 0 or s.shape[2] == 0:
        return np.zeros((0, 2, 3), dtype=np.float32)
    n, ns, _t, _ = s.shape
    start = np.broadcast_to(c[:n, None, None, :], (n, ns, 1, 2))
    tracks = np.concatenate([start, s], axis=2)  # (N, S, T + 1, 2)
    a, b = tracks[:, :, :-1], tracks[:, :, 1:]
    seg = np.stack([a, b], axis=3).reshape(-1, 2, 2)
    return np.concatenate([seg, np.full((*seg.shape[:2], 1), z)], axis=2).astype(np.float32)


def footprint_corners(x: float, y: float, theta: float, length: float, width: float) -> FloatArray:
    """(4, 2) corners of the robot's rectangle (long side along the heading) [m]."""
    c, s = math.cos(theta), math.sin(theta)
    hx, hy = length / 2.0, width / 2.0
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return np.stack(
        [x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]], 1
    )


def closed_segments(polygon: npt.ArrayLike, z: float = 0.0) -> npt.NDArray[np.float32]:
    """(K, 2) polygon -> (K, 2, 3) segments of its closed outline at height ``z``."""
    p = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    if len(p) < 2:
        return np.zeros((0, 2, 3), dtype=np.float32)
    return polyline_segments(np.concatenate([p, p[:1]], axis=0), z)
