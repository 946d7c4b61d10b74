"""The Gymnasium-style contract, over every shipped scenario, and the simulator's helpers."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.errors import ConfigError
from navcore.metrics.episode import EpisodeLog
from navcore.types import GroundTruth, SensorFrame, VelocityCommand
from navcore.world import SimConfig, Simulator, scenario_names

WOBBLE = [VelocityCommand(0.6, 0.3 * np.sin(0.2 * k)) for k in range(30)]


def rollout(name: str, seed: int) -> list[tuple[SensorFrame, float, bool, bool, dict]]:
    sim = Simulator(name, {"camera_rate": 2.0}, seed=seed)
    sim.reset(seed=seed)
    return [sim.step(cmd) for cmd in WOBBLE]


@pytest.mark.parametrize("name", scenario_names())
def test_contract_and_determinism(name: str) -> None:
    sim = Simulator(name, {"camera_rate": 2.0}, seed=7)
    frame, info = sim.reset(seed=7)
    assert isinstance(frame, SensorFrame) and frame.image is not None
    assert {"time", "collision", "collisions", "reached", "truth"} <= set(info)
    assert isinstance(info["truth"], GroundTruth) and frame.truth is info["truth"]
    assert frame.points.dtype == np.float32 and frame.points.shape[1] == 3
    assert frame.T_robot_lidar.shape == (4, 4)
    a, b = rollout(name, 7), rollout(name, 7)
    for (fa, ra, ta, tra, ia), (fb, rb, tb, trb, ib) in zip(a, b, strict=True):
        assert np.array_equal(fa.points, fb.points)
        assert fa.odom == fb.odom and ra == rb and (ta, tra) == (tb, trb)
        assert (fa.image is None) == (fb.image is None)
        if fa.image is not None:
            assert np.array_equal(fa.image, fb.image)
        pa = np.array([p.position for p in ia["truth"].people])
        pb = np.array([p.position for p in ib["truth"].people])
        assert np.array_equal(pa, pb)
    # Camera at 2 Hz with dt 0.1 s: every fifth step.
    assert [f.image is not None for f, *_ in a[:10]] == [False] * 4 + [True] + [False] * 4 + [True]
    assert a[-1][4]["time"] == pytest.approx(3.0)
    c = rollout(name, 8)
    assert not np.array_equal(a[-1][0].points, c[-1][0].points)  # another seed, other noise


def test_reset_reseeds_and_accepts_start_and_goal() -> None:
    sim = Simulator("queuing", {"camera_rate": 0.0}, seed=1)
    f1, _ = sim.reset(seed=5)
    sim.step(VelocityCommand(0.5, 0.0))
    f2, _ = sim.reset(seed=5)
    assert np.array_equal(f1.points, f2.points) and sim.time == 0.0
    f3, _ = sim.reset(options={"start": (1.0, -2.0, 0.5), "goal": (3.0, 3.0)})
    assert (f3.odom.x, f3.odom.y, f3.odom.theta) == (1.0, -2.0, 0.5)
    assert sim.goal == pytest.approx([3.0, 3.0])
    with pytest.raises(ConfigError, match="unknown reset option"):
        sim.reset(options={"speed": 2})


def test_reaching_the_goal_terminates_and_the_time_limit_truncates() -> None:
    sim = Simulator("photography", {"camera_rate": 0.0, "time_limit": 2.0}, seed=0)
    sim.reset(options={"goal": (1.2, 0.0)})
    _, reward, terminated, truncated, info = sim.step(VelocityCommand(0.8, 0.0))
    assert reward > 0 and not terminated and not info["reached"]
    while not (terminated or truncated):
        _, _, terminated, truncated, info = sim.step(VelocityCommand(0.8, 0.0))
    assert terminated and not truncated and info["reached"]
    assert sim.distance_to_goal() <= 0.5
    sim.reset()
    ends = [sim.step(VelocityCommand(0.0, 0.5))[2:4] for _ in range(20)]
    assert ends[-1] == (False, True) and not any(tr for _, tr in ends[:-1])
    assert sim.time == pytest.approx(2.0)


def test_static_queries_and_episode_records() -> None:
    sim = Simulator("queuing", SimConfig(camera_rate=0.0), seed=0)
    x0, x1, y0, y1 = sim.bounds
    assert x0 < -2.9 and x1 > 16.9 and y0 < -3.9 and y1 > 3.4
    segs = sim.static_segments()
    assert segs.shape[1:] == (2, 2) and len(segs) == 4 + 4 * 2  # walls + two props' outlines
    assert sim.is_free(np.array([3.0, 0.0]), 0.5)
    assert not sim.is_free(np.array([7.0, 3.0]), 0.1)  # inside the vending machine
    assert not sim.is_free(np.array([3.0, 3.3]), 0.5)  # too near the north wall
    header = sim.episode_header(method="straight")
    assert header.scenario == "queuing" and header.goal == (12.0, 0.0) and header.dt == 0.1
    log = EpisodeLog(header, [sim.episode_sample()])
    sim.step(VelocityCommand(0.5, 0.0))
    s = sim.episode_sample()
    log.append(s)
    assert s.t == pytest.approx(0.1) and len(s.people) == 6 and s.zones[0].id == "queue"
    assert s.velocity[0] == pytest.approx(0.1)


def test_config_from_mapping_checks_names_and_types() -> None:
    cfg = SimConfig.from_mapping({"dt": 0.05, "robot": {"holonomic": True, "max_speed": 1}})
    assert cfg.dt == 0.05 and cfg.robot.holonomic and cfg.robot.max_speed == 1.0
    with pytest.raises(ConfigError, match="unknown"):
        SimConfig.from_mapping({"lidar": {"beams32": 32}})
    with pytest.raises(ConfigError, match="unknown parameter"):
        SimConfig.from_mapping({"speed": 1})
    with pytest.raises(ConfigError):
        SimConfig.from_mapping({"robot": {"holonomic": "yes"}})


def test_constructor_seed_and_reset_seed_give_the_same_episode() -> None:
    a = Simulator("walking-talk", {"camera_rate": 0.0}, seed=4)
    fa, _ = a.reset()
    b = Simulator("walking-talk", {"camera_rate": 0.0})
    fb, _ = b.reset(seed=4)
    assert np.array_equal(fa.points, fb.points)
    for _ in range(5):
        sa, sb = a.step(VelocityCommand(0.5, 0.1))[0], b.step(VelocityCommand(0.5, 0.1))[0]
        assert np.array_equal(sa.points, sb.points) and sa.odom == sb.odom
