"""Static obstacles for ORCA, in the RVO2 representation.

An obstacle is a closed chain of vertices; vertex ``i`` starts the edge ``i -> next[i]``
and an edge is seen only from its right-hand side (RVO2's convention: polygons are listed
counter-clockwise, so the outside is on the right). A free-standing segment ``(a, b)`` is a
two-vertex obstacle, i.e. the two edges ``a -> b`` and ``b -> a`` with both vertices
convex, exactly as ``RVOSimulator::addObstacle`` builds it, so it blocks from both sides.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from navcore.control.vec import clamp, row_norm
from navcore.types import FloatArray

IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

MIN_EDGE = 1e-9  # [m] shorter segments have no direction and are dropped


@dataclass(frozen=True)
class ObstacleSet:
    """Vertices of static obstacles, map frame."""

    points: FloatArray
    """(V, 2) vertex positions [m]"""
    next: IntArray
    """(V,) index of the vertex that ends the edge starting at each vertex"""
    prev: IntArray
    """(V,) index of the vertex that starts the edge ending at each vertex"""
    direction: FloatArray
    """(V, 2) unit direction of the edge starting at each vertex"""
    convex: BoolArray
    """(V,) whether the obstacle is convex at each vertex"""

    def __len__(self) -> int:
        return len(self.points)

    @staticmethod
    def empty() -> ObstacleSet:
        z = np.zeros(0, dtype=np.int64)
        return ObstacleSet(np.zeros((0, 2)), z, z, np.zeros((0, 2)), np.zeros(0, dtype=bool))

    @staticmethod
    def from_segments(segments: FloatArray) -> ObstacleSet:
        """(K, 2, 2) segments -> K two-vertex obstacles (segments shorter than 1 nm dropped)."""
        seg = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
        seg = seg[row_norm(seg[:, 1] - seg[:, 0]) > MIN_EDGE]
        k = len(seg)
        points = seg.reshape(-1, 2)
        idx = np.arange(2 * k, dtype=np.int64)
        other = idx ^ 1  # 0 <-> 1, 2 <-> 3, ...
        d = points[other] - points
        direction = d / row_norm(d)[:, None]
        return ObstacleSet(points, other, other.copy(), direction, np.ones(2 * k, dtype=bool))

    @staticmethod
    def from_polygons(polygons: Sequence[FloatArray]) -> ObstacleSet:
        """Closed polygons, counter-clockwise for solid obstacles (as RVO2's addObstacle);
        a two-vertex polygon is a segment. Convexity per vertex as RVO2 computes it."""
        pts, nxt, prv, conv = [], [], [], []
        base = 0
        for poly in polygons:
            p = np.asarray(poly, dtype=np.float64).reshape(-1, 2)
            n = len(p)
            if n < 2:
                continue
            i = np.arange(n)
            pts.append(p)
            nxt.append(base + (i + 1) % n)
            prv.append(base + (i - 1) % n)
            if n == 2:
                conv.append(np.ones(2, dtype=bool))
            else:
                a, b, c = p[(i - 1) % n], p, p[(i + 1) % n]
                left_of = (a[:, 0] - c[:, 0]) * (b[:, 1] - a[:, 1]) - (a[:, 1] - c[:, 1]) * (
                    b[:, 0] - a[:, 0]
                )
                conv.append(left_of >= 0.0)
            base += n
        if not pts:
            return ObstacleSet.empty()
        points = np.concatenate(pts)
        nx = np.concatenate(nxt).astype(np.int64)
        d = points[nx] - points
        norm = np.linalg.norm(d, axis=1, keepdims=True)
        if np.any(norm <= MIN_EDGE):
            raise ValueError("obstacle polygon has a repeated vertex (zero-length edge)")
        return ObstacleSet(
            points, nx, np.concatenate(prv).astype(np.int64), d / norm, np.concatenate(conv)
        )

    def neighbors(self, position: FloatArray, range_: float) -> IntArray:
        """Edges within ``range_`` [m] of ``position`` whose right side faces it, nearest
        first (RVO2's obstacle-neighbour query: ``distSq < rangeSq`` and agent strictly
        right of the edge's line)."""
        if len(self.points) == 0:
            return np.zeros(0, dtype=np.int64)
        a = self.points
        b = self.points[self.next]
        p = np.asarray(position, dtype=np.float64)
        ab = b - a
        ap = a - p
        left_of = ap[:, 0] * ab[:, 1] - ap[:, 1] * ab[:, 0]
        r = np.sum((p - a) * ab, axis=1) / np.sum(ab * ab, axis=1)
        closest = a + clamp(r, 0.0, 1.0)[:, None] * ab
        dist_sq = np.sum((p - closest) ** 2, axis=1)
        ok = np.flatnonzero((left_of < 0.0) & (dist_sq < range_ * range_))
        return ok[np.argsort(dist_sq[ok], kind="stable")]
