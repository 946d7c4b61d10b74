"""The "sensors" perception on the simulator's own frames (renderer, LiDAR, odometry)."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.perception import PERCEPTION
from navcore.types import VelocityCommand

world = pytest.importorskip("navcore.world")


@pytest.mark.parametrize("scenario", ["walking-talk", "wiping-glass-wall"])
def test_tracks_the_scenario_people_from_simulated_sensors(scenario):
    sim = world.Simulator(world.load_scenario(scenario), seed=0)
    frame, _ = sim.reset(seed=0)
    est = PERCEPTION.build({"plugin": "sensors"}, seed=0)
    errors, ids = [], set()
    for _ in range(30):  # 3 s at 10 Hz, camera at 5 Hz
        states = est.update(frame)
        people = frame.truth.people
        for s in states:
            assert s.position.shape == (2,) and s.velocity.shape == (2,)
            assert s.history.shape[0] == s.history_stamps.shape[0] >= 1
            ids.add(s.id)
            errors.append(min(np.hypot(*(s.position - p.position)) for p in people))
        frame, *_ = sim.step(VelocityCommand(0.4, 0.0))
    assert errors and np.sqrt(np.mean(np.square(errors))) < 0.15
    assert len(ids) <= len(frame.truth.people)  # no spurious or switched tracks
    if scenario == "wiping-glass-wall":  # the person up the ladder is registered higher
        (up,) = [p for p in frame.truth.people if p.elevation > 0.3]
        (s_up,) = [s for s in states if np.hypot(*(s.position - up.position)) < 0.3]
        assert s_up.z > up.elevation + 0.5 > 1.0
