"""Sampling a candidate path as the robot would drive it, for the zone-based selectors.

A path is resampled at a fixed arc-length spacing; each sample carries its heading (the
path tangent), its arc length, its share of the path length (``ds``, for integrals
along the path) and the time the robot reaches it at a nominal speed, so that moving
people and moving zones can be propagated to when the robot gets there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navcore.geometry import resample_polyline
from navcore.types import FloatArray


@dataclass(frozen=True)
class PathSamples:
    xy: FloatArray
    """(N, 2) sample positions, map frame [m]"""
    heading: FloatArray
    """(N,) path tangent [rad]"""
    s: FloatArray
    """(N,) arc length from the start [m]"""
    ds: FloatArray
    """(N,) length each sample stands for (sums to the path length) [m]"""

    def times(self, speed: float, horizon: float) -> FloatArray:
        """(N,) time to reach each sample at ``speed`` [m/s], capped at ``horizon`` [s]."""
        return np.minimum(self.s / max(speed, 1e-6), horizon)


def sample_path(points: FloatArray, spacing: float) -> PathSamples:
    """Resample (M, 2) path points every ``spacing`` metres."""
    p = resample_polyline(np.asarray(points, dtype=np.float64).reshape(-1, 2), spacing)
    if len(p) < 2:
        z = np.zeros(len(p))
        return PathSamples(xy=p, heading=z, s=z, ds=z)
    seg = np.diff(p, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg_len)])
    seg_heading = np.arctan2(seg[:, 1], seg[:, 0])
    heading = np.append(seg_heading, seg_heading[-1])
    ds = np.zeros(len(p))
    ds[:-1] += seg_len / 2.0
    ds[1:] += seg_len / 2.0
    return PathSamples(xy=p, heading=heading, s=s, ds=ds)
