"""Inputs of the learned predictor: each person's recent track and neighbours in their own frame.

Shared by the predictor at run time (from ``HumanState`` histories) and by the training
script (from simulated crowds), so both see exactly the same encoding:

- the track: the last ``OBS_LEN`` positions at ``STEP`` spacing ending at the current one,
  resampled from the history's own stamps, with a validity mask for short tracks;
- the person's frame: origin at the current position, x along the latest velocity
  (along the map's x when the person is nearly still);
- neighbours: the ``MAX_NEIGHBOURS`` nearest other agents within ``NEIGHBOUR_RADIUS``,
  people and the robot (flagged), as relative position and velocity in that frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from navcore.prediction.base import STEP
from navcore.types import FloatArray, HumanState

BoolArray = npt.NDArray[np.bool_]

OBS_LEN = 8
"""observed positions per person, the current one included"""
MAX_NEIGHBOURS = 8
NEIGHBOUR_RADIUS = 6.0
"""[m]"""
STILL_SPEED = 0.05
"""below this the person's frame is aligned with the map [m/s]"""
POS_SCALE = 2.0
"""positions are divided by this before entering the network [m]"""
EGO_DIM = 2 * OBS_LEN + 2 * (OBS_LEN - 1) + OBS_LEN + 1
"""track positions, track velocities, validity, speed"""
NEIGHBOUR_DIM = 7


@dataclass(frozen=True)
class SceneFeatures:
    """Network inputs for N people (numpy, float32)."""

    ego: FloatArray
    """(N, EGO_DIM) own track in the own frame"""
    neighbours: FloatArray
    """(N, MAX_NEIGHBOURS, NEIGHBOUR_DIM) nearest agents in the own frame"""
    neighbour_mask: BoolArray
    """(N, MAX_NEIGHBOURS) True where a neighbour slot is filled"""
    speed: FloatArray
    """(N,) current speed estimate [m/s]"""
    origin: FloatArray
    """(N, 2) current positions, map frame [m]"""
    rotation: FloatArray
    """(N, 2, 2) own frame -> map frame rotations"""


def resample_track(
    person: HumanState, *, obs_len: int = OBS_LEN, step: float = STEP
) -> tuple[FloatArray, BoolArray]:
    """(obs_len, 2) positions at ``person.stamp - (obs_len - 1 - j) * step`` and a validity mask.

    Positions are linearly interpolated in the history's stamps; times before the first
    stamp are invalid. The last position is always ``person.position``. A track with a
    single position but a known velocity gets its previous position extrapolated back,
    so the model sees the motion the tracker measured.
    """
    now = float(person.stamp)
    current = np.asarray(person.position, dtype=np.float64)[:2]
    times = now - step * np.arange(obs_len - 1, -1, -1)
    track = np.repeat(current[None], obs_len, axis=0)
    valid = np.zeros(obs_len, dtype=np.bool_)
    valid[-1] = True
    hist = np.asarray(person.history, dtype=np.float64).reshape(-1, 2)
    stamps = np.asarray(person.history_stamps, dtype=np.float64).reshape(-1)
    if person.dynamic and len(hist) >= 2 and len(stamps) == len(hist):
        keep = stamps <= now + 1e-6
        hist, stamps = hist[keep], stamps[keep]
        if len(stamps) > 1 and np.any(np.diff(stamps) < 0.0):  # np.interp needs them sorted
            order = np.argsort(stamps, kind="stable")
            hist, stamps = hist[order], stamps[order]
        hist = np.vstack([hist, current[None]])
        stamps = np.append(stamps, now)
        inside = times >= stamps[0] - 0.25 * step
        track[:, 0] = np.interp(times, stamps, hist[:, 0])
        track[:, 1] = np.interp(times, stamps, hist[:, 1])
        track[-1] = current
        valid |= inside
        # Invalid slots must be contiguous from the oldest end.
        last_gap = np.flatnonzero(~valid)
        if len(last_gap):
            valid[: last_gap[-1] + 1] = False
    if person.dynamic and not valid[-2]:
        v = np.asarray(person.velocity, dtype=np.float64)[:2]
        if np.hypot(v[0], v[1]) > 0.0:
            track[-2] = current - v * step
            valid[-2] = True
    track[~valid] = current
    return track, valid


