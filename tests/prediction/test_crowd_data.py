"""The training-crowd generator (navcore/world/crowd.py) and the training windows cut from it."""

from __future__ import annotations

import numpy as np

from navcore.prediction.dataset import episode_windows
from navcore.prediction.features import EGO_DIM, MAX_NEIGHBOURS, NEIGHBOUR_DIM
from navcore.world.crowd import COMPANION, WALKER, CrowdOptions, generate_episode

SHORT = CrowdOptions(duration=12.0)


def test_same_seed_same_episode() -> None:
    a, b, c = generate_episode(7, SHORT), generate_episode(7, SHORT), generate_episode(8, SHORT)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert a.positions.shape[0] == 120 and a.positions.shape[2] == 2
    assert a.positions.shape != c.positions.shape or not np.array_equal(a.positions, c.positions)


def test_groups_walk_together_and_walkers_stop_sometimes() -> None:
    opts = CrowdOptions(duration=20.0, groups=(1, 1), group_size=(2, 2), stop_rate=0.2)
    ep = generate_episode(3, opts)
    g = np.array(ep.groups)
    members = np.flatnonzero(g == 0)
    assert len(members) == 2 and ep.roles[members[1]] == COMPANION
    gap = np.hypot(*(ep.positions[:, members[0]] - ep.positions[:, members[1]]).T)
    assert np.median(gap) < 1.1
    walkers = [i for i, r in enumerate(ep.roles) if r == WALKER]
    speed = np.hypot(*ep.velocities[:, walkers].transpose(2, 0, 1))
    assert (speed < 0.1).any() and (speed > 0.5).any()


def test_people_keep_clear_of_the_robot() -> None:
    close = []
    for seed in range(6):
        ep = generate_episode(seed, CrowdOptions(duration=20.0, robot_prob=1.0))
        assert ep.robot_positions is not None
        d = np.hypot(*(ep.positions - ep.robot_positions[:, None]).transpose(2, 0, 1))
        close.append((d < 0.6).mean())
    assert max(close) < 0.01


def test_windows_have_the_model_shapes() -> None:
    ep = generate_episode(1, SHORT)
    w = episode_windows(ep, rng=np.random.default_rng(0), short_track_prob=0.5, noise_std=0.02)
    n = len(w)
    assert n > 0
    assert w.ego.shape == (n, EGO_DIM) and w.neighbours.shape == (n, MAX_NEIGHBOURS, NEIGHBOUR_DIM)
    assert w.future.shape == (n, 6, 2) and np.isfinite(w.future).all()
