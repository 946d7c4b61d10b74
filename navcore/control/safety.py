"""A last check on every command: the footprint must not sweep into an obstacle.

ORCA reasons about discs; the robot is a 0.5 m x 1.1 m rectangle that turns. A turn in
place near a wall, or a corner swinging round past a person, can touch what the discs
said was clear. Before a command goes out, the footprint is rolled forward for a short
horizon under it; if it would come closer to an obstacle segment or a person's disc than
``margin`` (and closer than it is now: a robot already near something may still move
away), the command is weakened in turn to "no turning", "turning only" and "stop", and
the first safe one is sent. This is the role nav2's collision monitor plays.

The outline of occupied costmap cells lies up to a cell beyond what the LiDAR hit, so a
robot squeezing past someone can overlap it. Overlap is measured, not clamped at zero:
the footprint shrunk by ``DEPTH_LEVELS`` gives a (negative) depth, so a command that would
push the footprint deeper into an outline is refused like one that would come closer.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from navcore.control.vec import NEXT_CORNER, clamp, row_norm
from navcore.geometry import footprint_polygon, point_polygon_distance, polygon_edges
from navcore.types import FloatArray, Pose2D, VelocityCommand

BoolArray = npt.NDArray[np.bool_]

DEPTH_LEVELS = (0.05, 0.1, 0.15, 0.2)
"""[m] the footprint is shrunk by these to measure how deep it overlaps an outline"""


def _segments_distance(a: FloatArray, b: FloatArray) -> FloatArray:
    """(N, M) distances between (N, 2, 2) and (M, 2, 2) segments [m]."""
    p1, p2 = a[:, None, 0, :], a[:, None, 1, :]
    q1, q2 = b[None, :, 0, :], b[None, :, 1, :]

    def cross(o: FloatArray, u: FloatArray, v: FloatArray) -> FloatArray:
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (
            v[..., 0] - o[..., 0]
        )

    d1, d2 = cross(q1, q2, p1), cross(q1, q2, p2)
    d3, d4 = cross(p1, p2, q1), cross(p1, p2, q2)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)

    def point_seg(p: FloatArray, s1: FloatArray, s2: FloatArray) -> FloatArray:
        ab = s2 - s1
        t = np.clip(np.sum((p - s1) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-18), 0, 1)
        return np.linalg.norm(p - (s1 + t[..., None] * ab), axis=-1)

    d = np.minimum(
        np.minimum(point_seg(p1, q1, q2), point_seg(p2, q1, q2)),
        np.minimum(point_seg(q1, p1, p2), point_seg(q2, p1, p2)),
    )
    return np.where(crossing, 0.0, d)


def _footprints(
    poses: FloatArray, half_length: float, half_width: float
) -> tuple[FloatArray, FloatArray]:
    """(P, 4) corner x and y of the footprints at (P, 3) poses (x, y, theta), counter-
    clockwise as ``footprint_polygon`` builds them, by the same arithmetic."""
    c = np.array([math.cos(th) for th in poses[:, 2]])[:, None]
    s = np.array([math.sin(th) for th in poses[:, 2]])[:, None]
    lx = np.array([half_length, half_length, -half_length, -half_length])
    ly = np.array([-half_width, half_width, half_width, -half_width])
    x, y = poses[:, 0:1], poses[:, 1:2]
    return x + c * lx - s * ly, y + s * lx + c * ly


def _point_edge_distance(
    px: FloatArray, py: FloatArray, ax: FloatArray, ay: FloatArray, bx: FloatArray, by: FloatArray
) -> FloatArray:
    """Distance from points to segments a-b, broadcast (``point_segment_distance``'s
    arithmetic, component-wise)."""
    abx, aby = bx - ax, by - ay
    denom = np.maximum(abx * abx + aby * aby, 1e-18)
    t = clamp(((px - ax) * abx + (py - ay) * aby) / denom, 0.0, 1.0)
    dx, dy = px - (ax + t * abx), py - (ay + t * aby)
    return np.sqrt(dx * dx + dy * dy)


def _inside(px: FloatArray, py: FloatArray, cx: FloatArray, cy: FloatArray) -> BoolArray:
    """(P, N) whether N points (N,) lie inside each of P quadrilaterals with corners (P, 4)
    (even-odd rule, ``points_in_polygon``'s arithmetic)."""
    x0, y0 = cx[:, None, :], cy[:, None, :]
    x1, y1 = cx[:, NEXT_CORNER][:, None, :], cy[:, NEXT_CORNER][:, None, :]
    x, y = px[None, :, None], py[None, :, None]
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return np.count_nonzero(crosses & (x < xint), axis=2) % 2 == 1


def _segment_gaps(cx: FloatArray, cy: FloatArray, segments: FloatArray) -> FloatArray:
    """(P,) gaps from P quadrilaterals with corners (P, 4) to (M, 2, 2) segments, 0 where
    one touches (``_segments_distance`` and ``points_in_polygon``'s arithmetic)."""
    ax, ay = cx[:, :, None], cy[:, :, None]
    bx, by = cx[:, NEXT_CORNER][:, :, None], cy[:, NEXT_CORNER][:, :, None]
    s = segments
    qx1, qy1, qx2, qy2 = s[:, 0, 0], s[:, 0, 1], s[:, 1, 0], s[:, 1, 1]

    def cross(ox: FloatArray, oy: FloatArray, ux: FloatArray, uy: FloatArray,
              vx: FloatArray, vy: FloatArray) -> FloatArray:  # fmt: skip
        return (ux - ox) * (vy - oy) - (uy - oy) * (vx - ox)

    d1, d2 = cross(qx1, qy1, qx2, qy2, ax, ay), cross(qx1, qy1, qx2, qy2, bx, by)
    d3, d4 = cross(ax, ay, bx, by, qx1, qy1), cross(ax, ay, bx, by, qx2, qy2)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    d = np.minimum(
        np.minimum(
            _point_edge_distance(ax, ay, qx1, qy1, qx2, qy2),
            _point_edge_distance(bx, by, qx1, qy1, qx2, qy2),
        ),
        np.minimum(
            _point_edge_distance(qx1, qy1, ax, ay, bx, by),
            _point_edge_distance(qx2, qy2, ax, ay, bx, by),
        ),
    )
    d = np.where(crossing, 0.0, d).min(axis=(1, 2))
    # A segment whose start lies in the footprint: touching (an endpoint on the boundary
    # has d = 0 already).
    return np.where(_inside(qx1, qy1, cx, cy).any(axis=1), 0.0, d)


@dataclass(frozen=True)
class FootprintGuard:
    half_length: float = 0.55  # [m]
    half_width: float = 0.25  # [m]
    margin: float = 0.03  # [m] closest allowed approach
    horizon: float = 0.3  # [s] roll-out of the command
    dt: float = 0.1  # [s]
    person_radius: float = 0.2  # [m]
    max_speed: float = 1.0  # [m/s] fastest the weakened commands (after ``limit``) move

    def reach(self, speed: float | None = None) -> float:
        """[m] what lies farther than this from the centre keeps more than ``margin`` from
        every footprint of a roll-out at up to ``speed`` (default ``max_speed``) [m/s]."""
        speed = self.max_speed if speed is None else max(self.max_speed, speed)
        steps = max(1, round(self.horizon / self.dt))
        return (
            math.hypot(self.half_length, self.half_width)
            + speed * steps * self.dt
            + max(self.margin, 0.0)
            + 0.01
        )

    def clearance(self, pose: Pose2D, segments: FloatArray, people: FloatArray) -> float:
        """Smallest gap from the footprint at ``pose`` to segments and people's discs [m]."""

        def seg_gap(shrink: float) -> float:
            poly = footprint_polygon(
                pose.x,
                pose.y,
                pose.theta,
                2 * (self.half_length - shrink),
                2 * (self.half_width - shrink),
            )
            inside = point_polygon_distance(segments[:, 0, :], poly)
            if (inside <= 0.0).any():
                return 0.0
            return float(_segments_distance(polygon_edges(poly), segments).min())

        poly = footprint_polygon(
            pose.x, pose.y, pose.theta, 2 * self.half_length, 2 * self.half_width
        )
        best = math.inf
        if len(segments):
            best = seg_gap(0.0)
            if best <= 0.0:  # overlapping: how deep (see DEPTH_LEVELS)
                best = -DEPTH_LEVELS[-1]
                for level in DEPTH_LEVELS:
                    g = seg_gap(level)
                    if g > 0.0:
                        best = max(best, g - level)
        if len(people):
            best = min(
                best, float((point_polygon_distance(people, poly) - self.person_radius).min())
            )
        return best

    def clearances(self, poses: FloatArray, segments: FloatArray, people: FloatArray) -> FloatArray:
        """(P,) ``clearance`` at each of (P, 3) poses (x, y, theta), all in one pass."""
        poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        cx, cy = _footprints(poses, self.half_length, self.half_width)
        best = np.full(len(poses), math.inf)
        # edges of each footprint: corner k to corner k + 1, (P, 4, 1)
        ax, ay = cx[:, :, None], cy[:, :, None]
        bx, by = cx[:, NEXT_CORNER][:, :, None], cy[:, NEXT_CORNER][:, :, None]
        if len(segments):
            s = np.asarray(segments, dtype=np.float64)
            best = _segment_gaps(cx, cy, s)
            touching = np.flatnonzero(best <= 0.0)
            if len(touching):  # overlapping: how deep (see DEPTH_LEVELS)
                depth = np.full(len(touching), -DEPTH_LEVELS[-1])
                for level in DEPTH_LEVELS:
                    g = _segment_gaps(
                        *_footprints(
                            poses[touching], self.half_length - level, self.half_width - level
                        ),
                        s,
                    )
                    depth = np.where(g > 0.0, np.maximum(depth, g - level), depth)
                best[touching] = depth
        if len(people):
            pp = np.asarray(people, dtype=np.float64)
            px, py = pp[:, 0][None, :, None], pp[:, 1][None, :, None]
            dp = _point_edge_distance(px, py, ax[:, None, :, 0], ay[:, None, :, 0],
                                      bx[:, None, :, 0], by[:, None, :, 0]).min(axis=2)  # fmt: skip
            dp = np.where(_inside(pp[:, 0], pp[:, 1], cx, cy), 0.0, dp) - self.person_radius
            best = np.minimum(best, dp.min(axis=1))
        return best

    def _rollout(self, pose: Pose2D, cmd: VelocityCommand) -> list[tuple[float, float, float]]:
        steps = max(1, round(self.horizon / self.dt))
        out = []
        x, y, th = pose.x, pose.y, pose.theta
        for _ in range(steps):
            c, s = math.cos(th), math.sin(th)
            x += (cmd.v * c - cmd.vy * s) * self.dt
            y += (cmd.v * s + cmd.vy * c) * self.dt
            th += cmd.w * self.dt
            out.append((x, y, th))
        return out

    def _worst(
        self, pose: Pose2D, cmd: VelocityCommand, segs: FloatArray, ppl: FloatArray
    ) -> float:
        return float(self.clearances(np.array(self._rollout(pose, cmd)), segs, ppl).min())

    def check(
        self,
        pose: Pose2D,
        cmd: VelocityCommand,
        segments: FloatArray,
        people: FloatArray,
        limit: Callable[[VelocityCommand], VelocityCommand] | None = None,
    ) -> tuple[VelocityCommand, bool]:
        """The command to send and whether it had to be weakened. ``limit`` maps a
        weakened command to what the drive can do from its current speed (acceleration
        limits); without it the alternatives are sent as they are."""
        segs = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
        ppl = np.asarray(people, dtype=np.float64).reshape(-1, 2)
        if not len(segs) and not len(ppl):
            return cmd, False
        # What lies out of reach cannot change the decision: left out.
        reach = self.reach(math.hypot(cmd.v, cmd.vy))
        if len(segs):
            mid = segs.mean(axis=1)
            half = row_norm(segs[:, 1] - segs[:, 0]) / 2
            segs = segs[row_norm(mid - pose.xy) - half < reach]
        if len(ppl):
            ppl = ppl[row_norm(ppl - pose.xy) < reach + self.person_radius]
        if not len(segs) and not len(ppl):
            return cmd, False  # nothing in reach: every clearance is infinite
        # The pose now and the command's roll-out, judged in one pass.
        ahead = self._rollout(pose, cmd)
        gaps = self.clearances(np.array([(pose.x, pose.y, pose.theta), *ahead]), segs, ppl)
        need = min(self.margin, float(gaps[0]))
        if float(gaps[1:].min()) >= need - 1e-9:
            return cmd, False
        options = (
            VelocityCommand(cmd.v, 0.0, cmd.vy),
            VelocityCommand(0.0, cmd.w, 0.0),
            VelocityCommand.stop(),
        )
        if limit is not None:
            options = tuple(limit(alt) for alt in options)
        rollouts = [self._rollout(pose, alt) for alt in options]
        gaps = self.clearances(np.array([q for r in rollouts for q in r]), segs, ppl)
        steps = len(rollouts[0])
        for k, alt in enumerate(options):
            if float(gaps[k * steps : (k + 1) * steps].min()) >= need - 1e-9:
                return alt, True
        return options[-1], True
