"""Velocity to (v, w) conversion within the robot's limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from navcore.control import DriveLimits, to_holonomic, to_unicycle

LIMITS = DriveLimits(max_speed=0.8, max_reverse=0.3, max_yaw_rate=1.0, max_accel=1.0,
                     max_yaw_accel=2.0)  # fmt: skip
DT = 0.1
velocity = hnp.arrays(float, 2, elements=st.floats(-3, 3, allow_nan=False))
angle = st.floats(-10, 10, allow_nan=False)
speed = st.floats(-1.0, 1.0, allow_nan=False)


@given(velocity, angle, speed, st.floats(-1.5, 1.5, allow_nan=False))
def test_unicycle_command_respects_the_limits(vel, heading, v0, w0):
    cmd, _ = to_unicycle(vel, heading, (v0, w0), LIMITS, dt=DT)
    # speed limits hold whenever the current velocity was itself within them
    if -LIMITS.max_reverse <= v0 <= LIMITS.max_speed:
        assert -LIMITS.max_reverse - 1e-12 <= cmd.v <= LIMITS.max_speed + 1e-12
    if abs(w0) <= LIMITS.max_yaw_rate:
        assert abs(cmd.w) <= LIMITS.max_yaw_rate + 1e-12
    assert abs(cmd.v - v0) <= LIMITS.max_accel * DT + 1e-12
    assert abs(cmd.w - w0) <= LIMITS.max_yaw_accel * DT + 1e-12
    assert cmd.vy == 0.0


def test_rotates_in_place_when_heading_error_is_large():
    cmd, rotating = to_unicycle(np.array([0.0, 0.8]), 0.0, (0.0, 1.0), LIMITS, dt=DT)
    assert rotating and cmd.v == 0.0 and cmd.w == 1.0  # 90 deg to the left: turn left
    cmd, rotating = to_unicycle(np.array([0.0, -0.8]), 0.0, (0.0, -1.0), LIMITS, dt=DT)
    assert rotating and cmd.w == -1.0


def test_drives_the_heading_component_when_aligned():
    vel = 0.8 * np.array([math.cos(0.3), math.sin(0.3)])
    cmd, rotating = to_unicycle(vel, 0.0, (0.8, 0.6), LIMITS, dt=DT)
    assert not rotating
    assert cmd.v == pytest.approx(0.8 * math.cos(0.3))
    assert cmd.w == pytest.approx(0.6)  # gain 2 * 0.3 rad


def test_acceleration_limit_from_standstill():
    cmd, _ = to_unicycle(np.array([0.8, 0.0]), 0.0, (0.0, 0.0), LIMITS, dt=DT)
    assert cmd.v == 0.1  # 1 m/s^2 for 0.1 s


@given(velocity, angle, hnp.arrays(float, 3, elements=st.floats(-0.5, 0.5)))
def test_holonomic_command_respects_the_limits(vel, heading, current):
    cmd = to_holonomic(vel, heading, tuple(current), LIMITS, dt=DT)
    assert math.hypot(cmd.v, cmd.vy) <= LIMITS.max_speed + 1e-9
    assert math.hypot(cmd.v - current[0], cmd.vy - current[1]) <= LIMITS.max_accel * DT + 1e-9
    assert abs(cmd.w) <= LIMITS.max_yaw_rate + 1e-12


def test_holonomic_moves_sideways():
    cmd = to_holonomic(np.array([0.0, 0.5]), 0.0, (0.0, 0.45, 0.0), LIMITS, dt=DT)
    assert abs(cmd.v) < 1e-12 and cmd.vy == 0.5


def test_backs_up_along_a_velocity_behind_it():
    # ORCA backing away from someone ahead: nearly straight behind the heading.
    vel = 0.25 * np.array([math.cos(math.pi - 0.2), math.sin(math.pi - 0.2)])
    cmd, rotating = to_unicycle(vel, 0.0, (0.0, 0.0), LIMITS, dt=DT, reverse_threshold=0.6)
    assert not rotating
    assert cmd.v == pytest.approx(-0.1)  # reversing, within the acceleration limit
    assert cmd.w == pytest.approx(-0.2)  # the back turns towards the velocity (gain 2 x 0.2)
    cmd, _ = to_unicycle(vel, 0.0, (-0.3, 0.0), LIMITS, dt=DT, reverse_threshold=0.6)
    assert cmd.v == pytest.approx(0.25 * math.cos(math.pi - 0.2))  # its heading component
    # Without the threshold, or further off the back, the robot turns round in place.
    cmd, rotating = to_unicycle(vel, 0.0, (0.0, 0.0), LIMITS, dt=DT)
    assert rotating and cmd.v == 0.0
    side = 0.25 * np.array([math.cos(2.0), math.sin(2.0)])
    cmd, rotating = to_unicycle(side, 0.0, (0.0, 0.0), LIMITS, dt=DT, reverse_threshold=0.6)
    assert rotating and cmd.v == 0.0 and cmd.w > 0.0
