"""Hand-computed cases for the social metrics (definitions in navcore/metrics/social.py)."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest

from navcore.geometry import rectangle_polygon
from navcore.metrics import (
    EpisodeHeader,
    EpisodeLog,
    EpisodeMetrics,
    EpisodeSample,
    RunningMetrics,
    compute_metrics,
)
from navcore.metrics.episode import read_jsonl, write_jsonl
from navcore.metrics.social import NO_PERSON_GAP, person_gaps
from navcore.types import SocialZone

FAR_GOAL = (50.0, 0.0)


def header(goal: tuple[float, float] = FAR_GOAL, **kw: object) -> EpisodeHeader:
    return EpisodeHeader(scenario="test", goal=goal, dt=0.1, **kw)  # type: ignore[arg-type]


def one_sample_log(
    robot: tuple[float, float, float] = (0.0, 0.0, 0.0),
    people: list[tuple[float, float]] | None = None,
    zones: tuple[SocialZone, ...] = (),
) -> EpisodeLog:
    p = np.array(people or [], dtype=float).reshape(-1, 2)
    s = EpisodeSample(t=0.1, robot=robot, people_ids=tuple(range(len(p))), people=p, zones=zones)
    return EpisodeLog(header(), [s])


def square_zone(cx: float, cy: float, size: float, zid: str = "z") -> SocialZone:
    return SocialZone(zid, "fall-zone", rectangle_polygon(cx, cy, size, size))


def test_as_dict_has_exactly_the_agreed_keys():
    m = compute_metrics(one_sample_log())
    assert set(m.as_dict()) == {
        "nt", "psv", "tfp", "sit", "max_sir", "success", "collisions", "path_length", "min_gap"
    }  # fmt: skip


@pytest.mark.parametrize("theta", [0.0, 0.7, -2.0])
def test_footprint_inside_ladder_zone_gives_16_97_percent(theta):
    m = compute_metrics(one_sample_log((5.0, 1.0, theta), zones=(square_zone(5.0, 1.0, 1.8),)))
    assert m.max_sir == pytest.approx(0.55 / 3.24 * 100.0, rel=1e-9)
    assert math.floor(m.max_sir * 100) / 100 == 16.97
    assert m.sit == pytest.approx(0.1)


def test_half_footprint_in_zone_halves_sir():
    # zone covers x >= 0 only: half the footprint (0.275 m^2) of a 2 x 2 zone
    zone = SocialZone("z", "queue", rectangle_polygon(1.0, 0.0, 2.0, 2.0))
    m = compute_metrics(one_sample_log((0.0, 0.0, 0.0), zones=(zone,)))
    assert m.max_sir == pytest.approx(0.275 / 4.0 * 100.0)


@pytest.mark.parametrize(
    ("person", "counts"),
    [
        ((2.9, 0.0), True),
        ((3.1, 0.0), False),
        ((2.9 * math.cos(math.radians(20)), 2.9 * math.sin(math.radians(20))), False),
        ((2.9 * math.cos(math.radians(-20)), 2.9 * math.sin(math.radians(-20))), False),
        ((2.9 * math.cos(math.radians(14)), 2.9 * math.sin(math.radians(14))), True),
        ((-2.0, 0.0), False),
    ],
)
def test_tfp_cone(person, counts):
    m = compute_metrics(one_sample_log((0.0, 0.0, 0.0), [person]))
    assert m.tfp == pytest.approx(0.1 if counts else 0.0)


def test_tfp_follows_heading():
    assert compute_metrics(one_sample_log((1.0, 1.0, math.pi / 2), [(1.0, 3.9)])).tfp > 0
    assert compute_metrics(one_sample_log((1.0, 1.0, math.pi / 2), [(3.9, 1.0)])).tfp == 0


def test_footprint_grazing_a_zone_counts_for_sit():
    # the footprint's front edge is at x = 0.55; the zone starts 1 cm before it
    graze = SocialZone("z", "fall-zone", np.array([[0.54, -1], [2.0, -1], [2.0, 1], [0.54, 1]]))
    m = compute_metrics(one_sample_log((0.0, 0.0, 0.0), zones=(graze,)))
    assert m.sit == pytest.approx(0.1)
    assert m.max_sir == pytest.approx(0.01 * 0.5 / (1.46 * 2.0) * 100.0)
    clear = SocialZone("z", "fall-zone", np.array([[0.56, -1], [2.0, -1], [2.0, 1], [0.56, 1]]))
    m = compute_metrics(one_sample_log((0.0, 0.0, 0.0), zones=(clear,)))
    assert m.sit == 0.0 and m.max_sir == 0.0


def test_non_convex_zone_overlap():
    # an L-shaped zone; the footprint (heading +y at (0.5, 0.5)) lies in its corner square
    ell = np.array([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]], dtype=float)
    zone = SocialZone("l", "queue", ell)
    m = compute_metrics(one_sample_log((0.5, 0.6, math.pi / 2), zones=(zone,)))
    # footprint y in [0.05, 1.15], x in [0.25, 0.75]: all inside the L (x < 1)
    assert m.max_sir == pytest.approx(0.55 / 5.0 * 100.0)


def test_gap_geometry_by_hand():
    gap, dist, bearing = person_gaps(
        np.array([0.0, 0.0, math.pi / 2]),
        np.array([[0.0, 1.0], [1.0, 0.0], [0.85, 0.95], [0.1, 0.1]]),
        length=1.1,
        width=0.5,
        radius=0.2,
    )
    # along the heading: 1.0 - 0.55 - 0.2; sideways: 1.0 - 0.25 - 0.2; off the corner
    # (0.25, 0.55) by (0.6, 0.4)... and a person inside the footprint: -0.2
    assert gap == pytest.approx([0.25, 0.55, math.hypot(0.6, 0.4) - 0.2, -0.2])
    assert dist[0] == pytest.approx(1.0) and bearing[0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(("gap", "violates"), [(0.249, True), (0.251, False), (0.0, True)])
def test_psv_boundary(gap, violates):
    m = compute_metrics(one_sample_log((0.0, 0.0, 0.0), [(0.55 + 0.2 + gap, 0.0)]))
    assert m.psv == pytest.approx(0.1 if violates else 0.0)
    assert m.min_gap == pytest.approx(gap)


def straight_run(step: float, n: int, goal: tuple[float, float]) -> EpisodeLog:
    samples = [EpisodeSample(t=0.1 * k, robot=(step * k, 0.0, 0.0)) for k in range(n)]
    return EpisodeLog(header(goal), samples)


def test_nt_on_success_stops_the_episode():
    # x = 0.3 k; within 0.5 m of x = 5.05 from x = 4.8 (k = 16, t = 1.6 s) on
    m = compute_metrics(straight_run(0.3, 40, (5.05, 0.0)))
    assert m.success
    assert m.nt == pytest.approx(1.6)
    assert m.path_length == pytest.approx(4.8)  # the samples after arrival do not count


def test_nt_on_timeout_is_the_limit():
    m = compute_metrics(straight_run(0.0, 1000, (5.0, 0.0)))  # t up to 99.9 s, never arrives
    assert not m.success and m.nt == 90.0
    log = straight_run(0.01, 2000, (12.0, 0.0))  # arrives at x = 11.5, t = 115 s: too late
    m = compute_metrics(log)
    assert not m.success and m.nt == 90.0
    assert m.path_length == pytest.approx(9.0)  # window ends at t = 90 s


def test_log_ending_early_is_not_a_success():
    m = compute_metrics(straight_run(0.1, 10, (5.0, 0.0)))
    assert not m.success and m.nt == 90.0


def test_collision_events_are_rising_edges():
    inside, clear = (0.3, 0.0), (3.0, 3.0)
    pattern = [clear, inside, inside, clear, clear, inside, clear, clear, clear, inside]
    flags = [False, False, True, False, False, False, False, True, True, True]
    samples = [
        EpisodeSample(
            t=0.1 * k, robot=(0.0, 0.0, 0.0), people_ids=(1,), people=np.array([p]), collision=f
        )
        for k, (p, f) in enumerate(zip(pattern, flags, strict=True))
    ]
    # contact = [0 1 1 0 0 1 0 1 1 1]: events at 1, 5 and 7
    assert compute_metrics(EpisodeLog(header(), samples)).collisions == 3


def test_min_gap_with_nobody_is_finite_and_json_safe():
    m = compute_metrics(straight_run(0.1, 5, FAR_GOAL))
    assert m.min_gap == NO_PERSON_GAP
    json.dumps(m.as_dict(), allow_nan=False)


def test_empty_log():
    m = compute_metrics(EpisodeLog(header()))
    assert m == EpisodeMetrics(90.0, 0.0, 0.0, 0.0, 0.0, False, 0, 0.0, NO_PERSON_GAP)


def random_episode(seed: int, n: int = 150) -> EpisodeLog:
    """A robot wandering towards a goal among people who come and go, a moving zone."""
    rng = np.random.default_rng(seed)
    xy, theta = np.zeros(2), 0.0
    samples = []
    for k in range(n):
        theta += rng.normal(0, 0.2)
        xy = xy + 0.08 * np.array([math.cos(theta), math.sin(theta)]) + [0.02, 0.0]
        m = int(rng.integers(0, 4))
        people = xy + rng.normal(0, 1.2, (m, 2))
        zone = square_zone(1.5 + 0.01 * k, rng.normal(0, 0.3), 1.2, "q")
        samples.append(
            EpisodeSample(
                t=round(0.1 * (k + 1), 6),
                robot=(round(float(xy[0]), 6), round(float(xy[1]), 6), round(theta, 6)),
                people_ids=tuple(range(m)),
                people=np.round(people, 5),
                people_velocity=np.zeros((m, 2)),
                zones=(SocialZone("q", "queue", np.round(zone.polygon, 5)),),
                collision=bool(rng.random() < 0.03),
            )
        )
    return EpisodeLog(header((4.0, 0.0)), samples)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_running_metrics_equal_batch_on_every_prefix(seed):
    log = random_episode(seed)
    running = RunningMetrics(log.header)
    for k, s in enumerate(log.samples):
        live = running.update(s)
        assert live == compute_metrics(EpisodeLog(log.header, log.samples[: k + 1])), k
    final = compute_metrics(log)
    assert final.psv > 0 or final.tfp > 0  # the scene does exercise the metrics


def test_jsonl_round_trip_gives_the_same_metrics():
    log = random_episode(7)
    buf = io.StringIO()
    write_jsonl(log, buf)
    back = read_jsonl(io.StringIO(buf.getvalue()).readlines())
    assert len(back.samples) == len(log.samples)
    assert compute_metrics(back) == compute_metrics(log)


def test_jsonl_file_round_trip(tmp_path):
    log = one_sample_log((5.0, 1.0, 0.3), [(6.0, 1.2)], (square_zone(5.0, 1.0, 1.8),))
    back = EpisodeLog.read(log.write(tmp_path / "ep.jsonl"))
    # the log stores 5-6 decimals, so metrics of unrounded input agree to that precision
    assert compute_metrics(back).as_dict() == pytest.approx(compute_metrics(log).as_dict(), 1e-6)
