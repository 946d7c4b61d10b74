"""The straight driver: heads for the goal with no social awareness, but never hits anything.

It steers its heading toward the goal (proportional on the heading error, turning on the
spot when the goal is far off to the side) and drives at full speed, capped so that it can
always stop ``stop_distance`` short of the nearest obstacle in the corridor its footprint
sweeps straight ahead: LiDAR points within the corridor and a height band, and (by default)
the ground-truth people in the frame. This is the straight-line baseline of the paper's
table: it runs through social zones, but it brakes instead of colliding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from navcore.types import SensorFrame, VelocityCommand, wrap_angle
from navcore.world.base import DRIVERS

if TYPE_CHECKING:
    from navcore.world.simulator import Simulator


_EYE = np.eye(3)


@dataclass(frozen=True)
class StraightOptions:
    speed: float = 0.8
    """cruise speed [m/s]"""
    heading_gain: float = 1.5
    """yaw rate per radian of heading error [1/s]"""
    max_yaw_rate: float = 1.0
    """[rad/s]"""
    turn_in_place: float = 60.0
    """heading error above which it turns without driving [deg]"""
    stop_distance: float = 0.4
    """gap it keeps between its front and an obstacle ahead [m]"""
    margin: float = 0.05
    """corridor half-width beyond the footprint's half-width [m]"""
    decel: float = 0.8
    """deceleration it plans with (below the robot's limit) [m/s^2]"""
    min_height: float = 0.1
    """LiDAR points lower than this are floor [m]"""
    max_height: float = 1.9
    """points higher than this pass over the robot [m]"""
    use_truth: bool = True
    """also brake for the people in ``frame.truth`` (when present)"""
    look_ahead: float = 3.0
    """corridor length beyond the front [m]"""


@DRIVERS.register("straight", options=StraightOptions)
class StraightDriver:
    name = "straight"

    def __init__(self, options: StraightOptions | None = None) -> None:
        self.options = options or StraightOptions()

    def reset(self) -> None:
        """Stateless."""

    def clear_distance(self, frame: SensorFrame, length: float, width: float) -> float:
        """Free distance ahead of the footprint's front along the heading [m] (inf: none)."""
        o = self.options
        half_w = width / 2.0 + o.margin
        front = length / 2.0
        best = math.inf
        pts = frame.points
        if len(pts):
            T = np.asarray(frame.T_robot_lidar)
            if (T[:3, :3] == _EYE).all():
                # A translated LiDAR: select on the LiDAR-frame coordinates (no shifted copy
                # of every point), then shift the few points ahead.
                t = T[:3, 3].tolist()
                px = pts[:, 0].copy()  # contiguous: the comparisons run several times faster
                lo, hi = np.float32(front - 0.05 - t[0]), np.float32(front + o.look_ahead - t[0])
                ahead = np.flatnonzero((px > lo) & (px < hi))
                sub = np.take(pts, ahead, axis=0)  # far cheaper than pts[ahead]
                x, y, z = sub[:, 0] + t[0], sub[:, 1] + t[1], sub[:, 2] + t[2]
            else:
                p = pts @ T[:3, :3].T.astype(np.float32) + T[:3, 3].astype(np.float32)
                x, y, z = p[:, 0], p[:, 1], p[:, 2]
                ahead = np.flatnonzero((x > front - 0.05) & (x < front + o.look_ahead))
                x, y, z = x[ahead], y[ahead], z[ahead]
            sel = (z > o.min_height) & (z < o.max_height) & (np.abs(y) <= half_w)
            if sel.any():
                best = float(x[sel].min()) - front
        if o.use_truth and frame.truth is not None and frame.truth.people:
            pose = frame.truth.robot
            xy = np.array([q.position for q in frame.truth.people], dtype=np.float64)
            r = np.array([q.radius for q in frame.truth.people])
            low = np.array([q.elevation < o.max_height for q in frame.truth.people])
            loc = pose.inverse_transform_points(xy)
            ahead = (loc[:, 0] > 0) & (np.abs(loc[:, 1]) <= half_w + r) & low
            if ahead.any():
                # Where the disc first enters the corridor, measured along the heading.
                dy = np.maximum(np.abs(loc[:, 1]) - half_w, 0.0)
                entry = loc[:, 0] - np.sqrt(np.maximum(r**2 - dy**2, 0.0))
                best = min(best, float(entry[ahead].min()) - front)
        return best

    def __call__(self, frame: SensorFrame, sim: Simulator) -> VelocityCommand:
        o = self.options
        pose = frame.odom
        goal = sim.goal
        dx, dy = float(goal[0] - pose.x), float(goal[1] - pose.y)
        dist = math.hypot(dx, dy)
        if dist <= 0.5 * sim.config.goal_tolerance:
            return VelocityCommand.stop()
        err = wrap_angle(math.atan2(dy, dx) - pose.theta)
        w = max(-o.max_yaw_rate, min(o.max_yaw_rate, o.heading_gain * err))
        if abs(err) > math.radians(o.turn_in_place):
            return VelocityCommand(0.0, w)
        robot = sim.config.robot
        gap = self.clear_distance(frame, robot.length, robot.width)
        room = max(gap - o.stop_distance, 0.0)
        v = min(o.speed, math.sqrt(2.0 * o.decel * room), max(dist, 0.1)) * math.cos(err)
        return VelocityCommand(max(v, 0.0), w)
