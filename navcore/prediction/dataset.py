"""Training windows for the learned predictor, cut from simulated crowd episodes.

A window ends at time t: the person's track is the positions at t - 7 * 0.4 s ... t, the
target the positions at t + 0.4 s ... t + 2.4 s. Inputs go through the same
``scene_features`` as at run time. Two augmentations make the model robust to what
perception delivers: tracks shortened to a few positions (young tracks), and Gaussian
noise on the observed positions (never on the target).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from navcore.prediction.base import STEP
from navcore.prediction.features import OBS_LEN, scene_features
from navcore.types import FloatArray
from navcore.world.crowd import CrowdEpisode


@dataclass(frozen=True)
class WindowSet:
    """N training windows (float32 numpy arrays)."""

    ego: FloatArray
    """(N, EGO_DIM)"""
    neighbours: FloatArray
    """(N, MAX_NEIGHBOURS, NEIGHBOUR_DIM)"""
    neighbour_mask: np.ndarray
    """(N, MAX_NEIGHBOURS) bool"""
    speed: FloatArray
    """(N,) [m/s]"""
    future: FloatArray
    """(N, T, 2) true future relative to the current position, own frame [m]"""

    def __len__(self) -> int:
        return len(self.speed)

    @staticmethod
    def concat(parts: Sequence[WindowSet]) -> WindowSet:
        return WindowSet(
            ego=np.concatenate([p.ego for p in parts]),
            neighbours=np.concatenate([p.neighbours for p in parts]),
            neighbour_mask=np.concatenate([p.neighbour_mask for p in parts]),
            speed=np.concatenate([p.speed for p in parts]),
            future=np.concatenate([p.future for p in parts]),
        )


def window_ends(
    episode: CrowdEpisode, *, pred_len: int, stride: float, step: float = STEP
) -> range:
    """Indices t of the episode at which a full track and a full future exist."""
    k = round(step / episode.dt)
    first = (OBS_LEN - 1) * k
    last = episode.num_steps - 1 - pred_len * k
    return range(first, last + 1, max(1, round(stride / episode.dt)))


def episode_windows(
    episode: CrowdEpisode,
    *,
    pred_len: int = 6,
    stride: float = 0.3,
    step: float = STEP,
    rng: np.random.Generator | None = None,
    short_track_prob: float = 0.0,
    noise_std: float = 0.0,
) -> WindowSet:
    """All windows of one episode.

    Args:
        episode: the crowd episode.
        pred_len: future steps.
        stride: time between consecutive window ends [s].
        step: track and future spacing [s].
        rng: randomness of the augmentations (needed when either is on).
        short_track_prob: chance that a person's track is cut to 2..OBS_LEN-1 positions.
        noise_std: standard deviation of the noise on observed positions [m].
    """
    k = round(step / episode.dt)
    parts = []
    for t in window_ends(episode, pred_len=pred_len, stride=stride, step=step):
        obs = episode.positions[t - (OBS_LEN - 1) * k : t + 1 : k].transpose(1, 0, 2).copy()
        fut = episode.positions[t + k : t + pred_len * k + 1 : k].transpose(1, 0, 2)
        n = obs.shape[0]
        valid = np.ones((n, OBS_LEN), dtype=np.bool_)
        if rng is not None and short_track_prob > 0.0:
            cut = rng.random(n) < short_track_prob
            length = np.asarray(rng.integers(2, OBS_LEN, size=n))
            for i in np.flatnonzero(cut):
                valid[i, : OBS_LEN - int(length[i])] = False
        if rng is not None and noise_std > 0.0:
            obs += rng.normal(0.0, noise_std, obs.shape)
        robot = episode.robot_positions
        feats = scene_features(
            obs,
            valid,
            robot_position=None if robot is None else robot[t],
            robot_velocity=None
            if episode.robot_velocities is None
            else episode.robot_velocities[t],
            step=step,
        )
        # Target relative to the observed (possibly noisy) current position, in its frame.
        rel = fut - feats.origin[:, None, :]
        own = np.einsum("nji,ntj->nti", feats.rotation, rel)
        parts.append(
            WindowSet(
                ego=feats.ego,
                neighbours=feats.neighbours,
                neighbour_mask=feats.neighbour_mask,
                speed=feats.speed,
                future=own.astype(np.float32),
            )
        )
    return WindowSet.concat(parts)
