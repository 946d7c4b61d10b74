"""Small-array helpers for the controller's per-tick geometry.

The controller works on a handful of people and edges per tick, where numpy's Python-level
wrappers (``np.linalg.norm``, ``np.clip``, ``np.roll``) cost more than the arithmetic.
These give bit-for-bit the same values with fewer calls.
"""

from __future__ import annotations

import numpy as np

from navcore.types import FloatArray

NEXT_CORNER = np.array([1, 2, 3, 0])
"""index of each footprint corner's successor: ``x[..., NEXT_CORNER]`` is
``np.roll(x, -1, axis=-1)`` for four corners"""


def row_norm(v: FloatArray) -> FloatArray:
    """``np.linalg.norm(v, axis=-1)`` of (..., 2) vectors: the same sum of squares."""
    x, y = v[..., 0], v[..., 1]
    return np.sqrt(x * x + y * y)


def clamp(a: FloatArray, lo: float, hi: float) -> FloatArray:
    """``np.clip(a, lo, hi)`` (NaN stays NaN) without its wrapper."""
    return np.minimum(np.maximum(a, lo), hi)
