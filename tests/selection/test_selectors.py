"""The built-in selectors on small hand-built situations, and the registry contract."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navcore.errors import ConfigError, SelectorUnavailable
from navcore.geometry import rectangle_polygon
from navcore.selection import (
    SELECTORS,
    OracleSelector,
    ShortestSelector,
    SocialOptions,
    SocialSelector,
    infer_zones,
)
from navcore.types import GroundTruth, Pose2D, Selection, SocialZone, TruePerson

from .scenes import DOWN, UP, candidate, candidates, person, request


def test_registry_names_and_options_are_checked() -> None:
    assert {"vlm", "shortest", "social", "oracle"} <= set(SELECTORS.names())
    social = SELECTORS.build({"plugin": "social", "zone_weight": 5, "raised_z": 1.8})
    assert isinstance(social, SocialSelector) and social.options.zone_weight == 5.0
    with pytest.raises(ConfigError, match="unknown parameter"):
        SELECTORS.build({"plugin": "social", "zone_wieght": 5})
    with pytest.raises(ConfigError, match="shortest"):
        SELECTORS.build({"plugin": "shortest", "anything": 1})


def truth_with_zone(polygon: np.ndarray, people: tuple[TruePerson, ...] = ()) -> GroundTruth:
    return GroundTruth(
        robot=Pose2D(0.0, 0.0, 0.0),
        people=people,
        zones=(SocialZone("z1", "conversation", polygon),),
    )


@pytest.mark.parametrize("name", ["shortest", "social", "oracle"])
def test_every_builtin_selector_returns_a_valid_selection(name: str) -> None:
    cands = candidates(2.0, 0.5, -1.0, -2.5)
    rng = np.random.default_rng(3)
    people = [person(i, *rng.uniform([3, -3], [10, 3]), rng.uniform(-3, 3)) for i in range(6)]
    truth = truth_with_zone(rectangle_polygon(6.0, 0.0, 1.0, 1.0))
    req = request(cands, people, truth=truth, stamp=4.2)
    sel = SELECTORS.build(name).select(req)
    assert isinstance(sel, Selection)
    assert 0 <= sel.index < 4 and sel.num_candidates == 4
    assert np.array_equal(sel.path, cands[sel.index].points)
    assert sel.source == "builtin" and sel.selector == name and sel.stamp == 4.2
    assert sel.rationale.startswith(f"Path {sel.index + 1}") or "path" in sel.rationale
    assert len(sel.descriptions) == 4
    with pytest.raises(SelectorUnavailable):
        SELECTORS.build(name).select(request((), people, truth=truth))


def test_shortest_takes_the_shortest_and_the_first_on_ties() -> None:
    cands = candidates(2.0, 0.0, -0.5)
    sel = ShortestSelector().select(request(cands))
    assert sel.index == 1
    assert "Path 2 is the shortest at 12.0 m" in sel.rationale
    tied = (candidate(0, cands[1].points), candidate(1, cands[1].points))
    assert ShortestSelector().select(request(tied)).index == 0


# ---------------------------------------------------------------- social


def facing_pair(facing_a: float, facing_b: float) -> list:
    return [person(1, 6.0, 1.0, facing_a), person(2, 6.0, -1.0, facing_b)]


def test_social_goes_around_two_people_facing_each_other_across_the_path() -> None:
    cands = candidates(2.3, 0.0, -2.3)  # the straight one passes between them
    sel = SocialSelector().select(request(cands, facing_pair(DOWN, UP)))
    assert sel.index in (0, 2)
    assert "conversation between persons 1 and 2" in sel.rationale
    assert "path 2 would cross" in sel.rationale
    assert "passes through the conversation" in sel.descriptions[1]
    assert "keeps out of every social zone" in sel.descriptions[sel.index]


def test_social_reads_facing_people_back_to_back_are_no_conversation() -> None:
    cands = candidates(2.3, 0.0, -2.3)
    sel = SocialSelector().select(request(cands, facing_pair(UP, DOWN)))
    assert sel.index == 1  # nothing between them to protect: the short way, with clearance


def test_social_sees_a_photo_line_of_sight_when_one_facing_is_unknown() -> None:
    # A photographer 4 m from the model, looking at her across the route; the model's
    # facing was not estimated.
    people = [person(1, 6.0, 2.0, DOWN), person(2, 6.0, -2.0, None)]
    zones = infer_zones(people)
    assert [z.kind for z in zones] == ["line-of-sight"]
    cands = candidates(3.2, 0.0, -3.2)
    sel = SocialSelector().select(request(cands, people))
    assert sel.index != 1 and "line of sight" in sel.rationale


def test_social_never_reads_ground_truth() -> None:
    cands = candidates(2.3, 0.0, -2.3)
    people = facing_pair(DOWN, UP)
    misleading = truth_with_zone(rectangle_polygon(6.0, 2.3, 3.0, 3.0))  # on path 1
    a = SocialSelector().select(request(cands, people))
    b = SocialSelector().select(request(cands, people, truth=misleading))
    assert (a.index, a.rationale, a.descriptions) == (b.index, b.rationale, b.descriptions)


def test_social_goes_round_the_end_of_a_queue_across_the_route() -> None:
    # Five people queue toward a vending machine at y = 2.5 (left of the route); the head
    # stands at y = 1.4, the tail at y = -1.8. Path 1 squeezes between head and machine,
    # path 2 cuts through the queue, path 3 goes round its end.
    queue = [person(10 + k, 6.0, 1.4 - 0.8 * k, UP) for k in range(5)]
    zones = infer_zones(queue)
    assert sorted(z.kind for z in zones) == ["queue"] * 4 + ["queue-head"]
    cands = (
        candidate(
            0, np.column_stack([np.linspace(0, 12, 121), 2.2 * np.sin(np.linspace(0, np.pi, 121))])
        ),
        *candidates(0.0, -2.8)[0:2],
    )
    cands = tuple(candidate(i, c.points) for i, c in enumerate(cands))
    sel = SocialSelector().select(request(cands, queue))
    assert sel.index == 2
    assert "queue of persons 10, 11, 12, 13 and 14" in sel.rationale
    assert "paths 1 and 2 would cross" in sel.rationale


def test_people_side_by_side_facing_the_same_way_are_no_queue() -> None:
    row = [person(k, 6.0, 1.6 - 0.8 * k, 0.0) for k in range(5)]  # all facing +x
    assert not [z for z in infer_zones(row) if z.kind.startswith("queue")]


def test_social_gives_a_raised_person_a_wide_berth() -> None:
    cands = candidates(0.0, -1.8)  # straight passes 1.3 m from the person, the other 3.1 m
    on_floor = [person(3, 6.0, 1.3, math.pi, z=1.0)]
    up_ladder = [person(3, 6.0, 1.3, math.pi, z=2.3)]  # registered point well above 1 m
    assert SocialSelector().select(request(cands, on_floor)).index == 0
    sel = SocialSelector().select(request(cands, up_ladder))
    assert sel.index == 1
    assert "fall zone around person 3" in sel.rationale


def test_social_does_not_split_people_walking_together() -> None:
    # Two people walk side by side toward the robot; the straight path would meet them
    # about 4 m ahead, between them.
    together = [
        person(5, 8.0, 0.6, math.pi, velocity=(-0.8, 0.0)),
        person(6, 8.0, -0.6, math.pi, velocity=(-0.8, 0.0)),
    ]
    zones = infer_zones(together)
    assert [z.kind for z in zones] == ["group"]
    assert zones[0].velocity == pytest.approx([-0.8, 0.0])
    cands = tuple(
        candidate(i, p)
        for i, p in enumerate(
            [bump_between(2.2, 1.0, 7.0), bump_between(0.0, 1.0, 7.0), bump_between(-2.2, 1.0, 7.0)]
        )
    )
    sel = SocialSelector().select(request(cands, together))
    assert sel.index != 1 and "walking together" in sel.rationale
    apart = [
        person(5, 8.0, 0.6, math.pi / 2, velocity=(0.0, 0.8)),
        person(6, 8.0, -0.6, -math.pi / 2, velocity=(0.0, -0.8)),
    ]
    assert infer_zones(apart) == ()


def bump_between(offset: float, x0: float, x1: float) -> np.ndarray:
    from .scenes import bump

    return bump(offset, x0, x1)


def test_social_does_not_walk_standing_people_on_their_velocity_noise() -> None:
    cands = candidates(0.0, -1.5)
    still = [person(4, 6.0, 3.6, DOWN)]
    jittery = [person(4, 6.0, 3.6, DOWN, velocity=(0.0, -0.35))]  # a tracker's noise
    walking = [person(4, 6.0, 3.6, DOWN, velocity=(0.0, -0.6))]
    assert SocialSelector().select(request(cands, still)).index == 0
    assert SocialSelector().select(request(cands, jittery)).index == 0
    # Walking toward the route, the person is on the straight path when the robot gets
    # there (6 s, the propagation horizon): the right-hand path keeps clear.
    assert SocialSelector().select(request(cands, walking)).index == 1


def test_social_without_people_takes_the_shortest() -> None:
    cands = candidates(2.0, 0.3, -1.0)
    sel = SocialSelector().select(request(cands))
    assert sel.index == 1 and "nobody is near it" in sel.rationale


def test_social_remembers_a_situation_that_left_the_view() -> None:
    cands = candidates(2.3, 0.0, -2.3)
    social = SocialSelector()
    seen = social.select(request(cands, facing_pair(DOWN, UP), stamp=1.0))
    assert seen.index != 1
    # The photographer is no longer perceived (out of the camera's view): still avoided.
    only_model = [person(2, 6.0, -1.0, UP)]
    later = social.select(request(cands, only_model, stamp=3.0))
    assert later.index != 1 and "conversation between persons 1 and 2" in later.rationale
    assert social.select(request(cands, only_model, stamp=9.0)).index == 1  # forgotten
    social.select(request(cands, facing_pair(DOWN, UP), stamp=10.0))
    assert social.select(request(cands, only_model, stamp=0.5)).index == 1  # a new run
    forgetful = SocialSelector(SocialOptions(memory=0.0))
    forgetful.select(request(cands, facing_pair(DOWN, UP), stamp=1.0))
    assert forgetful.select(request(cands, only_model, stamp=1.5)).index == 1


def test_a_duplicated_track_makes_one_situation() -> None:
    cands = candidates(2.3, 0.0, -2.3)
    people = [*facing_pair(DOWN, UP), person(7, 6.05, 1.02, DOWN)]  # a ghost of person 1
    social = SocialSelector()
    assert len(social.zones(request(cands, people))) == 1
    assert social.select(request(cands, people)).rationale.count("conversation") == 2


def test_social_sticks_with_the_last_choice_between_equals() -> None:
    cands = candidates(1.0, -1.0)  # mirror images: equal cost
    last = SocialSelector().select(request(cands))
    assert last.index == 0
    again = SocialSelector().select(request(cands, recent=(last,)))
    assert again.index == 0
    other = SocialSelector().select(request((cands[1], cands[0]), recent=(last,)))
    assert np.array_equal(other.path, last.path)


# ---------------------------------------------------------------- oracle


def test_oracle_avoids_a_ground_truth_zone_and_needs_truth() -> None:
    cands = candidates(2.0, 0.0, -2.0)
    zone = rectangle_polygon(6.0, 0.0, 1.0, 1.6)  # on the straight path
    sel = OracleSelector().select(request(cands, truth=truth_with_zone(zone)))
    assert sel.index in (0, 2)
    assert "keeps out of every ground-truth social zone" in sel.rationale
    _, inside, _ = OracleSelector().costs(request(cands, truth=truth_with_zone(zone)))
    # Driving straight through: the integral of overlap area along the path is the area of
    # the zone inside the 0.5 m wide swept strip times the 1.1 m footprint length, i.e.
    # 1.0 * 0.5 * 1.1 = 0.55 m^3; divided by the 0.55 m^2 footprint: 1.0 m "inside".
    assert inside[1] == pytest.approx(1.0, abs=0.02)
    assert inside[0] == 0.0 and inside[2] == 0.0
    with pytest.raises(SelectorUnavailable, match="ground truth"):
        OracleSelector().select(request(cands))


def test_oracle_propagates_a_zone_that_moves_with_its_people() -> None:
    cands = candidates(2.0, 0.0)
    zone = rectangle_polygon(6.0, 0.0, 1.0, 1.2)

    def walkers(vy: float) -> tuple[TruePerson, ...]:
        return tuple(
            TruePerson(i, np.array([6.0, y]), np.array([0.0, vy]), 0.0, "talking", "g")
            for i, y in enumerate((0.5, -0.5))
        )

    standing = OracleSelector().select(request(cands, truth=truth_with_zone(zone, walkers(0.0))))
    assert standing.index == 0
    # Walking away to the right at 1 m/s: gone from the straight path when the robot gets
    # there (7.5 s at 0.8 m/s).
    leaving = OracleSelector().select(request(cands, truth=truth_with_zone(zone, walkers(-1.0))))
    assert leaving.index == 1


def test_batched_zone_depths_match_the_geometry_helpers() -> None:
    from navcore.geometry import (
        point_polygon_distance,
        point_segment_distance,
        points_in_polygon,
        polygon_edges,
    )
    from navcore.selection.social import _zone_depths

    rng = np.random.default_rng(7)
    polys = [
        rectangle_polygon(*rng.uniform(-3, 3, 2), *rng.uniform(0.3, 3, 2), rng.uniform(-3, 3))
        for _ in range(5)
    ]
    polys.append(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.5], [0.0, 2.0]]))  # concave
    pts = rng.uniform(-5, 5, (400, 2))
    got = _zone_depths(pts, polys)
    for z, poly in enumerate(polys):
        boundary = point_segment_distance(pts, polygon_edges(poly)).min(axis=1)
        inside = points_in_polygon(pts, poly)
        assert np.allclose(got[:, z], np.where(inside, -boundary, boundary))
        assert np.allclose(np.maximum(got[:, z], 0), point_polygon_distance(pts, poly))


@pytest.mark.parametrize("seed", range(4))
def test_paths_sampled_together_equal_each_path_on_its_own(seed: int) -> None:
    # sample_paths works on all paths' segments at once; each path's samples are those of
    # the plain per-path computation, to the bit (a one-point path has zero samples data).
    from navcore.geometry import resample_polyline
    from navcore.selection.sweep import sample_paths

    rng = np.random.default_rng(seed)
    paths = [np.cumsum(rng.normal(0.0, 1.0, (int(rng.integers(2, 30)), 2)), axis=0)]
    paths += [np.zeros((3, 2)), np.cumsum(rng.normal(0.0, 1.0, (12, 2)), axis=0)]
    for p, got in zip(paths, sample_paths(paths, 0.2), strict=True):
        q = resample_polyline(p, 0.2)
        np.testing.assert_array_equal(got.xy, q)
        if len(q) < 2:
            assert not got.s.any() and not got.ds.any()
            continue
        seg = np.diff(q, axis=0)
        seg_len = np.linalg.norm(seg, axis=1)
        heading = np.arctan2(seg[:, 1], seg[:, 0])
        ds = np.zeros(len(q))
        ds[:-1] += seg_len / 2.0
        ds[1:] += seg_len / 2.0
        np.testing.assert_array_equal(got.s, np.concatenate([[0.0], np.cumsum(seg_len)]))
        np.testing.assert_array_equal(got.heading, np.append(heading, heading[-1]))
        np.testing.assert_array_equal(got.ds, ds)
