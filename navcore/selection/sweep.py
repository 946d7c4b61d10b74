"""Sampling a candidate path as the robot would drive it, for the zone-based selectors.

A path is resampled at a fixed arc-length spacing; each sample carries its heading (the
path tangent), its arc length, its share of the path length (``ds``, for integrals
along the path) and the time the robot reaches it at a nominal speed, so that moving
people and moving zones can be propagated to when the robot gets there.
"""

from __future__ import annotations

from collections.abc import Sequence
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
    return sample_paths([points], spacing)[0]


def sample_paths(paths: Sequence[FloatArray], spacing: float) -> list[PathSamples]:
    """``sample_path`` of each path, the same values, with the segment lengths, headings
    and sample shares of all the paths computed in one pass over their concatenation (the
    segments joining one path's end to the next one's start are left out)."""
    resampled = [
        resample_polyline(np.asarray(p, dtype=np.float64).reshape(-1, 2), spacing) for p in paths
    ]
    out: list[PathSamples] = []
    for p in resampled:
        z = np.zeros(len(p))
        out.append(PathSamples(xy=p, heading=z, s=z, ds=z))
    long = [i for i, p in enumerate(resampled) if len(p) >= 2]
    if not long:
        return out
    sizes = [len(resampled[i]) for i in long]
    seg = np.diff(np.vstack([resampled[i] for i in long]), axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    seg_heading = np.arctan2(seg[:, 1], seg[:, 0])
    starts = np.cumsum([0, *sizes[:-1]]).tolist()
    half = seg_len / 2.0
    half[[s - 1 for s in starts[1:]]] = 0.0  # the joins: they add 0 to their two ends
    ds = np.zeros(len(seg) + 1)
    ds[:-1] += half
    ds[1:] += half
    for i, a, n in zip(long, starts, sizes, strict=True):
        own = seg_len[a : a + n - 1]
        heading = seg_heading[a : a + n - 1]
        out[i] = PathSamples(
            xy=resampled[i],
            heading=np.append(heading, heading[-1]),
            s=np.concatenate([[0.0], np.cumsum(own)]),
            ds=ds[a : a + n],
        )
    return out
