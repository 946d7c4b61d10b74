"""A last check on every command: the footprint must not sweep into an obstacle.

ORCA reasons about discs; the robot is a 0.5 m x 1.1 m rectangle that turns. A turn in
place near a wall, or a corner swinging round past a person, can touch what the discs
said was clear. Before a command goes out, the footprint is rolled forward for a short
horizon under it; if it would come closer to an obstacle segment or a person's disc than
``margin`` (and closer than it is now: a robot already near something may still move
away), the command is weakened in turn to "no turning", "turning only" and "stop", and
the first safe one is sent. This is the role nav2's collision monitor plays.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from navcore.geometry import footprint_polygon, point_polygon_distance, polygon_edges
from navcore.types import FloatArray, Pose2D, VelocityCommand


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


@dataclass(frozen=True)
class FootprintGuard:
    half_length: float = 0.55  # [m]
    half_width: float = 0.25  # [m]
    margin: float = 0.03  # [m] closest allowed approach
    horizon: float = 0.3  # [s] roll-out of the command
    dt: float = 0.1  # [s]
    person_radius: float = 0.2  # [m]

    def clearance(self, pose: Pose2D, segments: FloatArray, people: FloatArray) -> float:
        """Smallest gap from the footprint at ``pose`` to segments and people's discs [m]."""
        poly = footprint_polygon(
            pose.x, pose.y, pose.theta, 2 * self.half_length, 2 * self.half_width
        )
        best = math.inf
        if len(segments):
            d = _segments_distance(polygon_edges(poly), segments).min()
            inside = point_polygon_distance(segments[:, 0, :], poly)
            best = 0.0 if (inside <= 0.0).any() else float(d)
        if len(people):
            best = min(
                best, float((point_polygon_distance(people, poly) - self.person_radius).min())
            )
        return best

    def _worst(
        self, pose: Pose2D, cmd: VelocityCommand, segs: FloatArray, ppl: FloatArray
    ) -> float:
        steps = max(1, round(self.horizon / self.dt))
        worst = math.inf
        x, y, th = pose.x, pose.y, pose.theta
        for _ in range(steps):
            c, s = math.cos(th), math.sin(th)
            x += (cmd.v * c - cmd.vy * s) * self.dt
            y += (cmd.v * s + cmd.vy * c) * self.dt
            th += cmd.w * self.dt
            worst = min(worst, self.clearance(Pose2D(x, y, th), segs, ppl))
        return worst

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
        reach = math.hypot(self.half_length, self.half_width) + 1.0
        if len(segs):
            mid = segs.mean(axis=1)
            half = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1) / 2
            segs = segs[np.linalg.norm(mid - pose.xy, axis=1) - half < reach]
        if len(ppl):
            ppl = ppl[np.linalg.norm(ppl - pose.xy, axis=1) < reach + self.person_radius]
        now = self.clearance(pose, segs, ppl)
        need = min(self.margin, now)
        if self._worst(pose, cmd, segs, ppl) >= need - 1e-9:
            return cmd, False
        options = (
            VelocityCommand(cmd.v, 0.0, cmd.vy),
            VelocityCommand(0.0, cmd.w, 0.0),
            VelocityCommand.stop(),
        )
        if limit is not None:
            options = tuple(limit(alt) for alt in options)
        for alt in options:
            if self._worst(pose, alt, segs, ppl) >= need - 1e-9:
                return alt, True
        return options[-1], True
