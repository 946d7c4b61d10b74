"""Constant-velocity Kalman filter of image boxes, batched over tracks.

The filter ByteTrack (Zhang et al., "ByteTrack: Multi-Object Tracking by Associating Every
Detection Box", ECCV 2022) inherits from SORT/DeepSORT: the state is
``(cx, cy, a, h, vcx, vcy, va, vh)`` (box centre [px], aspect ratio w/h, height [px] and
their rates per frame), noise scaled by the box height. Everything here works on stacks:
``mean`` (N, 8), ``cov`` (N, 8, 8), ``measurement`` (N, 4) in ``xyah``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating[Any]]

STD_WEIGHT_POSITION = 1.0 / 20.0
STD_WEIGHT_VELOCITY = 1.0 / 160.0

_F = np.eye(8)
_F[:4, 4:] = np.eye(4)  # one frame per step
_H = np.eye(4, 8)
_WP, _WV = STD_WEIGHT_POSITION, STD_WEIGHT_VELOCITY
_PROCESS_WEIGHT = np.array([_WP, _WP, 0.0, _WP, _WV, _WV, 0.0, _WV])
"""the process noise's 1-sigma per unit of box height (the aspect terms are fixed)"""
_DIAG8 = np.arange(8)
_DIAG4 = np.arange(4)


def initiate(measurement: FloatArray) -> tuple[FloatArray, FloatArray]:
    """New tracks from (N, 4) ``xyah`` boxes: zero velocity, height-scaled uncertainty."""
    z = np.asarray(measurement, dtype=np.float64).reshape(-1, 4)
    mean = np.concatenate([z, np.zeros_like(z)], axis=1)
    h = z[:, 3]
    wp, wv = STD_WEIGHT_POSITION, STD_WEIGHT_VELOCITY
    one = np.ones_like(h)
    std = np.stack(
        [
            2 * wp * h,
            2 * wp * h,
            1e-2 * one,
            2 * wp * h,
            10 * wv * h,
            10 * wv * h,
            1e-5 * one,
            10 * wv * h,
        ],
        axis=1,
    )
    cov = np.zeros((len(z), 8, 8))
    idx = np.arange(8)
    cov[:, idx, idx] = std**2
    return mean, cov


def predict(mean: FloatArray, cov: FloatArray) -> tuple[FloatArray, FloatArray]:
    """One frame ahead for every track."""
    if len(mean) == 0:
        return mean.copy(), cov.copy()
    # (N, 8) 1-sigma: weight x height, as the products w * h, and the fixed aspect terms.
    std = mean[:, 3:4] * _PROCESS_WEIGHT
    std[:, 2] = 1e-2
    std[:, 6] = 1e-5
    new_mean = mean @ _F.T
    new_cov = _F @ cov @ _F.T
    new_cov[:, _DIAG8, _DIAG8] += std**2
    return new_mean, new_cov


def update(
    mean: FloatArray, cov: FloatArray, measurement: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Correct each track (row) with its matched (N, 4) ``xyah`` measurement."""
    if len(mean) == 0:
        return mean.copy(), cov.copy()
    z = np.asarray(measurement, dtype=np.float64).reshape(-1, 4)
    std = mean[:, 3:4] * _PROCESS_WEIGHT[:4]
    std[:, 2] = 1e-1
    S = cov[:, :4, :4].copy()
    S[:, _DIAG4, _DIAG4] += std**2
    PHt = cov[:, :, :4]  # cov @ H.T
    # K = P H^T S^-1, solved rather than inverted; S is symmetric.
    K = np.linalg.solve(S, np.swapaxes(PHt, 1, 2)).swapaxes(1, 2)
    innovation = z - mean[:, :4]
    new_mean = mean + np.einsum("nij,nj->ni", K, innovation)
    new_cov = cov - K @ S @ np.swapaxes(K, 1, 2)
    return new_mean, new_cov
