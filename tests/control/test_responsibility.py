"""The robot's share of the avoidance effort."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from navcore.control import make_rule, orca_velocity, velocity_guided_share

vec = hnp.arrays(float, 2, elements=st.floats(-5, 5, allow_nan=False))


def at_angle(theta: float) -> tuple[np.ndarray, np.ndarray]:
    """Relative position along +x, relative velocity at ``theta`` from it."""
    return np.array([[2.0, 0.0]]), np.array([[math.cos(theta), math.sin(theta)]])


@pytest.mark.parametrize(
    ("theta", "share"),
    [
        (0.0, 1.0),  # closing straight along the joining line
        (math.pi / 4, 0.75),  # linear on (0, pi/2)
        (-math.pi / 4, 0.75),  # symmetric
        (math.pi / 2 - 1e-9, 0.5),
        (math.pi / 2, 0.5),  # passing across
        (2.0, 0.5),  # separating
        (math.pi, 0.5),
    ],
)
def test_velocity_guided_rule(theta, share):
    p, v = at_angle(theta)
    assert velocity_guided_share(p, v)[0] == pytest.approx(share, abs=1e-8)


def test_max_share_scales_the_ramp():
    p, v = at_angle(math.pi / 4)
    assert velocity_guided_share(p, v, max_share=0.8)[0] == pytest.approx(0.65)
    with pytest.raises(ValueError):
        velocity_guided_share(p, v, max_share=1.5)


def test_degenerate_cases_give_one_half():
    p = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    v = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    np.testing.assert_array_equal(velocity_guided_share(p, v), [0.5, 0.5, 0.5])


@given(vec, vec)
def test_share_is_between_half_and_max(p, v):
    s = velocity_guided_share(p[None], v[None])[0]
    assert 0.5 <= s <= 1.0


def test_rules_by_name():
    p, v = at_angle(0.0)
    assert make_rule("half")(p, v)[0] == 0.5
    assert make_rule("velocity_guided")(p, v)[0] == 1.0
    with pytest.raises(ValueError, match="unknown responsibility"):
        make_rule("bogus")


def deviation(
    rule: str, person: np.ndarray, v_person: np.ndarray, v: np.ndarray | None = None
) -> float:
    """|v_new - v_pref| of a robot at the origin preferring +x at 0.5 m/s (current
    velocity ``v``, default the preferred one), one ORCA step."""
    pref = np.array([0.5, 0.0])
    v = pref if v is None else v
    share = make_rule(rule)(person[None], (v - v_person)[None])
    new = orca_velocity(
        np.zeros(2), v, 0.4, pref, 1.0, others_position=person[None],
        others_velocity=v_person[None], others_radius=np.array([0.3]), share=share,
        time_horizon=3.0,
    ).velocity  # fmt: skip
    return float(np.linalg.norm(new - pref))


def test_robot_takes_the_larger_share_when_a_person_walks_straight_at_it():
    person, walking_at_robot = np.array([3.0, 0.1]), np.array([-1.0, 0.0])
    half = deviation("half", person, walking_at_robot)
    guided = deviation("velocity_guided", person, walking_at_robot)
    assert half > 0.05  # a real conflict
    # theta = angle((3, 0.1), (1.5, 0)) = 1.9 deg -> share 0.979 of u instead of 0.5
    share = 1.0 - 0.5 * math.atan2(0.1, 3.0) / (math.pi / 2)
    assert guided / half == pytest.approx(share / 0.5, rel=1e-6)


def test_shares_are_equal_when_moving_apart():
    # the robot currently backs away from a standing person (theta = 180 deg) but prefers
    # to drive at them: the half-plane constrains the preferred velocity, with share 1/2
    person, standing, backing = np.array([1.5, 0.2]), np.zeros(2), np.array([-0.4, 0.0])
    half = deviation("half", person, standing, backing)
    assert half > 0.05
    assert deviation("velocity_guided", person, standing, backing) == pytest.approx(half)


def robot_vs_walker(rule: str, steps: int = 80, dt: float = 0.1) -> float:
    """A person walks straight at a robot (2 cm off the line), never reacting; the
    smallest centre distance over the run."""
    share_of = make_rule(rule)
    robot, person = np.array([0.0, 0.0]), np.array([6.0, 0.02])
    v_person = np.array([-1.0, 0.0])
    v = np.array([0.5, 0.0])
    closest = math.inf
    for _ in range(steps):
        share = share_of((person - robot)[None], (v - v_person)[None])
        v = orca_velocity(
            robot, v, 0.4, np.array([0.5, 0.0]), 1.0, others_position=person[None],
            others_velocity=v_person[None], others_radius=np.array([0.3]), share=share,
            time_horizon=3.0, time_step=dt,
        ).velocity  # fmt: skip
        robot = robot + v * dt
        person = person + v_person * dt
        closest = min(closest, float(np.linalg.norm(person - robot)))
    return closest


@pytest.mark.parametrize("rule", ["half", "velocity_guided"])
def test_robot_keeps_clear_of_a_person_who_does_not_react(rule):
    assert robot_vs_walker(rule) >= 0.7 - 1e-5
