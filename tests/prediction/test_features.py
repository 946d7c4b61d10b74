"""Predictor inputs: track resampling, short tracks, frame invariance, neighbours and robot."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from navcore.prediction.features import (
    MAX_NEIGHBOURS,
    OBS_LEN,
    POS_SCALE,
    resample_track,
    scene_features,
)
from navcore.types import HumanState


def tracked(history: np.ndarray, stamps: np.ndarray, velocity=(0.0, 0.0)) -> HumanState:
    return HumanState(
        id=0,
        position=history[-1],
        velocity=np.asarray(velocity, dtype=float),
        stamp=float(stamps[-1]),
        dynamic=True,
        history=history,
        history_stamps=stamps,
    )


def test_resample_picks_positions_at_0_4_s_spacing() -> None:
    stamps = np.arange(0.0, 5.01, 0.1)
    hist = np.c_[stamps * 1.1, np.sin(stamps)]
    track, valid = resample_track(tracked(hist, stamps))
    assert valid.all()
    times = 5.0 - 0.4 * np.arange(OBS_LEN - 1, -1, -1)
    np.testing.assert_allclose(track, np.c_[times * 1.1, np.sin(times)], atol=1e-6)


def test_short_track_is_masked_from_the_oldest_end() -> None:
    stamps = np.array([1.0, 1.2, 1.4, 1.6, 1.8])  # 0.8 s of history
    hist = np.c_[stamps, np.zeros(5)]
    track, valid = resample_track(tracked(hist, stamps))
    np.testing.assert_array_equal(valid, [False] * 5 + [True] * 3)
    np.testing.assert_allclose(track[-3:, 0], [1.0, 1.4, 1.8])


def test_single_position_with_velocity_gets_one_step_back() -> None:
    p = HumanState(
        id=1, position=np.array([2.0, 0.0]), velocity=np.array([1.0, 0.0]), stamp=0.0, dynamic=True
    )
    track, valid = resample_track(p)
    np.testing.assert_array_equal(valid, [False] * 6 + [True] * 2)
    np.testing.assert_allclose(track[-2], [1.6, 0.0])


@settings(max_examples=30, deadline=None)
@given(
    angle=st.floats(-np.pi, np.pi),
    shift=st.tuples(st.floats(-50, 50), st.floats(-50, 50)),
)
def test_features_do_not_depend_on_where_the_scene_is_or_how_it_is_turned(angle, shift) -> None:
    rng = np.random.default_rng(0)
    n = 4
    # Everyone moving (> STILL_SPEED), so each own frame is set by the motion.
    start = rng.uniform(-3, 3, (n, 2))
    vel = rng.uniform(0.5, 1.0, (n, 2)) * rng.choice([-1, 1], (n, 2))
    tracks = start[:, None] + vel[:, None] * 0.4 * np.arange(OBS_LEN)[None, :, None]
    valid = np.ones((n, OBS_LEN), dtype=bool)
    robot_p, robot_v = np.array([0.5, 0.5]), np.array([0.3, -0.2])
    a = scene_features(tracks, valid, robot_position=robot_p, robot_velocity=robot_v)
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    t = np.array(shift)
    b = scene_features(
        tracks @ R.T + t, valid, robot_position=R @ robot_p + t, robot_velocity=R @ robot_v
    )
    np.testing.assert_allclose(a.ego, b.ego, atol=1e-4)
    np.testing.assert_allclose(a.neighbours, b.neighbours, atol=1e-4)
    np.testing.assert_array_equal(a.neighbour_mask, b.neighbour_mask)


def test_neighbours_are_nearest_first_and_flag_the_robot() -> None:
    tracks = np.zeros((3, OBS_LEN, 2))
    tracks[0] = [0.0, 0.0]
    tracks[1] = [3.0, 0.0]
    tracks[2] = [20.0, 0.0]  # beyond the neighbour radius
    valid = np.zeros((3, OBS_LEN), dtype=bool)
    valid[:, -1] = True
    f = scene_features(
        tracks, valid, robot_position=np.array([0.0, 1.0]), robot_velocity=np.array([0.5, 0.0])
    )
    nb, mask = f.neighbours[0], f.neighbour_mask[0]
    assert mask.tolist() == [True, True] + [False] * (MAX_NEIGHBOURS - 2)
    np.testing.assert_allclose(nb[0, :2], [0.0, 1.0 / POS_SCALE])  # the robot, 1 m to the left
    assert nb[0, -1] == 1.0 and nb[1, -1] == 0.0
    np.testing.assert_allclose(nb[0, 2:4], [0.5, 0.0])
    assert not f.neighbour_mask[2].any()  # the far person has nobody near
