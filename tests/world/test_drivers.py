"""The straight driver: the no-social-awareness baseline runs through the social zones of
the paper's scenarios, reaches its goal, and brakes rather than collides."""

from __future__ import annotations

import math

import pytest

from navcore.metrics import compute_metrics
from navcore.types import VelocityCommand
from navcore.world import DRIVERS, Simulator, StraightDriver, parse_scenario, run_episode
from navcore.world.drivers import StraightOptions
from tests.world.conftest import corridor

NO_CAMERA = {"camera_rate": 0.0}


@pytest.fixture(scope="module")
def baseline() -> dict[str, dict]:
    out = {}
    for name in ("wiping-glass-wall", "walking-talk", "photography", "queuing"):
        result = run_episode(Simulator(name, NO_CAMERA), StraightDriver(), seed=0)
        out[name] = {"result": result, "metrics": compute_metrics(result.log)}
    return out


def test_straight_driver_intrudes_in_at_least_three_of_four(baseline: dict) -> None:
    intruded = [n for n, r in baseline.items() if r["metrics"].sit > 0]
    assert len(intruded) >= 3, intruded


def test_straight_driver_reaches_the_goal_without_contact(baseline: dict) -> None:
    for name, r in baseline.items():
        m = r["metrics"]
        assert m.success and m.collisions == 0, name
        assert m.nt < 20.0 and m.path_length == pytest.approx(12.0, abs=0.6), name
        assert r["result"].log.samples[0].t == 0.0
        assert len(r["result"].log.samples) == r["result"].steps + 1


def test_whole_footprint_inside_the_ladder_zone(baseline: dict) -> None:
    # The design's sanity anchor: 0.55 m^2 / 3.24 m^2 = 16.97 %.
    assert baseline["wiping-glass-wall"]["metrics"].max_sir == pytest.approx(16.97, abs=0.05)


def test_straight_driver_stops_short_of_a_wall_and_waits() -> None:
    doc = corridor(walls=[*corridor()["walls"], {"from": [5.0, -2.0], "to": [5.0, 2.0]}])
    sim = Simulator(parse_scenario(doc), {**NO_CAMERA, "time_limit": 20.0}, seed=0)
    result = run_episode(sim, DRIVERS.build("straight"), seed=0)
    assert result.collisions == 0 and not result.reached
    front = sim.robot_pose.x + 0.55
    assert 5.0 - 0.6 < front < 5.0 - 0.2  # about stop_distance (0.4 m) short
    assert abs(sim.robot_pose.y) < 0.01


def test_straight_driver_waits_for_a_person_standing_in_the_way() -> None:
    doc = corridor(people=[{"id": 1, "activity": "standing", "position": [4.0, 0.1],
                            "heading_deg": 180}])  # fmt: skip
    sim = Simulator(parse_scenario(doc), {**NO_CAMERA, "time_limit": 15.0}, seed=0)
    result = run_episode(sim, StraightDriver(StraightOptions(use_truth=False)), seed=0)
    m = compute_metrics(result.log)
    assert m.collisions == 0 and not m.success
    assert 0.2 < m.min_gap < 0.6


class RouteDriver:
    """Follows a list of waypoints (a test fixture for "the socially right way round")."""

    name = "route"

    def __init__(self, waypoints: list[tuple[float, float]]) -> None:
        self.waypoints = waypoints
        self.k = 0

    def reset(self) -> None:
        self.k = 0

    def __call__(self, frame, sim):  # type: ignore[no-untyped-def]
        pose = sim.robot_pose
        while self.k < len(self.waypoints) - 1 and pose.distance_to(self.waypoints[self.k]) < 0.6:
            self.k += 1
        tx, ty = self.waypoints[self.k]
        err = math.atan2(ty - pose.y, tx - pose.x) - pose.theta
        err = (err + math.pi) % (2 * math.pi) - math.pi
        return VelocityCommand(0.8 * max(math.cos(err), 0.0), max(-1.0, min(1.0, 2.0 * err)))


SOCIAL_ROUTES = {
    "wiping-glass-wall": [(3.0, -1.2), (9.0, -1.2), (12.0, 0.0)],  # wide of the fall zone
    "walking-talk": [(3.0, 1.8), (11.0, 1.8), (12.0, 0.0)],  # around the talkers
    "photography": [(4.0, -2.6), (10.0, -2.6), (12.0, 0.0)],  # behind the photographer
    "queuing": [(4.0, -2.4), (10.0, -2.4), (12.0, 0.0)],  # round the end of the queue
}


@pytest.mark.parametrize("name", sorted(SOCIAL_ROUTES))
def test_the_socially_right_way_round_is_passable(name: str) -> None:
    result = run_episode(Simulator(name, NO_CAMERA), RouteDriver(SOCIAL_ROUTES[name]), seed=0)
    m = compute_metrics(result.log)
    assert m.success and m.collisions == 0
    assert m.sit == 0.0 and m.max_sir == 0.0
