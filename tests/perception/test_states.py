from __future__ import annotations

import math

import numpy as np
import pytest

from navcore.perception.states import HumanStateBuilder, StateOptions, TrackHistory


def walk(builder, tid, p0, v, times, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    for t in times:
        p = np.array([*(np.asarray(p0) + np.asarray(v) * t), 1.0])
        p[:2] += rng.normal(0, noise, 2)
        builder.observe(tid, t, p)


def test_new_track_is_pseudo_static_then_dynamic_with_the_right_velocity():
    b = HumanStateBuilder()
    b.observe(1, 0.0, np.array([2.0, 1.0, 1.0]))
    (s,) = b.states(0.0)
    assert not s.dynamic and np.allclose(s.velocity, 0.0) and np.allclose(s.position, [2, 1])
    assert s.history.shape == (1, 2)
    walk(b, 1, [2.0, 1.0], [1.2, -0.4], np.arange(1, 11) * 0.2, noise=0.03)
    (s,) = b.states(2.0)
    assert s.dynamic
    assert np.linalg.norm(s.velocity - [1.2, -0.4]) < 0.15
    assert np.linalg.norm(s.position - [2 + 2.4, 1 - 0.8]) < 0.05
    assert s.history.shape[0] == len(s.history_stamps) and s.history_stamps[-1] == 2.0
    assert np.all(np.diff(s.history_stamps) > 0)


def test_id_switch_does_not_produce_a_velocity_spike():
    """Track 1 follows A (walking), then suddenly B, 2 m away: the history restarts."""
    b = HumanStateBuilder()
    times = np.arange(0, 12) * 0.2
    speeds = []
    for t in times:
        on_b = t >= 1.2
        p = np.array([5.0, 2.0 + 0.1 * t, 1.0]) if on_b else np.array([1.0 + 1.0 * t, 0.0, 1.0])
        b.observe(1, float(t), p)
        for tick in (t, t + 0.1):  # states at the 10 Hz tick rate
            (s,) = b.states(float(tick))
            speeds.append(s.speed)
            if on_b and t >= 1.4:
                assert np.hypot(*(s.position - p[:2])) < 0.2  # follows B once confirmed
    assert max(speeds) < 1.3  # A walks at 1 m/s; a naive fit would see ~10 m/s
    assert b.tracks[1].restarts == 1
    (s,) = b.states(float(times[-1]))
    assert np.linalg.norm(s.velocity - [0.0, 0.1]) < 0.1


def test_single_outlier_is_dropped_without_restart():
    b = HumanStateBuilder()
    for k in range(10):
        t = 0.2 * k
        p = [1.0 + 0.5 * t, 0.0, 1.0]
        if k == 6:
            p = [4.0, 0.0, 1.0]  # the wall behind, once
        assert b.observe(1, t, np.array(p)) == (k != 6)
    (s,) = b.states(1.8)
    assert b.tracks[1].restarts == 0
    assert np.linalg.norm(s.velocity - [0.5, 0.0]) < 0.05


def test_restart_at_once_when_jumps_are_not_confirmed():
    h = TrackHistory(StateOptions(confirm_jumps=False))
    for k in range(5):
        h.add(0.2 * k, np.array([0.2 * k, 0.0, 1.0]))
    assert h.add(1.0, np.array([5.0, 0.0, 1.0]))
    s = h.state(7, 1.0)
    assert s is not None and not s.dynamic and np.allclose(s.position, [5, 0])


def test_propagation_between_observations_and_hold_time():
    b = HumanStateBuilder(StateOptions(hold_time=1.0))
    walk(b, 3, [0.0, 0.0], [1.0, 0.0], np.arange(6) * 0.2)
    (s,) = b.states(1.1)
    assert math.isclose(s.position[0], 1.1, abs_tol=1e-6)
    assert s.stamp == 1.0  # the latest observation
    (s_later,) = b.states(1.8)
    assert s_later.position_std > s.position_std
    assert b.states(2.01) == ()


def test_facing_is_fused_with_shrinking_uncertainty_and_wraps():
    b = HumanStateBuilder()
    rng = np.random.default_rng(2)
    for k in range(10):
        z = math.pi - 0.05 + rng.normal(0, 0.2)  # around +-pi: must not average to 0
        b.observe(1, 0.2 * k, np.array([1.0, 0.0, 1.0]), facing=z, facing_std=0.3)
    (s,) = b.states(1.8)
    assert (
        s.facing is not None and abs(math.remainder(s.facing - (math.pi - 0.05), 2 * math.pi)) < 0.2
    )
    assert s.facing_std < 0.3


def test_stale_observations_are_ignored_and_forget_drops_tracks():
    b = HumanStateBuilder()
    assert b.observe(1, 1.0, np.array([0.0, 0.0, 1.0]))
    assert not b.observe(1, 0.5, np.array([0.0, 0.0, 1.0]))
    b.observe(2, 1.0, np.array([3.0, 0.0, 1.0]))
    b.forget({2})
    assert [s.id for s in b.states(1.0)] == [2]


def test_options_validation():
    with pytest.raises(ValueError):
        StateOptions(min_velocity_points=1)


def test_pseudo_static_track_is_held_shorter_than_a_dynamic_one():
    b = HumanStateBuilder(StateOptions(hold_time=1.0, hold_time_static=0.5))
    b.observe(1, 0.0, np.array([1.0, 0.0, 1.0]))
    walk(b, 2, [3.0, 0.0], [1.0, 0.0], np.arange(6) * 0.2)
    assert [s.id for s in b.states(0.4)] == [1, 2]
    assert [s.id for s in b.states(1.0 + 0.6)] == [2]


def test_the_fit_follows_every_new_observation() -> None:
    """The cached line fit is recomputed when the history changes, and equals a fresh
    history's fit on the same observations."""
    opts = StateOptions()
    h = TrackHistory(opts)
    for k in range(6):
        assert h.add(0.1 * k, np.array([0.5 * 0.1 * k, 0.0, 1.0]))
    pos1, vel1, _, dyn1 = h.fit()
    assert dyn1 and vel1[0] == pytest.approx(0.5, abs=1e-9)
    pos1[0] += 100.0  # a copy: changing it leaves the cache alone
    assert h.fit()[0][0] == pytest.approx(0.25, abs=1e-9)
    assert h.add(0.6, np.array([0.5 * 0.6, 0.3, 1.0]))  # it starts drifting sideways
    pos2, vel2, _, _ = h.fit()
    fresh = TrackHistory(opts)
    for t, p in zip(h.stamps, h.positions, strict=True):
        fresh.add(t, p)
    pos3, vel3, _, _ = fresh.fit()
    assert vel2[1] > 0.0
    np.testing.assert_array_equal(pos2, pos3)
    np.testing.assert_array_equal(vel2, vel3)
