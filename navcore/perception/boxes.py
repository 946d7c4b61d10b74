"""Axis-aligned image boxes: IoU, non-maximum suppression, conversions.

Boxes are (N, 4) float arrays ``x0, y0, x1, y1`` [px] with x0 <= x1, y0 <= y1.
NMS is the greedy algorithm of Felzenszwalb et al. / Girshick (keep the best-scoring
box, drop the others that overlap it by more than a threshold, repeat).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating[Any]]
IntArray = npt.NDArray[np.int64]


def as_boxes(boxes: npt.ArrayLike) -> FloatArray:
    """(N, 4) float64 view of a box list (an empty input gives shape (0, 4))."""
    b = np.asarray(boxes, dtype=np.float64)
    return b.reshape(-1, 4)


def box_area(boxes: FloatArray) -> FloatArray:
    """(N,) areas [px^2]; degenerate boxes have area 0."""
    b = as_boxes(boxes)
    # np.maximum(x, 0.0) is np.clip(x, 0, None) in one ufunc call
    return np.maximum(b[:, 2] - b[:, 0], 0.0) * np.maximum(b[:, 3] - b[:, 1], 0.0)


def iou_matrix(a: FloatArray, b: FloatArray) -> FloatArray:
    """(N, M) intersection over union of every pair of boxes from ``a`` (N, 4), ``b`` (M, 4)."""
    a, b = as_boxes(a), as_boxes(b)
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    x0 = np.maximum(a[:, None, 0], b[None, :, 0])
    y0 = np.maximum(a[:, None, 1], b[None, :, 1])
    x1 = np.minimum(a[:, None, 2], b[None, :, 2])
    y1 = np.minimum(a[:, None, 3], b[None, :, 3])
    inter = np.maximum(x1 - x0, 0.0) * np.maximum(y1 - y0, 0.0)
    union = box_area(a)[:, None] + box_area(b)[None, :] - inter
    return np.where(union > 0, inter / np.maximum(union, 1e-12), 0.0)


def nms(boxes: FloatArray, scores: FloatArray, iou_threshold: float = 0.45) -> IntArray:
    """Indices of the boxes kept by greedy non-maximum suppression, best score first."""
    b = as_boxes(boxes)
    s = np.asarray(scores, dtype=np.float64).reshape(-1)
    if len(b) != len(s):
        raise ValueError(f"nms: {len(b)} boxes but {len(s)} scores")
    order = np.argsort(-s, kind="stable")
    keep: list[int] = []
    while order.size:
        i = int(order[0])
        keep.append(i)
        if order.size == 1:
            break
        overlap = iou_matrix(b[i : i + 1], b[order[1:]])[0]
        order = order[1:][overlap <= iou_threshold]
    return np.asarray(keep, dtype=np.int64)


def clip_boxes(boxes: FloatArray, width: int, height: int) -> FloatArray:
    """Boxes cut at the image edges [px]."""
    b = as_boxes(boxes).copy()
    b[:, [0, 2]] = np.clip(b[:, [0, 2]], 0.0, float(width))
    b[:, [1, 3]] = np.clip(b[:, [1, 3]], 0.0, float(height))
    return b


def shrink_boxes(boxes: FloatArray, fx: float = 1.0, fy: float = 1.0) -> FloatArray:
    """Boxes scaled about their centres: width by ``fx``, height by ``fy``."""
    b = as_boxes(boxes)
    out = np.empty((len(b), 4))
    for k, f in ((0, fx), (1, fy)):
        c = (b[:, k] + b[:, k + 2]) / 2
        half = (b[:, k + 2] - b[:, k]) * f / 2
        out[:, k] = c - half
        out[:, k + 2] = c + half
    return out


def xyxy_to_xyah(boxes: FloatArray) -> FloatArray:
    """(N, 4) boxes -> (N, 4) centre x, centre y, aspect (w / h), height [px]."""
    b = as_boxes(boxes)
    out = np.empty((len(b), 4))  # filled column by column (cheaper than np.stack)
    h = np.maximum(b[:, 3] - b[:, 1], 1e-6)
    out[:, 0] = (b[:, 0] + b[:, 2]) / 2
    out[:, 1] = (b[:, 1] + b[:, 3]) / 2
    out[:, 2] = (b[:, 2] - b[:, 0]) / h
    out[:, 3] = h
    return out


def xyah_to_xyxy(xyah: FloatArray) -> FloatArray:
    """Inverse of ``xyxy_to_xyah``."""
    a = np.asarray(xyah, dtype=np.float64).reshape(-1, 4)
    half_w = a[:, 2] * a[:, 3] / 2
    half_h = a[:, 3] / 2
    out = np.empty((len(a), 4))
    out[:, 0] = a[:, 0] - half_w
    out[:, 1] = a[:, 1] - half_h
    out[:, 2] = a[:, 0] + half_w
    out[:, 3] = a[:, 1] + half_h
    return out
