"""The control stage's interface: robot state, path, people and obstacles in, a command out.

A controller follows the path it is given (the candidate closest to the reference), keeps
clear of people and static obstacles, and reports what it did, Navigation2 style: the
sub-goal it aimed at, the preferred and chosen velocities, a status and the recovery
behaviour when one runs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from navcore.registry import Registry
from navcore.types import FloatArray, HumanState, Pose2D, VelocityCommand

# ControlOutput.status values
FOLLOWING = "following"  # driving towards the sub-goal
ROTATING = "rotating"  # turning in place: heading error too large to drive
ARRIVED = "arrived"  # within the goal tolerance of the path's end: stopped
RECOVERING = "recovering"  # a recovery behaviour is running (see ControlOutput.recovery)
BLOCKED = "blocked"  # the recovery behaviour cannot run safely (e.g. something behind)


@dataclass(frozen=True)
class RobotState:
    """The robot as the controller sees it (map frame)."""

    pose: Pose2D
    velocity: FloatArray = field(default_factory=lambda: np.zeros(2))
    """(2,) map-frame velocity of the robot centre [m/s]"""
    yaw_rate: float = 0.0
    """[rad/s]"""

    @property
    def position(self) -> FloatArray:
        return self.pose.xy

    @property
    def forward_speed(self) -> float:
        """Velocity component along the heading [m/s]."""
        c, s = math.cos(self.pose.theta), math.sin(self.pose.theta)
        return float(c * self.velocity[0] + s * self.velocity[1])

    @property
    def body_velocity(self) -> tuple[float, float]:
        """(vx, vy) in the robot frame [m/s]."""
        c, s = math.cos(self.pose.theta), math.sin(self.pose.theta)
        vx, vy = float(self.velocity[0]), float(self.velocity[1])
        return (c * vx + s * vy, -s * vx + c * vy)

    @staticmethod
    def from_odometry(pose: Pose2D, odom_velocity: tuple[float, float]) -> RobotState:
        """From an odometry pose and its measured (v [m/s], w [rad/s]) (unicycle)."""
        v, w = float(odom_velocity[0]), float(odom_velocity[1])
        vel = np.array([v * math.cos(pose.theta), v * math.sin(pose.theta)])
        return RobotState(pose=pose, velocity=vel, yaw_rate=w)


@dataclass(frozen=True)
class ControlOutput:
    command: VelocityCommand
    subgoal: FloatArray
    """(2,) the look-ahead point on the path [m]"""
    preferred: FloatArray
    """(2,) preferred velocity towards the sub-goal, map frame [m/s]"""
    velocity: FloatArray
    """(2,) the collision-avoiding velocity ORCA chose, map frame [m/s]"""
    status: str
    """one of following, rotating, arrived, recovering, blocked"""
    recovery: str | None = None
    """the running recovery behaviour (wait, rotate, back_up), None when none runs"""
    feasible: bool = True
    """False when ORCA found no velocity meeting every constraint (least violation taken)"""


@runtime_checkable
class Controller(Protocol):
    """Turns the followed path into a velocity command."""

    def compute(
        self,
        state: RobotState,
        path: FloatArray,
        people: Sequence[HumanState],
        obstacles: FloatArray,
        *,
        stamp: float,
    ) -> ControlOutput:
        """One control step.

        Args:
            state: the robot's pose and velocity, map frame.
            path: (M, 2) the followed path, map frame [m], from near the robot to the goal.
            people: perceived people (position, velocity), map frame.
            obstacles: (K, 2, 2) static obstacle segments, map frame [m].
            stamp: time [s] (progress monitoring and recovery timing).
        """
        ...

    def reset(self) -> None:
        """Forget the progress history and any running recovery (new goal or episode)."""
        ...


CONTROLLERS: Registry[Controller] = Registry("controller")
"""config name -> controller ("orca")"""
