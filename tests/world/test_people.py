"""People: standing, walking along waypoints, groups side by side, reactions to the robot."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from navcore.types import Pose2D
from navcore.world import parse_scenario
from navcore.world.people import People
from tests.world.conftest import corridor

FAR = Pose2D(-2.5, -3.5, 0.0)  # a robot out of everyone's way


def crowd(people: list[dict[str, Any]], groups: list[dict[str, Any]] | None = None) -> People:
    doc = corridor(people=people, groups=groups or [])
    return People(parse_scenario(doc), rng=np.random.default_rng(0))


def run(people: People, seconds: float, robot: Pose2D = FAR, v: float = 0.0) -> None:
    for _ in range(round(seconds / 0.1)):
        people.step(0.1, robot, v, 0.0)


def test_standing_person_keeps_place_and_facing() -> None:
    p = crowd([{"id": 1, "activity": "phoning", "position": [3, 1], "heading_deg": 45}])
    run(p, 3.0)
    assert p.positions[0] == pytest.approx([3, 1])
    assert p.headings[0] == pytest.approx(math.radians(45))
    assert p.truth()[0].activity == "phoning"


def test_walker_moves_at_speed_along_waypoints_and_stops_at_the_end() -> None:
    p = crowd([{"id": 1, "activity": "walking", "position": [0, 2], "speed": 0.8,
                "waypoints": [[4, 2], [4, 3]]}])  # fmt: skip
    run(p, 2.0)
    assert p.positions[0] == pytest.approx([1.6, 2.0], abs=1e-9)
    assert p.velocities[0] == pytest.approx([0.8, 0.0])
    assert p.headings[0] == pytest.approx(0.0)
    run(p, 10.0)
    assert p.positions[0] == pytest.approx([4, 3], abs=1e-9)
    assert p.velocities[0] == pytest.approx([0, 0])


def test_looping_walker_comes_back() -> None:
    p = crowd([{"id": 1, "activity": "walking", "position": [0, 2], "speed": 1.0,
                "waypoints": [[3, 2]], "at_end": "loop"}])  # fmt: skip
    run(p, 4.5)  # out 3 m and 1.5 m back
    assert p.positions[0] == pytest.approx([1.5, 2.0], abs=0.11)
    assert p.velocities[0, 0] < 0
    assert abs(abs(p.headings[0]) - math.pi) < 0.4  # turned round


def test_group_walks_side_by_side_across_its_direction() -> None:
    p = crowd(
        [{"id": 1, "activity": "talking", "group": "g"}, {"id": 2, "activity": "talking", "group": "g"}],
        [{"id": "g", "waypoints": [[10, 0], [0, 0]], "speed": 0.7, "spacing": 1.2}],
    )  # fmt: skip
    for _ in range(3):
        run(p, 1.0)
        a, b = p.positions
        assert np.linalg.norm(a - b) == pytest.approx(1.2)
        assert a[0] == pytest.approx(b[0])  # abreast, walking along -x
        assert p.velocities[0] == pytest.approx([-0.7, 0.0])
        assert abs(p.headings[0]) == pytest.approx(math.pi)


def test_jitter_moves_the_start_with_the_seed() -> None:
    doc = corridor(people=[{"id": 1, "activity": "standing", "position": [3, 1], "heading_deg": 0,
                            "jitter": 0.2}])  # fmt: skip
    s = parse_scenario(doc)
    a = People(s, rng=np.random.default_rng(1)).positions[0]
    b = People(s, rng=np.random.default_rng(1)).positions[0]
    c = People(s, rng=np.random.default_rng(2)).positions[0]
    assert a == pytest.approx(b) and not np.allclose(a, c)


ONCOMING = {"id": 1, "activity": "walking", "position": [6, 0.3], "speed": 1.0,
            "waypoints": [[-2, 0.3]]}  # fmt: skip


@pytest.mark.parametrize("react", ["none", "slow", "sidestep"])
def test_reaction_to_a_robot_in_the_way(react: str) -> None:
    p = crowd([{**ONCOMING, "react": react}])
    robot = Pose2D(2.0, 0.0, 0.0)  # standing in their way
    run(p, 2.6, robot=robot)
    x, y = p.positions[0]
    if react == "none":
        assert x == pytest.approx(6 - 2.6, abs=0.01)  # walks on, into the robot
    elif react == "slow":
        assert x > 2.0 + 0.55 + 0.2  # stopped short of the robot's front
        assert p.velocities[0] == pytest.approx([0, 0], abs=0.05)
    else:
        assert y > 0.3 + 0.2  # stepped further to the side it was already on (robot's left)


def test_slow_walker_steps_aside_when_kept_waiting_then_passes() -> None:
    p = crowd([{**ONCOMING, "react": "slow"}])
    run(p, 12.0, robot=Pose2D(2.0, 0.0, 0.0))
    assert p.positions[0, 0] < 1.0  # got past the robot eventually