def scene_features(
    tracks: FloatArray,
    valid: BoolArray,
    *,
    robot_position: FloatArray | None = None,
    robot_velocity: FloatArray | None = None,
    step: float = STEP,
) -> SceneFeatures:
    """Encode N people seen together.

    Args:
        tracks: (N, OBS_LEN, 2) positions, oldest first, map frame [m]; invalid slots are
            ignored (any value).
        valid: (N, OBS_LEN) validity, contiguous up to the last (current) slot.
        robot_position, robot_velocity: (2,) the robot, map frame [m], [m/s], if present.
        step: spacing of the track [s].
    """
    tracks = np.asarray(tracks, dtype=np.float64)
    valid = np.asarray(valid, dtype=np.bool_)
    n, obs_len = tracks.shape[:2]
    origin = tracks[:, -1]
    tr = np.where(valid[..., None], tracks, origin[:, None, :])
    has_prev = valid[:, -2] if obs_len >= 2 else np.zeros(n, dtype=np.bool_)
    vel = np.where(has_prev[:, None], (tr[:, -1] - tr[:, -2]) / step, 0.0)
    speed = np.hypot(vel[:, 0], vel[:, 1])
    heading = np.where(speed > STILL_SPEED, np.arctan2(vel[:, 1], vel[:, 0]), 0.0)
    c, s = np.cos(heading), np.sin(heading)
    rotation = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # own -> map

    def to_own(v: FloatArray) -> FloatArray:  # (N, K, 2) map-frame vectors -> own frame
        return np.einsum("nji,nkj->nki", rotation, v)

    rel = to_own(tr - origin[:, None, :]) / POS_SCALE
    steps = np.diff(rel, axis=1) * (POS_SCALE / step)  # velocities [m/s]
    step_ok = valid[:, 1:] & valid[:, :-1]
    steps = np.where(step_ok[..., None], steps, 0.0)
    ego = np.concatenate(
        [
            rel.reshape(n, -1),
            steps.reshape(n, -1),
            valid.astype(np.float64),
            speed[:, None],
        ],
        axis=1,
    )

    # Agents: the people, then the robot.
    a_pos, a_vel, a_robot = origin, vel, np.zeros(n)
    if robot_position is not None:
        rv = np.zeros(2) if robot_velocity is None else np.asarray(robot_velocity, np.float64)
        a_pos = np.vstack([a_pos, np.asarray(robot_position, np.float64)[None, :2]])
        a_vel = np.vstack([a_vel, rv[None, :2]])
        a_robot = np.append(a_robot, 1.0)
    m = len(a_pos)
    d = np.hypot(*(a_pos[None, :, :] - origin[:, None, :]).transpose(2, 0, 1))  # (N, m)
    d[np.arange(n), np.arange(n)] = np.inf
    k = min(MAX_NEIGHBOURS, m)
    order = np.argsort(d, axis=1, kind="stable")[:, :k]
    dk = np.take_along_axis(d, order, axis=1)
    mask = np.zeros((n, MAX_NEIGHBOURS), dtype=np.bool_)
    mask[:, :k] = dk < NEIGHBOUR_RADIUS
    nb_rel = to_own(a_pos[order] - origin[:, None, :]) / POS_SCALE
    nb_vel = to_own(a_vel[order])
    nb_rvel = nb_vel - to_own(vel[:, None, :])
    nb = np.zeros((n, MAX_NEIGHBOURS, NEIGHBOUR_DIM))
    nb[:, :k] = np.concatenate([nb_rel, nb_vel, nb_rvel, a_robot[order][..., None]], axis=-1)
    nb[~mask] = 0.0
    return SceneFeatures(
        ego=ego.astype(np.float32),
        neighbours=nb.astype(np.float32),
        neighbour_mask=mask,
        speed=speed.astype(np.float32),
        origin=origin,
        rotation=rotation,
    )
