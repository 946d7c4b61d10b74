"""Best-of-K displacement errors of a predictor on simulated crowd episodes.

The standard metrics of the trajectory-prediction literature (Alahi et al. 2016; Gupta et
al. 2018): with K samples per person, minADE_K is the mean over people of the smallest
average displacement error among the K samples, minFDE_K the same for the final step,
each minimised separately. Predictors are called through the public ``Predictor``
protocol with ``HumanState`` tracks made from the episodes, so the evaluation covers the
same code path the navigation stack runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from navcore.prediction.base import HORIZON, STEP, AgentState, Predictor
from navcore.prediction.dataset import window_ends
from navcore.types import FloatArray, HumanState
from navcore.world.crowd import CrowdEpisode


@dataclass(frozen=True)
class DisplacementErrors:
    """Best-of-K errors over ``count`` person-windows."""

    ade: float
    """minADE_K [m]"""
    fde: float
    """minFDE_K [m]"""
    count: int
    mean_ade: float = float("nan")
    """ADE averaged over all K samples [m]: how tightly the samples gather round the truth"""

    def as_dict(self) -> dict[str, float | int]:
        return {"ade": self.ade, "fde": self.fde, "mean_ade": self.mean_ade, "count": self.count}


def best_of_k(samples: FloatArray, truth: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Per-person minADE and minFDE [m] of samples (N, K, T, 2) against truth (N, T, 2)."""
    err = np.linalg.norm(samples - truth[:, None], axis=-1)  # (N, K, T)
    return err.mean(axis=2).min(axis=1), err[:, :, -1].min(axis=1)


def people_at(
    episode: CrowdEpisode,
    t: int,
    *,
    history: float = 3.0,
    velocity_window: float = STEP,
    noise: FloatArray | None = None,
) -> tuple[list[HumanState], AgentState | None]:
    """What a tracker would report at step ``t``: histories, velocities, and the robot.

    Args:
        episode: the crowd episode.
        t: step index.
        history: length of each track's history [s].
        velocity_window: velocity = displacement over this window / window [s].
        noise: (T, P, 2) observation noise added to the positions [m], if any.
    """
    dt = episode.dt
    h = min(t, round(history / dt))
    w = max(1, round(velocity_window / dt))
    obs = episode.positions if noise is None else episode.positions + noise
    stamps = dt * np.arange(t - h, t + 1)
    people = []
    for i in range(episode.positions.shape[1]):
        track = obs[t - h : t + 1, i]
        vel = (track[-1] - track[-1 - min(w, h)]) / (dt * max(1, min(w, h)))
        people.append(
            HumanState(
                id=i,
                position=track[-1].copy(),
                velocity=vel,
                stamp=float(t * dt),
                dynamic=True,
                history=track.copy(),
                history_stamps=stamps.copy(),
            )
        )
    robot = None
    if episode.robot_positions is not None and episode.robot_velocities is not None:
        robot = AgentState(
            position=episode.robot_positions[t].copy(), velocity=episode.robot_velocities[t].copy()
        )
    return people, robot


def evaluate(
    predictor: Predictor,
    episodes: Sequence[CrowdEpisode],
    *,
    stride: float = 1.0,
    noise_std: float = 0.0,
    seed: int = 0,
) -> DisplacementErrors:
    """minADE / minFDE of ``predictor`` over every person at every ``stride`` [s].

    ``noise_std`` [m] perturbs the observed tracks (the same noise for every predictor
    evaluated with the same ``seed``); the future is compared with the true positions.
    """
    rng = np.random.default_rng(seed)
    ades, fdes, means = [], [], []
    for ep in episodes:
        noise = rng.normal(0.0, noise_std, ep.positions.shape) if noise_std > 0 else None
        for t in window_ends(ep, pred_len=round(HORIZON / STEP), stride=stride):
            people, robot = people_at(ep, t, noise=noise)
            pred = predictor.predict(people, robot=robot, stamp=t * ep.dt)
            k = round(pred.dt / ep.dt)
            steps = pred.samples.shape[2]
            if t + steps * k >= ep.num_steps:
                continue
            truth = ep.positions[t + k : t + steps * k + 1 : k].transpose(1, 0, 2)
            samples = pred.samples.astype(np.float64)
            ade, fde = best_of_k(samples, truth)
            ades.append(ade)
            fdes.append(fde)
            means.append(np.linalg.norm(samples - truth[:, None], axis=-1).mean(axis=(1, 2)))
    if not ades:
        return DisplacementErrors(float("nan"), float("nan"), 0)
    a, f = np.concatenate(ades), np.concatenate(fdes)
    m = float(np.concatenate(means).mean())
    return DisplacementErrors(float(a.mean()), float(f.mean()), len(a), mean_ade=m)
