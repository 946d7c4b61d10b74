"""Planar geometry shared by the simulator, the metrics and the selectors.

Polygons are (K, 2) float arrays of vertices in order (either winding unless stated);
segments are (..., 2, 2) arrays of endpoints. Everything is vectorised over points.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating[Any]]
BoolArray = npt.NDArray[np.bool_]

SPOT_LENGTH = 1.1  # [m] footprint along the heading
SPOT_WIDTH = 0.5  # [m] footprint across the heading


def footprint_polygon(
    x: float, y: float, theta: float, length: float = SPOT_LENGTH, width: float = SPOT_WIDTH
) -> FloatArray:
    """(4, 2) counter-clockwise corners of a rectangle centred on (x, y), long side along theta."""
    c, s = math.cos(theta), math.sin(theta)
    hl, hw = length / 2.0, width / 2.0
    local = np.array([[hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
    return np.stack(
        [x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]], 1
    )


def rectangle_polygon(
    cx: float, cy: float, size_x: float, size_y: float, yaw: float = 0.0
) -> FloatArray:
    """(4, 2) counter-clockwise corners of a box of the given size centred on (cx, cy)."""
    return footprint_polygon(cx, cy, yaw, size_x, size_y)


def polygon_area(poly: FloatArray) -> float:
    """Unsigned area of a simple polygon (shoelace) [m^2]."""
    p = np.asarray(poly, dtype=np.float64)
    if len(p) < 3:
        return 0.0
    x, y = p[:, 0], p[:, 1]
    return float(abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2.0)


def signed_area(poly: FloatArray) -> float:
    p = np.asarray(poly, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    return float((np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2.0)


def ensure_ccw(poly: FloatArray) -> FloatArray:
    p = np.asarray(poly, dtype=np.float64)
    return p[::-1].copy() if signed_area(p) < 0 else p


def clip_polygon(subject: FloatArray, clip_convex: FloatArray) -> FloatArray:
    """Sutherland-Hodgman: the part of ``subject`` (any simple polygon) inside the convex
    polygon ``clip_convex``. For a non-convex subject the result may contain zero-width
    bridges, which do not change its area."""
    out = [tuple(v) for v in np.asarray(subject, dtype=np.float64)]
    clip = ensure_ccw(clip_convex)
    n = len(clip)
    for i in range(n):
        if not out:
            break
        ax, ay = clip[i]
        bx, by = clip[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        inp = out
        out = []

        def side(px: float, py: float, ax=ax, ay=ay, ex=ex, ey=ey) -> float:
            return ex * (py - ay) - ey * (px - ax)

        m = len(inp)
        for j in range(m):
            px, py = inp[j]
            qx, qy = inp[(j + 1) % m]
            sp, sq = side(px, py), side(qx, qy)
            if sp >= 0:
                out.append((px, py))
            if (sp >= 0) != (sq >= 0):
                t = sp / (sp - sq)
                out.append((px + t * (qx - px), py + t * (qy - py)))
    return np.array(out, dtype=np.float64).reshape(-1, 2)


def intersection_area(poly: FloatArray, convex: FloatArray) -> float:
    """Area of the overlap of a simple polygon with a convex polygon [m^2]."""
    return polygon_area(clip_polygon(poly, convex))


def points_in_polygon(points: FloatArray, poly: FloatArray) -> BoolArray:
    """(N,) whether each of (N, 2) points lies inside the polygon (even-odd rule)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    v = np.asarray(poly, dtype=np.float64)
    x, y = p[:, 0:1], p[:, 1:2]
    x0, y0 = v[:, 0], v[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return np.count_nonzero(crosses & (x < xint), axis=1) % 2 == 1


def point_segment_distance(points: FloatArray, segments: FloatArray) -> FloatArray:
    """(N, M) distances from (N, 2) points to (M, 2, 2) segments [m]."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 1, 2)
    s = np.asarray(segments, dtype=np.float64).reshape(1, -1, 2, 2)
    a, b = s[..., 0, :], s[..., 1, :]
    ab = b - a
    denom = np.maximum(np.sum(ab * ab, axis=-1), 1e-18)
    t = np.clip(np.sum((p - a) * ab, axis=-1) / denom, 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1)


def polygon_edges(poly: FloatArray) -> FloatArray:
    """(K, 2, 2) edges of a closed polygon."""
    v = np.asarray(poly, dtype=np.float64)
    return np.stack([v, np.roll(v, -1, axis=0)], axis=1)


def point_polygon_distance(points: FloatArray, poly: FloatArray) -> FloatArray:
    """(N,) distance from points to a polygon's region (0 inside) [m]."""
    d = point_segment_distance(points, polygon_edges(poly)).min(axis=1)
    return np.where(points_in_polygon(points, poly), 0.0, d)


def polyline_length(points: FloatArray) -> float:
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def resample_polyline(points: FloatArray, spacing: float) -> FloatArray:
    """Resample a polyline at a fixed arc-length spacing, keeping both ends."""
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 2:
        return p.copy()
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    if total <= 1e-12:
        return p[:1].copy()
    n = max(math.ceil(total / spacing), 1)
    q = np.linspace(0.0, total, n + 1)
    return np.stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1])], axis=1)


def truncate_polyline(points: FloatArray, max_length: float) -> FloatArray:
    """The first ``max_length`` metres of a polyline (interpolating the last point)."""
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 2:
        return p.copy()
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= max_length:
        return p.copy()
    k = int(np.searchsorted(s, max_length))
    t = (max_length - s[k - 1]) / max(seg[k - 1], 1e-12)
    end = p[k - 1] + t * (p[k] - p[k - 1])
    return np.vstack([p[:k], end])


def hausdorff(a: FloatArray, b: FloatArray) -> float:
    """Symmetric Hausdorff distance between two point sets [m]."""
    d = np.linalg.norm(np.asarray(a)[:, None, :] - np.asarray(b)[None, :, :], axis=-1)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))
