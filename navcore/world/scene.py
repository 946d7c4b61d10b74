"""The static scene of a scenario (walls and props) and the robot's contact checks.

Walls are vertical segments with a height; props are boxes (a footprint polygon and a
height range). The robot touches a wall or prop when its footprint rectangle meets the
segment or the box outline (and the prop reaches below the robot's top); it touches a
person when the footprint comes within the person's radius of their centre (people
standing higher than the robot, up a ladder say, cannot be touched).
"""

from __future__ import annotations

import numpy as np

from navcore.geometry import (
    footprint_polygon,
    point_segment_distance,
    points_in_polygon,
    polygon_edges,
)
from navcore.types import FloatArray
from navcore.world.schema import PropSpec, Scenario

ContactKey = tuple[str, str]
"""("wall", index) | ("prop", id) | ("person", id)"""


def segment_polygon_gaps(segments: FloatArray, poly: FloatArray) -> FloatArray:
    """(K,) distance between each of (K, 2, 2) segments and a convex polygon [m]; 0 when a
    segment crosses or lies inside it."""
    seg = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    if len(seg) == 0:
        return np.zeros(0)
    edges = polygon_edges(poly)
    ends = seg.reshape(-1, 2)
    d_ends = point_segment_distance(ends, edges).min(axis=1).reshape(-1, 2).min(axis=1)
    d_corners = point_segment_distance(poly, seg).min(axis=0)
    gap = np.minimum(d_ends, d_corners)
    inside = points_in_polygon(ends, poly).reshape(-1, 2).any(axis=1)
    # Proper crossings of a segment with any polygon edge.
    a, b = seg[:, None, 0, :], seg[:, None, 1, :]
    c, d = edges[None, :, 0, :], edges[None, :, 1, :]

    def orient(p: FloatArray, q: FloatArray, r: FloatArray) -> FloatArray:
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (
            r[..., 0] - p[..., 0]
        )

    crosses = ((orient(a, b, c) * orient(a, b, d)) < 0) & ((orient(c, d, a) * orient(c, d, b)) < 0)
    return np.where(inside | crosses.any(axis=1), 0.0, gap)


def footprint_point_distance(
    x: float, y: float, theta: float, points: FloatArray, length: float, width: float
) -> FloatArray:
    """(N,) distance from (N, 2) points to the footprint rectangle (0 inside) [m]."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    c, s = np.cos(theta), np.sin(theta)
    ex, ey = p[:, 0] - x, p[:, 1] - y
    lx, ly = c * ex + s * ey, -s * ex + c * ey
    gx = np.maximum(np.abs(lx) - length / 2.0, 0.0)
    gy = np.maximum(np.abs(ly) - width / 2.0, 0.0)
    return np.hypot(gx, gy)


class Scene:
    """Walls and props as geometry, shared by the LiDAR, the camera and the contact checks."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.walls = np.array([[w.a, w.b] for w in scenario.walls], dtype=np.float64).reshape(
            -1, 2, 2
        )
        self.wall_heights = np.array([w.height for w in scenario.walls], dtype=np.float64)
        self.wall_glass = np.array([w.glass for w in scenario.walls], dtype=bool)
        self.props: tuple[PropSpec, ...] = scenario.props
        self.prop_polygons = [p.polygon() for p in self.props]
        prop_edges = [polygon_edges(poly) for poly in self.prop_polygons]
        self._prop_edges = prop_edges
        self.segments = np.concatenate([self.walls, *prop_edges], axis=0).reshape(-1, 2, 2)
        self.bounds = scenario.bounds or self._auto_bounds()

    def _auto_bounds(self, margin: float = 1.0) -> tuple[float, float, float, float]:
        s = self.scenario
        pts = [np.asarray(s.robot.start.xy)[None], np.asarray(s.robot.goal)[None]]
        pts += [self.walls.reshape(-1, 2), *self.prop_polygons]
        pts += [np.array([p.position]) for p in s.people if p.position is not None]
        pts += [np.array(p.waypoints) for p in s.people if p.waypoints]
        pts += [np.array(g.waypoints) for g in s.groups]
        allp = np.concatenate([p.reshape(-1, 2) for p in pts], axis=0)
        lo, hi = allp.min(axis=0) - margin, allp.max(axis=0) + margin
        return (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))

    def static_segments(self) -> FloatArray:
        """(K, 2, 2) wall segments and prop outline edges, map frame [m]."""
        return self.segments.copy()

    def static_contacts(
        self, x: float, y: float, theta: float, length: float, width: float, top: float
    ) -> list[ContactKey]:
        """Walls and props the footprint at (x, y, theta) touches; props only when their
        bottom is below ``top`` (the robot's height) [m]."""
        out: list[ContactKey] = []
        if len(self.segments) == 0:
            return out
        # Broad phase: only segments within the footprint's circumscribed circle can touch.
        reach = 0.5 * float(np.hypot(length, width)) + 1e-9
        near = point_segment_distance(np.array([[x, y]]), self.segments)[0] <= reach
        if not near.any():
            return out
        fp = footprint_polygon(x, y, theta, length, width)
        n_walls = len(self.walls)
        for i in np.flatnonzero(near[:n_walls]):
            if segment_polygon_gaps(self.walls[i : i + 1], fp)[0] <= 0.0:
                out.append(("wall", str(i)))
        k = n_walls
        for prop, edges in zip(self.props, self._prop_edges, strict=True):
            span = slice(k, k + len(edges))
            k += len(edges)
            if prop.elevation >= top or not near[span].any():
                continue
            if segment_polygon_gaps(edges, fp).min() <= 0.0:
                out.append(("prop", prop.id))
        return out

    def free_mask(self, xy: FloatArray, clearance: float) -> FloatArray:
        """(N,) True where no wall or prop lies within ``clearance`` of each (N, 2) point."""
        p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        ok = np.ones(len(p), dtype=bool)
        if len(self.segments):
            ok &= point_segment_distance(p, self.segments).min(axis=1) > clearance
        for poly in self.prop_polygons:
            ok &= ~points_in_polygon(p, poly)
        return ok

    def is_free(self, xy: FloatArray, clearance: float) -> bool:
        return bool(self.free_mask(np.asarray(xy).reshape(1, 2), clearance)[0])
