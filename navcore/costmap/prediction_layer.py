"""Prediction layer: people's sampled futures as a cost in [0, 1).

Follows the paper's fusion: each sampled future position gets a temporal weight that
falls linearly from 0.8 at the first step to 0.1 at the last step used, the weighted
positions are aggregated by bin counting on the grid and smoothed with a Gaussian filter.

Normalisation (ours): the smoothed count is divided by the number of samples, so it is a
per-person expected weight, and then saturated as ``1 - exp(-gain * density / ref)``, where
``ref = weight_first / (2 pi sigma_cells^2)`` is the peak a single point of the first-step
weight leaves after smoothing. A lone person's first predicted position thus costs about
0.63 at ``gain = 1``, a person standing still (all steps in one place) close to 1, and the
cost never reaches 1 (``LETHAL`` stays reserved for obstacles). Unlike dividing by the
maximum, the scale does not depend on who else is in the scene.

``horizon`` selects the steps with ``(k + 1) * dt <= horizon``; ``horizon = 0`` (or one
shorter than the first step) uses the people's current positions only.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from navcore.costmap.grid import GridSpec
from navcore.types import FloatArray, Predictions

_BELOW_ONE = float(np.nextafter(np.float32(1.0), np.float32(0.0)))


def temporal_weights(num_steps: int, first: float = 0.8, last: float = 0.1) -> FloatArray:
    """(num_steps,) float32 weights falling linearly from ``first`` to ``last``."""
    if num_steps <= 1:
        return np.full(max(num_steps, 0), first, dtype=np.float32)
    return np.linspace(first, last, num_steps, dtype=np.float32)


def steps_within(predictions: Predictions, horizon: float) -> int:
    """Number of prediction steps whose time ``(k + 1) * dt`` is within ``horizon`` [s]."""
    if horizon < 0.0:
        raise ValueError(f"horizon must be >= 0, got {horizon}")
    if predictions.dt <= 0.0:
        return 0
    available = predictions.samples.shape[2] if predictions.samples.ndim == 4 else 0
    return min(available, math.floor(horizon / predictions.dt + 1e-6))


def prediction_layer(
    predictions: Predictions,
    spec: GridSpec,
    *,
    horizon: float = 2.4,
    sigma: float = 0.3,
    weight_first: float = 0.8,
    weight_last: float = 0.1,
    gain: float = 1.0,
) -> FloatArray:
    """(H, W) float32 cost of people's predicted presence, in [0, 1).

    Args:
        predictions: samples (N, S, T, 2) and current positions (N, 2), map frame [m].
        spec: the grid.
        horizon: how far ahead to use the samples [s]; 0 = current positions only.
        sigma: standard deviation of the Gaussian smoothing [m]; 0 = none.
        weight_first, weight_last: temporal weights of the first and last step used.
        gain: saturation gain (higher = costlier for the same density).
    """
    h, w = spec.shape
    n_people = len(predictions.ids)
    if sigma < 0.0 or gain <= 0.0:
        raise ValueError(f"need sigma >= 0 and gain > 0, got sigma={sigma}, gain={gain}")
    if n_people == 0:
        return np.zeros((h, w), dtype=np.float32)
    n_steps = steps_within(predictions, horizon)
    if n_steps == 0:
        xy = np.asarray(predictions.current, dtype=np.float32).reshape(-1, 2)
        weights = np.full(len(xy), weight_first, dtype=np.float32)
    else:
        s = np.asarray(predictions.samples[:, :, :n_steps], dtype=np.float32)
        num_samples = s.shape[1]
        tw = temporal_weights(n_steps, weight_first, weight_last) / np.float32(num_samples)
        weights = np.broadcast_to(tw, s.shape[:3]).reshape(-1)
        xy = s.reshape(-1, 2)
    inv = 1.0 / spec.resolution
    fc = (xy[:, 0] - spec.origin[0]) * inv
    fr = (xy[:, 1] - spec.origin[1]) * inv
    keep = (fc >= 0.0) & (fc < w) & (fr >= 0.0) & (fr < h)  # NaN compares False
    if not keep.any():
        return np.zeros((h, w), dtype=np.float32)
    idx = fr[keep].astype(np.int64) * w + fc[keep].astype(np.int64)
    counts = np.bincount(idx, weights=weights[keep], minlength=h * w)
    density: FloatArray = counts.astype(np.float32).reshape(h, w)
    sigma_cells = sigma * inv
    if sigma_cells > 0.0:
        density = np.asarray(
            cv2.GaussianBlur(
                density,
                (0, 0),
                sigmaX=sigma_cells,
                sigmaY=sigma_cells,
                borderType=cv2.BORDER_CONSTANT,
            ),
            dtype=np.float32,
        )
        ref = weight_first / (2.0 * math.pi * sigma_cells**2)
    else:
        ref = weight_first
    ref = max(ref, 1e-12) / gain
    cost = -np.expm1(density * np.float32(-1.0 / ref))
    # 1 - exp(-x) rounds to 1.0 in float32 for x > ~17; keep the layer strictly below LETHAL.
    np.minimum(cost, np.float32(_BELOW_ONE), out=cost)
    np.maximum(cost, np.float32(0.0), out=cost)
    return cost
