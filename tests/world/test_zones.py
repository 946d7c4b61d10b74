"""Social zones: sizes as the design gives them, and zones that follow their people."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navcore.geometry import polygon_area, signed_area
from navcore.types import VelocityCommand
from navcore.world import Simulator, load_scenario, parse_scenario
from navcore.world.zones import band_polygon
from tests.world.conftest import corridor

# Zone areas implied by the paper's Max SIR values (design card, "Metrics").
AREAS = {"wiping-glass-wall": 3.24, "walking-talk": 1.25, "photography": 2.0, "queuing": 2.6}


@pytest.mark.parametrize("name", sorted(AREAS))
def test_zone_area_matches_the_design(name: str) -> None:
    sim = Simulator(load_scenario(name), {"camera_rate": 0.0}, seed=0)
    (zone,) = sim.truth().zones
    assert polygon_area(zone.polygon) == pytest.approx(AREAS[name], rel=0.03)
    assert signed_area(zone.polygon) > 0  # counter-clockwise


def test_ladder_zone_is_a_1_8_m_square_on_the_route() -> None:
    (zone,) = Simulator("wiping-glass-wall", {"camera_rate": 0.0}).truth().zones
    lo, hi = zone.polygon.min(axis=0), zone.polygon.max(axis=0)
    assert hi - lo == pytest.approx([1.8, 1.8])
    # The straight route (y = 0, the footprint spans +-0.25 m) lies wholly inside it.
    assert lo[1] < -0.25 and hi[1] > 0.25


def test_band_polygon_has_the_width_and_follows_bends() -> None:
    straight = band_polygon(np.array([[0.0, 0.0], [4.0, 0.0]]), 0.6, extend=0.5)
    assert polygon_area(straight) == pytest.approx(5.0 * 0.6)
    bent = band_polygon(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]), 0.5)
    # A mitred L: each leg's centre line is 2 m long, the strip 0.5 m wide.
    assert polygon_area(bent) == pytest.approx(4 * 0.5, rel=1e-6)


def test_conversation_zone_moves_with_the_talkers() -> None:
    sim = Simulator("walking-talk", {"camera_rate": 0.0}, seed=0)
    z0 = sim.truth().zones[0].polygon.mean(axis=0)
    for _ in range(20):
        sim.step(VelocityCommand.stop())
    z1 = sim.truth().zones[0].polygon.mean(axis=0)
    pair = [p.position for p in sim.truth().people if p.group == "talkers"]
    assert z1[0] < z0[0] - 1.0  # they walk toward -x at 0.7 m/s
    assert z1 == pytest.approx(np.mean(pair, axis=0), abs=1e-9)


def test_attached_zone_turns_with_its_person() -> None:
    doc = corridor(
        people=[{"id": 1, "activity": "walking", "position": [2, 0], "waypoints": [[2, 3]],
                 "speed": 1.0}],
        zones=[{"id": "front", "kind": "personal", "attach":
                {"person": 1, "polygon": [[0.2, -0.3], [1.2, -0.3], [1.2, 0.3], [0.2, 0.3]]}}],
    )  # fmt: skip
    sim = Simulator(parse_scenario(doc), {"camera_rate": 0.0}, seed=0)
    c = sim.truth().zones[0].polygon.mean(axis=0)
    # Walking toward +y: the zone is 0.7 m ahead of them, along +y.
    assert c == pytest.approx([2.0, 0.7], abs=1e-6)
    assert math.isclose(polygon_area(sim.truth().zones[0].polygon), 0.6)
