"""Robot kinematics: a velocity- and acceleration-limited unicycle (or holonomic base),
plus wheel-odometry-style dead reckoning.

The limits are close to a Spot walking (0.8 m/s, 1.0 rad/s). A command is first clipped
to the velocity limits, then the change from the current velocity is clipped to what the
acceleration limits allow in one step; the pose is integrated exactly along the arc. The
odometry integrates the measured velocity, which is the true one plus small Gaussian
noise, so it drifts slowly away from the true pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navcore.geometry import SPOT_LENGTH, SPOT_WIDTH
from navcore.types import Pose2D, VelocityCommand, wrap_angle


@dataclass(frozen=True)
class RobotOptions:
    max_speed: float = 0.8
    """forward speed limit [m/s]"""
    max_reverse: float = 0.4
    """backward speed limit [m/s]"""
    max_lateral: float = 0.5
    """sideways speed limit, holonomic mode only [m/s]"""
    max_yaw_rate: float = 1.0
    """[rad/s]"""
    max_accel: float = 1.0
    """linear acceleration limit (each axis) [m/s^2]"""
    max_yaw_accel: float = 2.0
    """[rad/s^2]"""
    holonomic: bool = False
    """honour ``VelocityCommand.vy`` (sideways motion)"""
    length: float = SPOT_LENGTH
    """footprint along the heading [m]"""
    width: float = SPOT_WIDTH
    """footprint across the heading [m]"""
    height: float = 0.7
    """top of the body: props and people above this cannot be touched [m]"""


@dataclass(frozen=True)
class OdometryOptions:
    speed_noise: float = 0.003
    """standard deviation of the measured forward and sideways speed [m/s]"""
    yaw_rate_noise: float = 0.002
    """standard deviation of the measured yaw rate [rad/s]"""


def _clip_step(current: float, target: float, max_change: float) -> float:
    return current + max(-max_change, min(max_change, target - current))


def integrate(pose: Pose2D, v: float, vy: float, w: float, dt: float) -> Pose2D:
    """Pose after moving with body-frame velocity (v, vy) and yaw rate w for dt [s]."""
    th = pose.theta
    if abs(w) < 1e-9:
        c, s = math.cos(th), math.sin(th)
        return Pose2D(pose.x + (c * v - s * vy) * dt, pose.y + (s * v + c * vy) * dt, th)
    th2 = th + w * dt
    # Exact integral of a body-frame velocity that turns at a constant rate.
    dsin, dcos = math.sin(th2) - math.sin(th), math.cos(th2) - math.cos(th)
    dx = (v * dsin + vy * dcos) / w
    dy = (-v * dcos + vy * dsin) / w
    return Pose2D(pose.x + dx, pose.y + dy, wrap_angle(th2))


class RobotBase:
    """The robot's true pose and velocity under its limits."""

    def __init__(self, options: RobotOptions, start: Pose2D) -> None:
        self.options = options
        self.pose = start
        self.v = 0.0
        self.vy = 0.0
        self.w = 0.0

    def limited(self, cmd: VelocityCommand, dt: float) -> tuple[float, float, float]:
        """(v, vy, w) the base actually reaches this step for a command."""
        o = self.options
        v = min(max(float(cmd.v), -o.max_reverse), o.max_speed)
        vy = min(max(float(cmd.vy), -o.max_lateral), o.max_lateral) if o.holonomic else 0.0
        w = min(max(float(cmd.w), -o.max_yaw_rate), o.max_yaw_rate)
        return (
            _clip_step(self.v, v, o.max_accel * dt),
            _clip_step(self.vy, vy, o.max_accel * dt),
            _clip_step(self.w, w, o.max_yaw_accel * dt),
        )

    def propose(self, cmd: VelocityCommand, dt: float) -> tuple[Pose2D, float, float, float]:
        """Where the command would take the robot in dt, and the velocity it would have."""
        v, vy, w = self.limited(cmd, dt)
        # Average of the old and new velocity over the step (trapezoidal).
        pose = integrate(
            self.pose, 0.5 * (self.v + v), 0.5 * (self.vy + vy), 0.5 * (self.w + w), dt
        )
        return pose, v, vy, w

    def along(self, v: float, vy: float, w: float, dt: float, fraction: float) -> Pose2D:
        """The pose after ``fraction`` of a step toward the velocity (v, vy, w)."""
        return integrate(
            self.pose,
            0.5 * (self.v + v),
            0.5 * (self.vy + vy),
            0.5 * (self.w + w),
            fraction * dt,
        )

    def accept(self, pose: Pose2D, v: float, vy: float, w: float) -> None:
        self.pose, self.v, self.vy, self.w = pose, v, vy, w

    def block(self) -> None:
        """The move was refused (contact): stand still."""
        self.v = self.vy = self.w = 0.0


class Odometry:
    """Dead reckoning from the measured velocity; starts at the true start pose."""

    def __init__(self, options: OdometryOptions, start: Pose2D, rng: np.random.Generator) -> None:
        self.options = options
        self.pose = start
        self.rng = rng
        self.measured = (0.0, 0.0)

    def update(self, v: float, vy: float, w: float, dt: float) -> Pose2D:
        o = self.options
        nv, nvy, nw = self.rng.normal(0.0, 1.0, size=3)
        moving = abs(v) > 1e-6 or abs(vy) > 1e-6 or abs(w) > 1e-6
        # A standing robot measures no motion (no drift at rest).
        mv = v + o.speed_noise * nv if moving else 0.0
        mvy = vy + o.speed_noise * nvy if moving else 0.0
        mw = w + o.yaw_rate_noise * nw if moving else 0.0
        self.measured = (mv, mw)
        self.pose = integrate(self.pose, mv, mvy, mw, dt)
        return self.pose
