"""From a map-frame velocity to a robot command within speed and acceleration limits.

ORCA plans for a disc that can move in any direction. A differential-drive (unicycle)
robot follows it by turning towards the velocity's direction: when the heading error is
larger than ``rotate_threshold`` it rotates in place (v = 0), otherwise it drives at the
velocity's component along its heading (``|u| cos(error)``, so never faster than asked)
while turning at ``heading_gain * error``. A velocity nearly straight behind (within
``reverse_threshold``: ORCA backing away from someone who came too close) is followed in
reverse instead, the back turning towards it, since turning round in place next to
someone swings the corners into them. A holonomic robot takes the velocity as is (in
its own frame) and turns towards it. Both then clip to the speed limits and move at most
``max_accel * dt`` (``max_yaw_accel * dt``) away from the current velocity, as the robot
could not do more within one control period anyway.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navcore.types import FloatArray, VelocityCommand, wrap_angle


@dataclass(frozen=True)
class DriveLimits:
    max_speed: float = 0.8
    """[m/s] forward (and, holonomic, any direction)"""
    max_reverse: float = 0.3
    """[m/s] largest backward speed (recovery back-up)"""
    max_yaw_rate: float = 1.0
    """[rad/s]"""
    max_accel: float = 1.0
    """[m/s^2]"""
    max_yaw_accel: float = 2.0
    """[rad/s^2]"""

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_reverse", "max_yaw_rate", "max_accel", "max_yaw_accel"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"{name} must be >= 0")


def _toward(current: float, target: float, step: float) -> float:
    return current + min(max(target - current, -step), step)


def limit_unicycle(
    v: float, w: float, current: tuple[float, float], limits: DriveLimits, dt: float
) -> VelocityCommand:
    """Clip (v [m/s], w [rad/s]) to the speed limits, then to the acceleration limits
    from ``current`` (v, w) over ``dt`` [s]."""
    v = min(max(v, -limits.max_reverse), limits.max_speed)
    w = min(max(w, -limits.max_yaw_rate), limits.max_yaw_rate)
    v = _toward(current[0], v, limits.max_accel * dt)
    w = _toward(current[1], w, limits.max_yaw_accel * dt)
    return VelocityCommand(v=v, w=w)


def to_unicycle(
    velocity: FloatArray,
    heading: float,
    current: tuple[float, float],
    limits: DriveLimits,
    *,
    dt: float,
    rotate_threshold: float = 1.0,
    heading_gain: float = 2.0,
    face: float | None = None,
    reverse_threshold: float = 0.0,
) -> tuple[VelocityCommand, bool]:
    """Command for a unicycle following the map-frame ``velocity`` (2,) [m/s].

    heading: robot yaw [rad]; current: measured (v, w). ``face`` is the direction to turn
    to when ``velocity`` is (almost) zero (e.g. towards the sub-goal); None = stop turning.
    A velocity within ``reverse_threshold`` [rad] of straight behind (ORCA backing away
    from someone too close) is followed in reverse, at its component along the heading
    (at most ``max_reverse``) while the back turns towards it; 0 = always turn to face it.
    Returns the command and whether the robot is rotating in place.
    """
    speed = float(math.hypot(velocity[0], velocity[1]))
    if speed > 1e-3:
        target = math.atan2(velocity[1], velocity[0])
    elif face is not None:
        target, speed = face, 0.0
    else:
        return limit_unicycle(0.0, 0.0, current, limits, dt), False
    error = wrap_angle(target - heading)
    if speed > 0.0 and abs(error) > math.pi - reverse_threshold:
        back = wrap_angle(error - math.pi)
        return limit_unicycle(
            speed * math.cos(error), heading_gain * back, current, limits, dt
        ), False
    w = heading_gain * error
    if abs(error) > rotate_threshold:
        return limit_unicycle(0.0, w, current, limits, dt), True
    return limit_unicycle(speed * math.cos(error), w, current, limits, dt), False


def to_holonomic(
    velocity: FloatArray,
    heading: float,
    current: tuple[float, float, float],
    limits: DriveLimits,
    *,
    dt: float,
    heading_gain: float = 2.0,
    face: float | None = None,
) -> VelocityCommand:
    """Command for a holonomic robot: ``velocity`` (2,) in the robot frame (clipped to
    ``max_speed`` and accelerated from ``current`` (vx, vy, w) in the robot frame) while
    turning towards ``face`` (default: the velocity's direction)."""
    c, s = math.cos(heading), math.sin(heading)
    body = np.array([c * velocity[0] + s * velocity[1], -s * velocity[0] + c * velocity[1]])
    n = float(np.linalg.norm(body))
    if n > limits.max_speed:
        body *= limits.max_speed / n
    cur = np.array(current[:2], dtype=np.float64)
    dv = body - cur
    step = limits.max_accel * dt
    dn = float(np.linalg.norm(dv))
    if dn > step:
        body = cur + dv * (step / dn)
    if face is None and n > 1e-3:
        face = math.atan2(velocity[1], velocity[0])
    w = heading_gain * wrap_angle(face - heading) if face is not None else 0.0
    w = min(max(w, -limits.max_yaw_rate), limits.max_yaw_rate)
    w = _toward(current[2], w, limits.max_yaw_accel * dt)
    return VelocityCommand(v=float(body[0]), w=float(w), vy=float(body[1]))
